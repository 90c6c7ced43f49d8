// Image files: the format sniffed from the content, the header checked before any pixel is
// decoded, and the codec chosen by format (image_codecs.h).
#include "anicoat/core/dataset/image_io.h"

#include <cstring>
#include <fstream>
#include <vector>

#include "anicoat/core/util/atomic_file.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/util/half.h"
#include "image_codecs.h"

namespace anicoat {

namespace fs = std::filesystem;

namespace {

// The decoder for the file's content: OpenEXR and libpng directly, every other format (and PNG
// with alpha) through the OpenImageIO module. `header` receives its header with the sniffed format.
std::unique_ptr<detail::ImageDecoder> openDecoder(const fs::path& path, ImageFormat format, ImageHeader& header) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw IoError(path.string() + ": no such image file");
    std::unique_ptr<detail::ImageDecoder> d;
    if (format == ImageFormat::Exr) d = detail::openExr(path);
    else if (format == ImageFormat::Png) d = detail::openPng(path);
    if (!d) d = detail::openWithOpenImageIO(path, format);
    header = d->header();
    header.format = format;
    return d;
}

}  // namespace

const char* imageFormatName(ImageFormat f) {
    switch (f) {
        case ImageFormat::Exr: return "OpenEXR";
        case ImageFormat::Hdr: return "Radiance HDR";
        case ImageFormat::Png: return "PNG";
        case ImageFormat::Jpeg: return "JPEG";
        case ImageFormat::Tiff: return "TIFF";
        case ImageFormat::Bmp: return "BMP";
        case ImageFormat::Unknown: break;
    }
    return "unknown";
}

ImageFormat sniffImageFormat(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    unsigned char b[16] = {};
    in.read(reinterpret_cast<char*>(b), sizeof b);
    const std::size_t n = static_cast<std::size_t>(in.gcount());
    auto is = [&](const char* magic, std::size_t len) { return n >= len && std::memcmp(b, magic, len) == 0; };
    // Magic numbers from each format's specification.
    if (is("\x76\x2f\x31\x01", 4)) return ImageFormat::Exr;
    if (is("\x89PNG\r\n\x1a\n", 8)) return ImageFormat::Png;
    if (is("\xff\xd8\xff", 3)) return ImageFormat::Jpeg;
    if (is("II*\0", 4) || is("MM\0*", 4)) return ImageFormat::Tiff;
    if (is("#?RADIANCE", 10) || is("#?RGBE", 6)) return ImageFormat::Hdr;
    if (is("BM", 2)) return ImageFormat::Bmp;
    return ImageFormat::Unknown;
}

namespace {

void checkHeader(const fs::path& path, const ImageHeader& h, const ImageExpectation& e) {
    if (e.format != ImageFormat::Unknown && h.format != e.format)
        throw FormatError(path.string() + ": is " +
                          (h.format == ImageFormat::Unknown ? std::string("not an image anicoat knows")
                                                            : std::string("a ") + imageFormatName(h.format) + " file") +
                          " (by its content), expected " + imageFormatName(e.format));
    if (h.width <= 0 || h.height <= 0 || h.channels <= 0) throw FormatError(path.string() + ": image has no pixels");
    if (h.channels > kMaxImageChannels)
        throw FormatError(path.string() + ": image has " + std::to_string(h.channels) + " channels (at most " +
                          std::to_string(kMaxImageChannels) + ")");
    const std::string size = std::to_string(h.width) + "x" + std::to_string(h.height);
    if ((e.width > 0 && h.width != e.width) || (e.height > 0 && h.height != e.height))
        throw FormatError(path.string() + ": is " + size + " pixels, the tile is " + std::to_string(e.width) + "x" +
                          std::to_string(e.height));
    const long long pixels = static_cast<long long>(h.width) * static_cast<long long>(h.height);
    if (pixels > e.maxPixels)
        throw FormatError(path.string() + ": is " + size + " pixels, more than the " + std::to_string(e.maxPixels) +
                          " anicoat decodes");
}

}  // namespace

ImageHeader readImageHeader(const fs::path& path) {
    ImageHeader h;
    openDecoder(path, sniffImageFormat(path), h);
    return h;
}

Image readImage(const fs::path& path, const ImageExpectation& expect) {
    const ImageFormat format = sniffImageFormat(path);
    std::error_code ec;
    // A file of another format than expected is refused before any library opens it.
    if (expect.format != ImageFormat::Unknown && format != expect.format && fs::is_regular_file(path, ec))
        checkHeader(path, ImageHeader{0, 0, 0, format, false}, expect);
    ImageHeader h;
    auto decoder = openDecoder(path, format, h);
    checkHeader(path, h, expect);
    Image img(h.width, h.height, h.channels);
    decoder->readPixels(img.data());
    return img;
}

void writeExr(const fs::path& path, const Image& image, PixelStorage storage, WriteMode mode) {
    if (image.empty()) throw ValueError(path.string() + ": refusing to write an empty image");
    writeFileAtomicWith(
        path, [&](const fs::path& tmp) { detail::writeExrFile(path, tmp, image, storage); }, mode);
}

void writePng8(const fs::path& path, const Image& display) {
    if (display.empty()) throw ValueError(path.string() + ": refusing to write an empty image");
    std::vector<unsigned char> bytes(display.values().size());
    for (std::size_t i = 0; i < bytes.size(); ++i) {
        float v = display.values()[i];
        v = v != v ? 0.0f : (v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v));
        bytes[i] = static_cast<unsigned char>(v * 255.0f + 0.5f);
    }
    writeFileAtomicWith(path, [&](const fs::path& tmp) {
        detail::writePngFile(path, tmp, display.width(), display.height(), display.channels(), bytes.data());
    });
}

void roundToHalf(Image& image) {
    for (float& v : image.values()) v = roundToHalf(v);  // util/half.h: the bits Imath::half gives
}

}  // namespace anicoat
