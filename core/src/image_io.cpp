// The OpenImageIO adapter: the only file of anicoat that includes OpenImageIO.
#include "anicoat/core/image_io.h"

#include <unistd.h>

#include <OpenImageIO/imageio.h>
#include <Imath/half.h>

#include "anicoat/core/error.h"

namespace anicoat {

namespace fs = std::filesystem;

namespace {

std::string lastOiioError() {
    std::string e = OIIO::geterror();
    while (!e.empty() && (e.back() == '\n' || e.back() == ' ')) e.pop_back();
    return e.empty() ? std::string("unknown OpenImageIO error") : e;
}

fs::path temporarySibling(const fs::path& path) {
    // Keep the extension last: OpenImageIO picks the writer from it.
    return path.parent_path() /
           (path.stem().string() + ".tmp" + std::to_string(::getpid()) + path.extension().string());
}

void writeWith(const fs::path& path, const OIIO::ImageSpec& spec, const void* pixels, OIIO::TypeDesc type) {
    const fs::path tmp = temporarySibling(path);
    {
        auto out = OIIO::ImageOutput::create(path.string());
        if (!out) throw IoError(path.string() + ": cannot create an image writer: " + lastOiioError());
        if (!out->open(tmp.string(), spec)) throw IoError(path.string() + ": cannot open for writing: " + out->geterror());
        if (!out->write_image(type, pixels)) {
            const std::string err = out->geterror();
            out->close();
            std::error_code ec;
            fs::remove(tmp, ec);
            throw IoError(path.string() + ": write failed: " + err);
        }
        if (!out->close()) throw IoError(path.string() + ": close failed: " + out->geterror());
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw IoError(path.string() + ": cannot rename the written file into place: " + ec.message());
    }
}

}  // namespace

ImageHeader readImageHeader(const fs::path& path) {
    auto in = OIIO::ImageInput::open(path.string());
    if (!in) throw IoError(path.string() + ": cannot open image: " + lastOiioError());
    const OIIO::ImageSpec& spec = in->spec();
    ImageHeader h{spec.width, spec.height, spec.nchannels};
    in->close();
    return h;
}

Image readImage(const fs::path& path) {
    if (!fs::is_regular_file(path)) throw IoError(path.string() + ": no such image file");
    auto in = OIIO::ImageInput::open(path.string());
    if (!in) throw IoError(path.string() + ": cannot open image: " + lastOiioError());
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
        throw FormatError(path.string() + ": image has no pixels");
    Image img(spec.width, spec.height, spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.data()))
        throw FormatError(path.string() + ": cannot read pixels: " + in->geterror());
    in->close();
    return img;
}

void writeExr(const fs::path& path, const Image& image, PixelStorage storage) {
    if (image.empty()) throw ValueError(path.string() + ": refusing to write an empty image");
    OIIO::ImageSpec spec(image.width(), image.height(), image.channels(),
                         storage == PixelStorage::Half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
    spec.attribute("compression", "zip");
    // OpenImageIO stamps the write time into the EXR header (capDate) unless DateTime is set;
    // an empty one keeps files byte-identical for identical images.
    spec.attribute("DateTime", "");
    if (image.channels() == 1) spec.channelnames = {"Y"};
    writeWith(path, spec, image.data(), OIIO::TypeDesc::FLOAT);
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
