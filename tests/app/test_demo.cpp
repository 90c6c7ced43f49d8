// The demo's pipeline end to end at a reduced size: every figure its index lists is a real image.
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <set>

#include <catch2/catch.hpp>

#include "anicoat/core/dataset/image_io.h"
#include "browser_check.h"
#include "support/temp_dir.h"

namespace fs = std::filesystem;

TEST_CASE("anicoat demo runs end to end and its report shows every figure it lists", "[demo][slow]") {
    anicoat::test::TempDir tmp("demo");
    const fs::path exe = fs::path(ANICOAT_BINARY_DIR) / "app" / "anicoat";
    const fs::path out = tmp / "report";
    const std::string cmd = exe.string() + " demo --quick --size 16 --render-size 96 --out " + out.string() + " > " +
                            (tmp / "stdout.txt").string() + " 2>&1";
    const int rc = std::system(cmd.c_str());
    if (rc != 0) {
        std::ifstream log(tmp / "stdout.txt");
        std::string all((std::istreambuf_iterator<char>(log)), {});
        FAIL("demo failed:\n" << all);
    }
    std::ifstream in(out / "index.html");
    REQUIRE(in);
    const std::string html((std::istreambuf_iterator<char>(in)), {});
    const std::regex img("<img src=\"([^\"]+)\"");
    std::set<std::string> files;
    for (auto it = std::sregex_iterator(html.begin(), html.end(), img); it != std::sregex_iterator(); ++it)
        files.insert((*it)[1]);
    // One aligned coating: slices, three Fig. 14 layouts (sphere, car, bonnet close-up), the fit;
    // one isotropic target: transfer pair and the two alignments.
    CHECK(files.size() >= 7);
    CHECK(std::any_of(files.begin(), files.end(),
                      [](const std::string& f) { return f.find("fig14-bonnet") != std::string::npos; }));
    CHECK(std::any_of(files.begin(), files.end(),
                      [](const std::string& f) { return f.find("fig14-car") != std::string::npos; }));
    for (const std::string& f : files) {
        INFO(f);
        REQUIRE(fs::is_regular_file(out / f));
        const anicoat::Image image = anicoat::readImage(out / f);
        CHECK(image.width() > 50);
        CHECK(image.height() > 50);
        // Not a blank picture: some pixels differ from the first one.
        bool varied = false;
        for (std::size_t i = 0; i < image.values().size() && !varied; ++i)
            varied = image.values()[i] != image.values()[0];
        CHECK(varied);
    }
    // The videos: per aligned coating a turntable and an alignment sweep, the transfer's before/after.
    const std::regex video("<source src=\"([^\"]+)\"");
    std::set<std::string> videos;
    for (auto it = std::sregex_iterator(html.begin(), html.end(), video); it != std::sregex_iterator(); ++it)
        videos.insert((*it)[1]);
    CHECK(videos.size() == 4);
    for (const std::string& v : videos) CHECK(fs::file_size(out / v) > 1000);
    // As a reader sees it: every image and video loads in headless Chromium, no console error.
    const auto b = anicoat::test::checkInBrowser(out / "index.html", out / "screenshot.png");
    INFO(b.log);
    REQUIRE(b.ran);
    CHECK(b.images == static_cast<int>(files.size()));
    CHECK(b.videos == 4);
    CHECK(b.broken == 0);
    INFO(b.brokenList);
    CHECK(b.consoleErrors.empty());
    if (const char* keep = std::getenv("ANICOAT_KEEP_DEMO"))
        fs::copy(out, keep, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    // The validation tables are there, with numbers.
    CHECK(html.find("Reconstruction against the full reference") != std::string::npos);
    CHECK(html.find("psychophysical") != std::string::npos);
    CHECK(html.find("Parametric model fits") != std::string::npos);
    CHECK(html.find("anicoat synth") != std::string::npos);
}

#include <random>

#include "demo_metrics.h"

TEST_CASE("demo image distance: zero for equal renders, pooling forgives displaced sparkle", "[demo]") {
    using anicoat::Image;
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Image a(64, 64, 3, 0.0f), b(64, 64, 3, 0.0f), c(64, 64, 3, 0.0f);
    // a and b: the same mean level with sparkle at different pixels; c: a darker copy of a.
    for (int y = 8; y < 56; ++y)
        for (int x = 8; x < 56; ++x)
            for (int ch = 0; ch < 3; ++ch) {
                a.at(x, y, ch) = (x + y) % 4 == 0 ? 2.0f : 0.2f;
                b.at(x, y, ch) = (x + y) % 4 == 2 ? 2.0f : 0.2f;
                c.at(x, y, ch) = 0.4f * a.at(x, y, ch) * (0.9f + 0.1f * u(rng));
            }
    CHECK(anicoat::cli::meanDeltaE76(a, a) == Approx(0.0).margin(1e-9));
    CHECK(anicoat::cli::pooledDeltaE76(a, a) == Approx(0.0).margin(1e-9));
    const double perPixel = anicoat::cli::meanDeltaE76(b, a);
    const double pooled = anicoat::cli::pooledDeltaE76(b, a);
    CHECK(perPixel > 10.0);
    CHECK(pooled < 0.2 * perPixel);
    // A real change of level stays visible after pooling.
    CHECK(anicoat::cli::pooledDeltaE76(c, a) > 5.0 * pooled);
    CHECK(anicoat::cli::relativeScore(2.0, 4.0) == Approx(5.0));
    CHECK_THROWS(anicoat::cli::meanDeltaE76(Image(4, 4, 3), Image(5, 4, 3)));
}
