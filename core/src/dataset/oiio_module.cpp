// The OpenImageIO adapter: the only file of anicoat that includes OpenImageIO. It is built as a
// module of its own (anicoat_oiio.so) that core loads on first use (oiio_codec.cpp), so only a
// process that reads HDR, JPEG, TIFF, BMP or another format OpenImageIO knows maps the library
// and its 260 dependencies (a quarter of a second of symbol binding at every start otherwise).
#include <cstdio>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "oiio_module_abi.h"

namespace {

void setError(char* error, std::size_t size, const std::string& text) {
    if (error && size > 0) std::snprintf(error, size, "%s", text.c_str());
}

std::string lastOiioError() {
    std::string e = OIIO::geterror();
    while (!e.empty() && (e.back() == '\n' || e.back() == ' ')) e.pop_back();
    return e.empty() ? std::string("unknown OpenImageIO error") : e;
}

}  // namespace

extern "C" {

__attribute__((visibility("default"))) int anicoat_oiio_abi(void) { return ANICOAT_OIIO_ABI; }

__attribute__((visibility("default"))) void* anicoat_oiio_open(const char* path, AnicoatOiioHeader* header, char* error,
                                                               std::size_t errorSize) {
    try {
        auto in = OIIO::ImageInput::open(path);
        if (!in) {
            setError(error, errorSize, lastOiioError());
            return nullptr;
        }
        const OIIO::ImageSpec& spec = in->spec();
        header->width = spec.width;
        header->height = spec.height;
        header->channels = spec.nchannels;
        header->floatingPoint = spec.format.is_floating_point() ? 1 : 0;
        return in.release();
    } catch (const std::exception& e) {
        setError(error, errorSize, e.what());
        return nullptr;
    }
}

__attribute__((visibility("default"))) int anicoat_oiio_read(void* handle, float* pixels, char* error,
                                                             std::size_t errorSize) {
    auto* in = static_cast<OIIO::ImageInput*>(handle);
    try {
        const OIIO::ImageSpec& spec = in->spec();
        const std::size_t count = std::size_t(spec.width) * std::size_t(spec.height) * std::size_t(spec.nchannels);
        bool ok = false;
        if (spec.tile_width == 0 && spec.channelformats.empty() && !spec.deep &&
            count <= static_cast<std::size_t>(std::numeric_limits<int>::max())) {
            // Scanlines in the file's own pixel type, converted here: OpenImageIO's read_image
            // stages every image through a 64 MB buffer whatever its size.
            const int y0 = spec.y, y1 = spec.y + spec.height;
            if (spec.format == OIIO::TypeDesc::FLOAT) {
                ok = in->read_native_scanlines(0, 0, y0, y1, spec.z, 0, spec.nchannels, pixels);
            } else {
                std::vector<unsigned char> native(count * spec.format.size());
                ok = in->read_native_scanlines(0, 0, y0, y1, spec.z, 0, spec.nchannels, native.data()) &&
                     OIIO::convert_pixel_values(spec.format, native.data(), OIIO::TypeDesc::FLOAT, pixels,
                                                static_cast<int>(count));
            }
        } else {
            ok = in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels);
        }
        if (!ok) setError(error, errorSize, in->geterror());
        return ok ? 1 : 0;
    } catch (const std::exception& e) {
        setError(error, errorSize, e.what());
        return 0;
    }
}

__attribute__((visibility("default"))) void anicoat_oiio_close(void* handle) {
    auto* in = static_cast<OIIO::ImageInput*>(handle);
    in->close();
    // ImageInput::open hands out a unique_ptr; it is destroyed the same way.
    std::unique_ptr<OIIO::ImageInput> owned(in);
}

}  // extern "C"
