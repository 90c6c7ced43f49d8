// `anicoat render` / `figure` with an environment, end to end (the built executable).
#include <filesystem>
#include <fstream>

#include <catch2/catch.hpp>

#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/dataset/image_io.h"
#include "support/run_anicoat.h"
#include "support/temp_dir.h"
#include "support/test_coating.h"

using namespace anicoat;

namespace {

int lines(const std::string& s) {
    int n = 0;
    for (char c : s) n += c == '\n';
    return n;
}

}  // namespace

TEST_CASE("anicoat render with an environment, and bad environments in one line", "[cli][gpu][environment][long]") {
    test::TempDir dir("render-env");
    saveCoating(test::analyticCoating(16), dir / "coat");
    const std::string coat = " --coating " + (dir / "coat").string();

    test::CommandRun r = test::runAnicoat("render" + coat +
                                              " --env studio --coat on --samples 8 --size 64x48 "
                                              "--supersample 2 --tonemap agx --out " +
                                              (dir / "a.png").string(),
                                          dir);
    INFO(r.output);
    REQUIRE(r.status == 0);
    CHECK(r.output.find("environment studio (8 lights), coat on, agx") != std::string::npos);
    const Image png = readImage(dir / "a.png");
    CHECK(png.width() == 64);
    CHECK(png.height() == 48);
    // The blurred studio fills the background: no black corner.
    CHECK(png.at(0, 0, 1) > 0.05f);

    r = test::runAnicoat("figure" + coat +
                             " --env studio --samples 4 --background 0.2,0.2,0.2 --ground off --size 32x32 "
                             "--exposure 0 --tonemap clip --out " +
                             (dir / "fig.png").string(),
                         dir);
    REQUIRE(r.status == 0);
    // The colour background 0.2 (linear) at 0 EV, clipped: sRGB 0.484 (the first panel's
    // bottom-left corner: its label sits top left, the difference insets bottom right).
    CHECK(readImage(dir / "fig.png").at(0, 31, 1) == Approx(0.484).margin(0.006));

    // Bad environments: exit status 1, one line naming the file.
    std::ofstream(dir / "broken.exr") << "not an image";
    writeExr(dir / "square.exr", Image(16, 16, 3, 1.0f), PixelStorage::Float);
    Image nan(16, 8, 3, 1.0f);
    nan.at(3, 3, 0) = std::nanf("");
    writeExr(dir / "nan.exr", nan, PixelStorage::Float);
    for (const char* f : {"missing.exr", "broken.exr", "square.exr", "nan.exr"}) {
        const std::string path = (dir / f).string();
        r = test::runAnicoat("render" + coat + " --env " + path + " --size 16x16 --out " + (dir / "x.png").string(),
                             dir);
        INFO(f << ": " << r.output);
        CHECK(r.status == 1);
        CHECK(r.output.find(path) != std::string::npos);
        CHECK(lines(r.output) == 1);
    }
    r = test::runAnicoat("render" + coat + " --background env --out " + (dir / "x.png").string(), dir);
    CHECK(r.status == 1);
    CHECK(r.output.find("--env") != std::string::npos);
    r = test::runAnicoat("render" + coat + " --env studio --tonemap filmic --out " + (dir / "x.png").string(), dir);
    CHECK(r.status == 1);
    CHECK(r.output.find("filmic") != std::string::npos);
}
