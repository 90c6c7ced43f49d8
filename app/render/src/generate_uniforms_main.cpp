// Build step: writes the GLSL uniform block of coating_uniforms.h to the file named by argv[1]
// (through a temporary and a rename, so an interrupted build leaves no half-written block).
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "anicoat/app/coating_uniforms.h"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s OUTPUT.glsl\n", argv[0]);
        return 2;
    }
    const std::filesystem::path out(argv[1]), tmp(std::string(argv[1]) + ".tmp");
    {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        f << anicoat::coatingUniformsGlsl();
        if (!f.flush()) {
            std::fprintf(stderr, "cannot write %s\n", tmp.c_str());
            return 1;
        }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, out, ec);
    if (ec) {
        std::fprintf(stderr, "cannot rename %s to %s: %s\n", tmp.c_str(), out.c_str(), ec.message().c_str());
        return 1;
    }
    return 0;
}
