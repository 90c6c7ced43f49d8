// Image files through their codecs: EXR (OpenEXR) and PNG (libpng) in every process, every
// other format through the OpenImageIO module, which only a process that needs it loads.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/util/error.h"
#include "support/error_message.h"
#include "support/temp_dir.h"

using namespace anicoat;
namespace fs = std::filesystem;

namespace {

bool openImageIoMapped() {
    std::ifstream maps("/proc/self/maps");
    std::string line;
    while (std::getline(maps, line))
        if (line.find("libOpenImageIO") != std::string::npos) return true;
    return false;
}

// A 3 × 2 Radiance HDR file, flat RGBE scanlines (Ward, Graphics Gems II: widths under 8 are
// never run-length encoded). Every pixel shares exponent byte 130, so mantissa m is m / 64:
// 32, 64 and 128 are 0.5, 1 and 2 exactly.
void writeSmallHdr(const fs::path& path) {
    std::ofstream f(path, std::ios::binary);
    f << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 3\n";
    const unsigned char px[6][4] = {{32, 64, 128, 130}, {64, 64, 64, 130},    {128, 32, 32, 130},
                                    {0, 0, 0, 0},       {128, 128, 128, 130}, {32, 32, 32, 130}};
    f.write(reinterpret_cast<const char*>(px), sizeof px);
}

// The child process of the module tests: this executable started with ANICOAT_IMAGE_CHILD_DIR
// set does its work before the test framework starts and exits with a status the parent checks
// (a fresh process: the one running the tests may have loaded the module for an earlier case).
//   2: OpenImageIO was mapped after reading and writing EXR and PNG only
//   3: it was not mapped after reading the HDR file, or the HDR values were wrong
//   4: an anicoat error (its message on stdout)
[[maybe_unused]] const bool kImageChild = [] {
    const char* dir = std::getenv("ANICOAT_IMAGE_CHILD_DIR");
    if (dir == nullptr) return false;
    try {
        const fs::path d(dir);
        Image img(5, 4, 3, 0.25f);
        writeExr(d / "a.exr", img);
        writePng8(d / "a.png", img);
        (void)readImage(d / "a.exr");
        (void)readImage(d / "a.png");
        (void)readImageHeader(d / "a.exr");
        (void)readImageHeader(d / "a.png");
        if (openImageIoMapped()) ::_exit(2);
        writeSmallHdr(d / "a.hdr");
        const Image hdr = readImage(d / "a.hdr");
        if (!openImageIoMapped() || hdr.width() != 3 || hdr.height() != 2 || hdr.at(0, 0, 0) != 0.5f ||
            hdr.at(0, 0, 1) != 1.0f || hdr.at(0, 0, 2) != 2.0f || hdr.at(1, 1, 0) != 2.0f)
            ::_exit(3);
        ::_exit(0);
    } catch (const Error& e) {
        std::printf("%s\n", e.what());
        std::fflush(stdout);
        ::_exit(4);
    }
}();

struct ImageChildRun {
    int status = -1;
    std::string output;
};

ImageChildRun runImageChild(const fs::path& dir, const char* moduleOverride) {
    const fs::path out = dir / "child.out";
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        ::setenv("ANICOAT_IMAGE_CHILD_DIR", dir.c_str(), 1);
        if (moduleOverride) ::setenv("ANICOAT_OIIO_MODULE", moduleOverride, 1);
        const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(fd, 1);
        ::execl("/proc/self/exe", "anicoat_core_tests", static_cast<char*>(nullptr));
        ::_exit(127);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    ImageChildRun r;
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream f(out);
    std::stringstream ss;
    ss << f.rdbuf();
    r.output = ss.str();
    return r;
}

}  // namespace

TEST_CASE("EXR and PNG never load OpenImageIO; an HDR file loads it and reads exactly", "[image-io]") {
    test::TempDir dir("imgio");
    const ImageChildRun r = runImageChild(dir.path(), nullptr);
    INFO(r.output);
    CHECK(r.status == 0);
}

