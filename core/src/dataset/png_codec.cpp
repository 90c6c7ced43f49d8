// The libpng adapter: the only file of anicoat that includes png.h. libpng reports errors by
// longjmp to the setjmp of the calling function; every function here that calls libpng sets its
// own and keeps no object with a destructor alive across a libpng call, so nothing is skipped.
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <png.h>

#include "anicoat/core/util/error.h"
#include "image_codecs.h"

namespace anicoat::detail {

namespace fs = std::filesystem;

namespace {

// libpng's first error message, kept for ours.
struct PngMessage {
    char text[256] = {};
};

[[noreturn]] void onPngError(png_structp png, png_const_charp msg) {
    auto* m = static_cast<PngMessage*>(png_get_error_ptr(png));
    if (m && m->text[0] == '\0') std::snprintf(m->text, sizeof m->text, "%s", msg ? msg : "libpng error");
    png_longjmp(png, 1);
}

// Warnings (an sRGB profile libpng finds odd, a chunk after the image) change nothing decoded.
void onPngWarning(png_structp, png_const_charp) {}

class PngDecoder final : public ImageDecoder {
public:
    explicit PngDecoder(const fs::path& path) : m_path(path) {}
    ~PngDecoder() override { close(); }
    PngDecoder(const PngDecoder&) = delete;
    PngDecoder& operator=(const PngDecoder&) = delete;

    // False when the file has alpha or transparency (see openPng); FormatError when it is broken.
    bool open() {
        m_file = std::fopen(m_path.c_str(), "rb");
        if (!m_file) throw IoError(m_path.string() + ": cannot open image: " + std::strerror(errno));
        m_png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &m_message, onPngError, onPngWarning);
        if (m_png) m_info = png_create_info_struct(m_png);
        if (!m_png || !m_info) throw IoError(m_path.string() + ": cannot open image: out of memory");
        if (!readInfo()) throw FormatError(m_path.string() + ": cannot open image: " + m_message.text);
        return !m_hasAlpha;
    }

    ImageHeader header() const override {
        ImageHeader h;
        h.width = m_width;
        h.height = m_height;
        h.channels = m_channels;
        h.floatingPoint = false;
        return h;
    }

    void readPixels(float* pixels) override {
        const std::size_t bytesPerSample = m_bitDepth == 16 ? 2 : 1;
        const std::size_t rowBytes = std::size_t(m_width) * std::size_t(m_channels) * bytesPerSample;
        std::vector<unsigned char> raw(rowBytes * std::size_t(m_height));
        std::vector<png_bytep> rows(static_cast<std::size_t>(m_height));
        for (int y = 0; y < m_height; ++y) rows[std::size_t(y)] = raw.data() + std::size_t(y) * rowBytes;
        if (!readRows(rows.data())) throw FormatError(m_path.string() + ": cannot read pixels: " + m_message.text);
        const std::size_t count = std::size_t(m_width) * std::size_t(m_height) * std::size_t(m_channels);
        if (bytesPerSample == 2) {
            // PNG samples are big-endian. Scaled in float by 1 / 65535 (and 1 / 255 below), as
            // OpenImageIO scales integers: the values PNG files have always been read as.
            for (std::size_t i = 0; i < count; ++i)
                pixels[i] = float(unsigned(raw[2 * i]) << 8 | raw[2 * i + 1]) * (1.0f / 65535.0f);
        } else {
            for (std::size_t i = 0; i < count; ++i) pixels[i] = float(raw[i]) * (1.0f / 255.0f);
        }
    }

private:
    bool readInfo() {
        if (setjmp(png_jmpbuf(m_png))) return false;
        png_init_io(m_png, m_file);
        png_read_info(m_png, m_info);
        const png_byte type = png_get_color_type(m_png, m_info);
        m_hasAlpha = (type & PNG_COLOR_MASK_ALPHA) != 0 || png_get_valid(m_png, m_info, PNG_INFO_tRNS) != 0;
        // Palettes become RGB and gray of 1, 2 or 4 bits becomes 8-bit gray (scaled to 0..255).
        if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(m_png);
        if (type == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(m_png, m_info) < 8) png_set_expand_gray_1_2_4_to_8(m_png);
        png_set_interlace_handling(m_png);
        png_read_update_info(m_png, m_info);
        m_width = int(png_get_image_width(m_png, m_info));
        m_height = int(png_get_image_height(m_png, m_info));
        m_channels = int(png_get_channels(m_png, m_info));
        m_bitDepth = int(png_get_bit_depth(m_png, m_info));
        return true;
    }

    bool readRows(png_bytepp rows) {
        if (setjmp(png_jmpbuf(m_png))) return false;
        png_read_image(m_png, rows);
        png_read_end(m_png, nullptr);
        return true;
    }

    void close() {
        if (m_png) png_destroy_read_struct(&m_png, m_info ? &m_info : nullptr, nullptr);
        if (m_file) std::fclose(m_file);
        m_png = nullptr;
        m_info = nullptr;
        m_file = nullptr;
    }

    fs::path m_path;
    std::FILE* m_file = nullptr;
    png_structp m_png = nullptr;
    png_infop m_info = nullptr;
    PngMessage m_message;
    bool m_hasAlpha = false;
    int m_width = 0, m_height = 0, m_channels = 0, m_bitDepth = 8;
};

// Returns false with libpng's message in `m` on failure.
bool writeRows(std::FILE* file, PngMessage& m, int width, int height, int channels, const unsigned char* bytes) {
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &m, onPngError, onPngWarning);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info) {
        std::snprintf(m.text, sizeof m.text, "out of memory");
        if (png) png_destroy_write_struct(&png, nullptr);
        return false;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return false;
    }
    static const int kColourType[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                                      PNG_COLOR_TYPE_RGB_ALPHA};
    png_init_io(png, file);
    png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, kColourType[channels - 1], PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    const std::size_t rowBytes = std::size_t(width) * std::size_t(channels);
    for (int y = 0; y < height; ++y) png_write_row(png, bytes + std::size_t(y) * rowBytes);
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return true;
}

}  // namespace

std::unique_ptr<ImageDecoder> openPng(const fs::path& path) {
    auto d = std::make_unique<PngDecoder>(path);
    if (!d->open()) return nullptr;
    return d;
}

void writePngFile(const fs::path& path, const fs::path& tmp, int width, int height, int channels,
                  const unsigned char* bytes) {
    if (channels < 1 || channels > 4)
        throw ValueError(path.string() + ": " + std::to_string(channels) + " channels; a PNG has 1 to 4");
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw IoError(path.string() + ": cannot open for writing: " + std::strerror(errno));
    PngMessage m;
    const bool ok = writeRows(f, m, width, height, channels, bytes);
    const bool closed = std::fclose(f) == 0;
    if (!ok) throw IoError(path.string() + ": write failed: " + m.text);
    if (!closed) throw IoError(path.string() + ": close failed: " + std::strerror(errno));
}

}  // namespace anicoat::detail
