// Image files: EXR through OpenEXR, PNG through libpng, every other format through OpenImageIO
// (a module loaded on first use). Every failure becomes an IoError or FormatError naming the file.
#pragma once

#include <filesystem>

#include "anicoat/core/util/atomic_file.h"
#include "anicoat/core/dataset/image.h"

namespace anicoat {

enum class PixelStorage { Half, Float };

// The largest image anicoat decodes: 2^26 pixels (8192 x 8192; 768 MiB as float RGB). Checked
// against the header before any pixel is allocated, so a small compressed file that claims a
// huge size costs nothing.
inline constexpr long long kMaxImagePixels = 1LL << 26;
inline constexpr int kMaxImageChannels = 4;

// The format a file's first bytes announce (the extension is not trusted).
enum class ImageFormat { Unknown, Exr, Hdr, Png, Jpeg, Tiff, Bmp };
const char* imageFormatName(ImageFormat f);
// Sniffs the magic bytes; Unknown when the file is unreadable or none matches.
ImageFormat sniffImageFormat(const std::filesystem::path& path);

// Reads only the header: width, height, channels, the sniffed format and whether the pixels are
// stored as floating point (EXR, HDR, float TIFF: linear) or integers (8/16-bit: display-encoded).
struct ImageHeader {
    int width = 0;
    int height = 0;
    int channels = 0;
    ImageFormat format = ImageFormat::Unknown;
    bool floatingPoint = false;
};
ImageHeader readImageHeader(const std::filesystem::path& path);

// What a reader expects of a file; checked on the header before decoding.
struct ImageExpectation {
    int width = 0;                              // 0: any
    int height = 0;                             // 0: any
    ImageFormat format = ImageFormat::Unknown;  // Unknown: any
    long long maxPixels = kMaxImagePixels;
};

// Reads EXR, PNG and any format OpenImageIO knows (HDR, JPEG, TIFF, ...) into float values as
// stored in the file (no colour transfer is undone: PNG values come back in [0, 1]; integers
// are scaled by 1 / (2^bits − 1) in float, as OpenImageIO scales them). The header
// is checked first (size, channels, the global pixel cap and `expect`): FormatError naming the
// file, before any pixel memory is allocated.
Image readImage(const std::filesystem::path& path, const ImageExpectation& expect = {});

// Writes an OpenEXR file (zip compression). Written atomically (atomic_file.h:
// temporary sibling, fsync, rename, folder fsync), or straight into a staging folder (Staged).
void writeExr(const std::filesystem::path& path, const Image& image, PixelStorage storage = PixelStorage::Half,
              WriteMode mode = WriteMode::Durable);

// Writes an 8-bit PNG from display values in [0, 1] (clamped; no transfer function is applied
// here). Written atomically (atomic_file.h:
// temporary sibling, fsync, rename, folder fsync).
void writePng8(const std::filesystem::path& path, const Image& display);

// Rounds every value to the nearest IEEE half float, as writing a half EXR would.
void roundToHalf(Image& image);

}  // namespace anicoat
