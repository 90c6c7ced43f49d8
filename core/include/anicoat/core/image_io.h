// Image files. This is the only place that talks to OpenImageIO; its failures become IoError or
// FormatError naming the file.
#pragma once

#include <filesystem>

#include "anicoat/core/image.h"

namespace anicoat {

enum class PixelStorage { Half, Float };

// Reads any format OpenImageIO knows (EXR, HDR, PNG, TIFF, ...) into linear float values as
// stored in the file (no colour transfer is undone: PNG values come back in [0, 1]).
Image readImage(const std::filesystem::path& path);

// Reads only the header: width, height, channels.
struct ImageHeader {
    int width = 0;
    int height = 0;
    int channels = 0;
};
ImageHeader readImageHeader(const std::filesystem::path& path);

// Writes an OpenEXR file (zip compression). Written to a temporary name first and renamed.
void writeExr(const std::filesystem::path& path, const Image& image, PixelStorage storage = PixelStorage::Half);

// Writes an 8-bit PNG from display values in [0, 1] (clamped; no transfer function is applied
// here). Written to a temporary name first and renamed.
void writePng8(const std::filesystem::path& path, const Image& display);

// Rounds every value to the nearest IEEE half float, as writing a half EXR would.
void roundToHalf(Image& image);

}  // namespace anicoat
