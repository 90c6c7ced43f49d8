// Hostile input files made in code: deep JSON nesting and an OpenEXR header that claims a huge
// image in a few kilobytes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace anicoat::test {

// "[[[...]]]" nested `depth` levels.
inline std::string deepJsonArray(std::size_t depth) { return std::string(depth, '[') + std::string(depth, ']'); }

// A structurally valid scan-line OpenEXR file (OpenEXR file layout: magic, version, header
// attributes, line offset table, chunks) of width x height half RGB with ZIP compression whose
// chunks hold one junk byte each: a reader that trusts the header before decoding allocates
// width * height * 3 floats; one that checks the header first never reads the chunks.
inline void writeHugeExrHeader(const std::filesystem::path& path, int width, int height) {
    std::vector<char> b;
    auto raw = [&](const void* p, std::size_t n) { b.insert(b.end(), (const char*)p, (const char*)p + n); };
    auto i32 = [&](std::int32_t v) { raw(&v, 4); };
    auto str = [&](const std::string& s) { raw(s.c_str(), s.size() + 1); };
    auto attr = [&](const std::string& name, const std::string& type, std::int32_t size) {
        str(name);
        str(type);
        i32(size);
    };
    const unsigned char magic[4] = {0x76, 0x2f, 0x31, 0x01};
    raw(magic, 4);
    i32(2);  // version 2, single-part scan-line
    attr("channels", "chlist", 3 * 18 + 1);
    for (const char* c : {"B", "G", "R"}) {
        str(c);
        i32(1);  // HALF
        const char linearAndReserved[4] = {0, 0, 0, 0};
        raw(linearAndReserved, 4);
        i32(1);
        i32(1);
    }
    b.push_back(0);
    attr("compression", "compression", 1);
    b.push_back(3);  // ZIP: 16 scan lines per chunk
    for (const char* w : {"dataWindow", "displayWindow"}) {
        attr(w, "box2i", 16);
        i32(0);
        i32(0);
        i32(width - 1);
        i32(height - 1);
    }
    attr("lineOrder", "lineOrder", 1);
    b.push_back(0);
    const float one = 1.0f, zero = 0.0f;
    attr("pixelAspectRatio", "float", 4);
    raw(&one, 4);
    attr("screenWindowCenter", "v2f", 8);
    raw(&zero, 4);
    raw(&zero, 4);
    attr("screenWindowWidth", "float", 4);
    raw(&one, 4);
    b.push_back(0);  // end of header
    const std::size_t chunks = static_cast<std::size_t>((height + 15) / 16);
    const std::uint64_t tableEnd = b.size() + 8 * chunks;
    for (std::size_t k = 0; k < chunks; ++k) {
        const std::uint64_t off = tableEnd + 9 * k;
        raw(&off, 8);
    }
    for (std::size_t k = 0; k < chunks; ++k) {
        i32(static_cast<std::int32_t>(16 * k));
        i32(1);
        b.push_back(0);
    }
    std::ofstream(path, std::ios::binary).write(b.data(), static_cast<std::streamsize>(b.size()));
}

}  // namespace anicoat::test
