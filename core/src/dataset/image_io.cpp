// The OpenImageIO adapter: the only file of anicoat that includes OpenImageIO.
#include "anicoat/core/dataset/image_io.h"

#include <cstring>
#include <fstream>
#include <limits>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <Imath/half.h>

#include "anicoat/core/util/atomic_file.h"
#include "anicoat/core/util/error.h"

namespace anicoat {

namespace fs = std::filesystem;

namespace {

std::string lastOiioError() {
    std::string e = OIIO::geterror();
    while (!e.empty() && (e.back() == '\n' || e.back() == ' ')) e.pop_back();
    return e.empty() ? std::string("unknown OpenImageIO error") : e;
}

void writeWith(const fs::path& path, const OIIO::ImageSpec& spec, const void* pixels, OIIO::TypeDesc type,
               WriteMode mode = WriteMode::Durable) {
    writeFileAtomicWith(
        path,
        [&](const fs::path& tmp) {
            // The writer is chosen from the final name; the temporary keeps the same extension.
            auto out = OIIO::ImageOutput::create(path.string());
            if (!out) throw IoError(path.string() + ": cannot create an image writer: " + lastOiioError());
            if (!out->open(tmp.string(), spec))
                throw IoError(path.string() + ": cannot open for writing: " + out->geterror());
            if (!out->write_image(type, pixels)) {
                const std::string err = out->geterror();
                out->close();
                throw IoError(path.string() + ": write failed: " + err);
            }
            if (!out->close()) throw IoError(path.string() + ": close failed: " + out->geterror());
        },
        mode);
}

std::unique_ptr<OIIO::ImageInput> openInput(const fs::path& path) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw IoError(path.string() + ": no such image file");
    auto in = OIIO::ImageInput::open(path.string());
    if (!in) throw IoError(path.string() + ": cannot open image: " + lastOiioError());
    return in;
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

ImageHeader headerOf(const OIIO::ImageSpec& spec, ImageFormat format) {
    return ImageHeader{spec.width, spec.height, spec.nchannels, format, spec.format.is_floating_point()};
}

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
    auto in = openInput(path);
    const ImageHeader h = headerOf(in->spec(), sniffImageFormat(path));
    in->close();
    return h;
}

Image readImage(const fs::path& path, const ImageExpectation& expect) {
    auto in = openInput(path);
    const OIIO::ImageSpec& spec = in->spec();
    checkHeader(path, headerOf(spec, sniffImageFormat(path)), expect);
    Image img(spec.width, spec.height, spec.nchannels);
    const std::size_t count = img.values().size();
    bool ok = false;
    if (spec.tile_width == 0 && spec.channelformats.empty() && !spec.deep &&
        count <= static_cast<std::size_t>(std::numeric_limits<int>::max())) {
        // Scanlines in the file's own pixel type, converted here: OpenImageIO's read_image stages
        // every image through a 64 MB buffer whatever its size (under ASan a fresh mapping per image).
        const int y0 = spec.y, y1 = spec.y + spec.height;
        if (spec.format == OIIO::TypeDesc::FLOAT) {
            ok = in->read_native_scanlines(0, 0, y0, y1, spec.z, 0, spec.nchannels, img.data());
        } else {
            std::vector<unsigned char> native(count * spec.format.size());
            ok = in->read_native_scanlines(0, 0, y0, y1, spec.z, 0, spec.nchannels, native.data()) &&
                 OIIO::convert_pixel_values(spec.format, native.data(), OIIO::TypeDesc::FLOAT, img.data(),
                                            static_cast<int>(count));
        }
    } else {
        ok = in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.data());
    }
    if (!ok) throw FormatError(path.string() + ": cannot read pixels: " + in->geterror());
    in->close();
    return img;
}

void writeExr(const fs::path& path, const Image& image, PixelStorage storage, WriteMode mode) {
    if (image.empty()) throw ValueError(path.string() + ": refusing to write an empty image");
    OIIO::ImageSpec spec(image.width(), image.height(), image.channels(),
                         storage == PixelStorage::Half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
    spec.attribute("compression", "zip");
    // OpenImageIO stamps the write time into the EXR header (capDate) unless DateTime is set;
    // an empty one keeps files byte-identical for identical images.
    spec.attribute("DateTime", "");
    if (image.channels() == 1) spec.channelnames = {"Y"};
    writeWith(path, spec, image.data(), OIIO::TypeDesc::FLOAT, mode);
}

void writePng8(const fs::path& path, const Image& display) {
    if (display.empty()) throw ValueError(path.string() + ": refusing to write an empty image");
    std::vector<unsigned char> bytes(display.values().size());
    for (std::size_t i = 0; i < bytes.size(); ++i) {
        float v = display.values()[i];
        v = v != v ? 0.0f : (v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v));
        bytes[i] = static_cast<unsigned char>(v * 255.0f + 0.5f);
    }
    OIIO::ImageSpec spec(display.width(), display.height(), display.channels(), OIIO::TypeDesc::UINT8);
    writeWith(path, spec, bytes.data(), OIIO::TypeDesc::UINT8);
}

void roundToHalf(Image& image) {
    for (float& v : image.values()) v = static_cast<float>(Imath::half(v));
}

}  // namespace anicoat