TEST_CASE("A missing OpenImageIO module is one error naming the file and the module", "[image-io]") {
    test::TempDir dir("imgio");
    const std::string module = (dir / "no-such-module.so").string();
    const ImageChildRun r = runImageChild(dir.path(), module.c_str());
    INFO(r.output);
    CHECK(r.status == 4);
    CHECK(r.output.find((dir / "a.hdr").string()) != std::string::npos);
    CHECK(r.output.find(module) != std::string::npos);
    CHECK(r.output.find("Radiance HDR") != std::string::npos);
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
}

TEST_CASE("EXR round trips are exact in half and float, for gray, RGB and RGBA", "[image-io]") {
    test::TempDir dir("imgio");
    for (int channels : {1, 3, 4}) {
        Image img(7, 5, channels);
        for (std::size_t i = 0; i < img.values().size(); ++i)
            img.values()[i] = float(i) * 0.37f - 3.0f + 1e-3f * float(i * i);
        for (PixelStorage storage : {PixelStorage::Half, PixelStorage::Float}) {
            const fs::path p = dir / ("c" + std::to_string(channels) + ".exr");
            writeExr(p, img, storage);
            const ImageHeader h = readImageHeader(p);
            CHECK(h.format == ImageFormat::Exr);
            CHECK(h.floatingPoint);
            CHECK(h.channels == channels);
            Image expected = img;
            if (storage == PixelStorage::Half) roundToHalf(expected);
            CHECK(readImage(p) == expected);
        }
    }
}

TEST_CASE("PNG round trips give k / 255 for every byte k", "[image-io]") {
    test::TempDir dir("imgio");
    Image img(256, 2, 3);
    for (int x = 0; x < 256; ++x)
        for (int c = 0; c < 3; ++c) {
            img.at(x, 0, c) = float(x) / 255.0f;
            img.at(x, 1, c) = float(255 - x) / 255.0f;
        }
    writePng8(dir / "ramp.png", img);
    const ImageHeader h = readImageHeader(dir / "ramp.png");
    CHECK(h.format == ImageFormat::Png);
    CHECK_FALSE(h.floatingPoint);
    const Image back = readImage(dir / "ramp.png");
    REQUIRE(back.sameShape(img));
    int off = 0;
    for (int x = 0; x < 256; ++x)
        for (int c = 0; c < 3; ++c)
            off +=
                back.at(x, 0, c) != float(x) * (1.0f / 255.0f) || back.at(x, 1, c) != float(255 - x) * (1.0f / 255.0f);
    CHECK(off == 0);
}

TEST_CASE("Truncated EXR and PNG files fail in one line naming the file", "[image-io][hostile]") {
    test::TempDir dir("imgio");
    writeExr(dir / "full.exr", Image(64, 64, 3, 0.5f));
    writePng8(dir / "full.png", Image(64, 64, 3, 0.5f));
    for (const char* name : {"full.exr", "full.png"}) {
        std::ifstream in(dir / name, std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        for (std::size_t keep : {std::size_t(12), bytes.size() / 2, bytes.size() - 3}) {
            const fs::path cut = dir / ("cut-" + std::to_string(keep) + "-" + name);
            std::ofstream(cut, std::ios::binary).write(bytes.data(), std::streamsize(keep));
            const std::string m = test::errorMessageOf([&] { (void)readImage(cut); });
            INFO(name << " cut at " << keep << ": " << m);
            CHECK(m.find(cut.string()) != std::string::npos);
            CHECK(m.find('\n') == std::string::npos);
        }
    }
    // The content decides, not the name: an EXR expected where a PNG lies is refused unread.
    const std::string m = test::errorMessageOf([&] {
        (void)readImage(dir / "full.png", ImageExpectation{0, 0, ImageFormat::Exr});
    });
    CHECK(m.find("a PNG file") != std::string::npos);
    CHECK(m.find("expected OpenEXR") != std::string::npos);
}
