// The demo's pipeline end to end at a reduced size: every figure its index lists is a real image.
#include <cstdlib>
#include <fstream>
#include <regex>
#include <set>

#include <catch2/catch.hpp>

#include "anicoat/core/image_io.h"
#include "common/temp_dir.h"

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
    // One aligned coating: slices, two Fig. 14 layouts, the fit; one isotropic target: transfer
    // pair and the two alignments.
    CHECK(files.size() >= 6);
    for (const std::string& f : files) {
        INFO(f);
        REQUIRE(fs::is_regular_file(out / f));
        const anicoat::Image image = anicoat::readImage(out / f);
        CHECK(image.width() > 50);
        CHECK(image.height() > 50);
        // Not a blank picture: some pixels differ from the first one.
        bool varied = false;
        for (std::size_t i = 0; i < image.values().size() && !varied; ++i) varied = image.values()[i] != image.values()[0];
        CHECK(varied);
    }
    // The validation tables are there, with numbers.
    CHECK(html.find("Reconstruction against the full reference") != std::string::npos);
    CHECK(html.find("psychophysical") != std::string::npos);
    CHECK(html.find("Parametric model fits") != std::string::npos);
    CHECK(html.find("anicoat synth") != std::string::npos);
}
