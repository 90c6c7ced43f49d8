// The codecs behind image_io.cpp, one adapter file per library: OpenEXR (exr_codec.cpp), libpng
// (png_codec.cpp) and OpenImageIO for every other format (oiio_codec.cpp, which loads the
// OpenImageIO module on first use: a process that reads and writes only EXR and PNG never maps
// OpenImageIO's 260 shared libraries).
#pragma once

#include <filesystem>
#include <memory>

#include "anicoat/core/dataset/image_io.h"

namespace anicoat::detail {

// An open image file: the header is read on opening, the pixels on request.
class ImageDecoder {
public:
    virtual ~ImageDecoder() = default;
    // Width, height, channels and floatingPoint (the format is the caller's: it sniffs it).
    virtual ImageHeader header() const = 0;
    // width × height × channels interleaved floats, as the file stores them (integers scaled to
    // [0, 1]); FormatError naming the file when the pixels cannot be decoded.
    virtual void readPixels(float* pixels) = 0;
};

std::unique_ptr<ImageDecoder> openExr(const std::filesystem::path& path);
// nullptr for a PNG file with an alpha channel or a transparency chunk: those go to OpenImageIO,
// which associates alpha on reading, so that such files read as they always have.
std::unique_ptr<ImageDecoder> openPng(const std::filesystem::path& path);
std::unique_ptr<ImageDecoder> openWithOpenImageIO(const std::filesystem::path& path, ImageFormat sniffed);

// Write `tmp` (the caller renames it over `path`; messages name `path`).
void writeExrFile(const std::filesystem::path& path, const std::filesystem::path& tmp, const Image& image,
                  PixelStorage storage);
void writePngFile(const std::filesystem::path& path, const std::filesystem::path& tmp, int width, int height,
                  int channels, const unsigned char* bytes);

}  // namespace anicoat::detail
