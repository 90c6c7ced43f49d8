// The report in a real browser (headless Chromium): images and videos load, and the check fails
// for a broken image and an undecodable video.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/plot/plot.h"
#include "browser_check.h"
#include "report_html.h"
#include "support/run_anicoat.h"
#include "support/temp_dir.h"
#include "support/test_coating.h"

using namespace anicoat;
namespace fs = std::filesystem;

TEST_CASE("A report's images and videos load in headless Chromium; broken ones are caught", "[browser][slow]") {
    test::TempDir dir("browser");
    saveCoating(test::analyticCoating(16), dir / "coat");
    const test::CommandRun r =
        test::runAnicoat("render --coating " + (dir / "coat").string() +
                             " --mode iso --size 96x64 --sweep orbit:0:90:15 --out " + (dir / "rep/v.webm").string(),
                         dir);
    INFO(r.output);
    REQUIRE(r.status == 0);
    plot::HeatMap h;
    h.title = "θh, φh: descenders gjpqy";
    h.values = {0, 1, 2, 3};
    h.rows = h.cols = 2;
    plot::savePng(dir / "rep/h.png", plot::renderHeatMap(h, 240, 180));

    cli::HtmlReport good("good");
    good.figure({"h.png", "heat map", "", {}});
    good.videos({{"v.webm"}, {"(a) orbit"}, "video", "", {}});
    good.write(dir / "rep");
    const auto ok = test::checkInBrowser(dir / "rep/index.html", dir / "good.png");
    INFO(ok.log);
    REQUIRE(ok.ran);
    CHECK(ok.images == 1);
    CHECK(ok.videos == 1);
    CHECK(ok.broken == 0);
    CHECK(ok.consoleErrors.empty());
    REQUIRE(fs::is_regular_file(dir / "good.png"));
    CHECK(readImage(dir / "good.png").width() == 1280);

    // Negative control: a missing image and a video that is not one.
    std::ofstream(dir / "rep/bad.webm") << "not a video";
    cli::HtmlReport bad("bad");
    bad.figure({"missing.png", "missing", "", {}});
    bad.videos({{"bad.webm"}, {"bad"}, "bad video", "", {}});
    bad.write(dir / "rep");
    const auto no = test::checkInBrowser(dir / "rep/index.html", dir / "bad.png");
    INFO(no.log);
    REQUIRE(no.ran);
    CHECK(no.broken == 2);
    CHECK(no.brokenList.find("missing.png") != std::string::npos);
    CHECK(no.brokenList.find("bad.webm") != std::string::npos);
    CHECK_FALSE(no.consoleErrors.empty());
}
