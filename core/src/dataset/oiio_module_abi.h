// The C interface between core (oiio_codec.cpp) and the OpenImageIO module (oiio_module.cpp),
// which core loads with dlopen when it first reads a format other than EXR or PNG. Plain C
// types only: no exception and no C++ object crosses it.
#pragma once

#include <cstddef>

extern "C" {

// Raised whenever a signature below changes; core refuses a module of another version.
#define ANICOAT_OIIO_ABI 1

struct AnicoatOiioHeader {
    int width;
    int height;
    int channels;
    int floatingPoint;  // 1: the file stores floating-point values (linear), 0: integers
};

// The module's version: ANICOAT_OIIO_ABI.
typedef int (*AnicoatOiioAbiFn)(void);
// Opens the file and reads its header; a handle, or null with a message in `error`.
typedef void* (*AnicoatOiioOpenFn)(const char* path, AnicoatOiioHeader* header, char* error, std::size_t errorSize);
// Reads width × height × channels interleaved floats; 1 on success, 0 with a message in `error`.
typedef int (*AnicoatOiioReadFn)(void* handle, float* pixels, char* error, std::size_t errorSize);
typedef void (*AnicoatOiioCloseFn)(void* handle);

}  // extern "C"
