// anicoat render --sweep to videos and frame sequences, and --alignment-field on the command line.
// The videos are checked with Debian's ffprobe / ffmpeg (scripts/install-deps.sh).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "anicoat/core/dataset/coating.h"
#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/dataset/image.h"
#include "anicoat/core/dataset/image_io.h"
#include "support/run_anicoat.h"
#include "support/temp_dir.h"
#include "support/test_coating.h"

using namespace anicoat;

namespace {

std::string shell(const std::string& cmd) {
    std::string out;
    if (FILE* p = ::popen((cmd + " 2>&1").c_str(), "r")) {
        char buf[512];
        while (std::fgets(buf, sizeof buf, p)) out += buf;
        ::pclose(p);
    }
    return out;
}

// ffprobe's counted frames, size and duration (the container's).
std::map<std::string, std::string> probe(const std::filesystem::path& video) {
    std::istringstream in(
        shell("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
              "stream=nb_read_frames,width,height -show_entries format=duration -of default=nw=1 " +
              video.string()));
    std::map<std::string, std::string> m;
    std::string line;
    while (std::getline(in, line)) {
        const auto eq = line.find('=');
        if (eq != std::string::npos) m[line.substr(0, eq)] = line.substr(eq + 1);
    }
    return m;
}

double psnr(const Image& a, const Image& b) {
    double se = 0.0;
    for (std::size_t i = 0; i < a.values().size(); ++i) {
        const double d = a.values()[i] - b.values()[i];
        se += d * d;
    }
    const double mse = se / static_cast<double>(a.values().size());
    return mse > 0.0 ? 10.0 * std::log10(1.0 / mse) : INFINITY;
}

}  // namespace

TEST_CASE("Sweep videos have the stated frames, size and duration, and start with the still",
          "[cli][gpu][video][long]") {
    test::TempDir dir("sweep");
    saveCoating(test::analyticCoating(16), dir / "coat");
    const std::string base = "render --coating " + (dir / "coat").string() + " --mode iso --size 96x64 --exposure 0.5";
    // The still of the first frame's parameters: alignment 10°.
    test::CommandRun r = test::runAnicoat(base + " --alignment 10 --out " + (dir / "still.png").string(), dir);
    REQUIRE(r.status == 0);
    const Image still = readImage(dir / "still.png");

    SECTION("lossless mp4: 12 frames at 24 fps, first frame exactly the still") {
        r = test::runAnicoat(base + " --sweep alignment 10:120:10 --lossless --out " + (dir / "a.mp4").string(), dir);
        INFO(r.output);
        REQUIRE(r.status == 0);
        const auto p = probe(dir / "a.mp4");
        CHECK(p.at("nb_read_frames") == "12");
        CHECK(p.at("width") == "96");
        CHECK(p.at("height") == "64");
        CHECK(std::stod(p.at("duration")) == Approx(12.0 / 24.0).margin(0.01));
        shell("ffmpeg -loglevel error -y -i " + (dir / "a.mp4").string() + " -frames:v 1 " + (dir / "f0.png").string());
        const Image first = readImage(dir / "f0.png");
        REQUIRE(first.sameShape(still));
        CHECK(first == still);
        CHECK_FALSE(std::filesystem::exists(dir / "a.mp4.tmp"));
    }
    SECTION("lossy webm (VP9): frames, size, duration; the first frame's PSNR against the still") {
        r = test::runAnicoat(base + " --sweep orbit:0:90:15 --fps 10 --out " + (dir / "o.webm").string(), dir);
        INFO(r.output);
        REQUIRE(r.status == 0);
        const auto p = probe(dir / "o.webm");
        CHECK(p.at("nb_read_frames") == "7");
        CHECK(p.at("width") == "96");
        CHECK(p.at("height") == "64");
        CHECK(std::stod(p.at("duration")) == Approx(0.7).margin(0.02));
        r = test::runAnicoat(base + " --out " + (dir / "still0.png").string(), dir);
        REQUIRE(r.status == 0);
        shell("ffmpeg -loglevel error -y -i " + (dir / "o.webm").string() + " -frames:v 1 " +
              (dir / "w0.png").string());
        const double db = psnr(readImage(dir / "w0.png"), readImage(dir / "still0.png"));
        WARN("webm first frame vs still: PSNR " << db << " dB");
        CHECK(db > 35.0);
    }
    SECTION("animated webp: one ANMF chunk per frame") {
        r = test::runAnicoat(base + " --sweep light:0:60:20 --out " + (dir / "l.webp").string(), dir);
        INFO(r.output);
        REQUIRE(r.status == 0);
        std::ifstream in(dir / "l.webp", std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        CHECK(bytes.substr(0, 4) == "RIFF");
        CHECK(bytes.substr(8, 4) == "WEBP");
        std::size_t frames = 0;
        for (auto pos = bytes.find("ANMF"); pos != std::string::npos; pos = bytes.find("ANMF", pos + 4)) ++frames;
        CHECK(frames == 4);
    }
    SECTION("frame sequence with a printf pattern, folder created") {
        r = test::runAnicoat(base + " --sweep alignment:10:30:10 --out " + (dir / "seq/frame_%04d.png").string(), dir);
        INFO(r.output);
        REQUIRE(r.status == 0);
        CHECK(readImage(dir / "seq/frame_0000.png") == still);
        CHECK(std::filesystem::exists(dir / "seq/frame_0002.png"));
        CHECK_FALSE(std::filesystem::exists(dir / "seq/frame_0003.png"));
    }
    SECTION("env-rotate turns the environment: the first frame is the still, a half turn differs") {
        const std::string env = " --env studio --samples 8 --tonemap clip";
        r = test::runAnicoat(base + env + " --env-rotate 30 --out " + (dir / "env0.png").string(), dir);
        REQUIRE(r.status == 0);
        r = test::runAnicoat(
            base + env + " --env-rotate 30 --sweep env-rotate:30:210:90 --out " + (dir / "env/f_%04d.png").string(),
            dir);
        INFO(r.output);
        REQUIRE(r.status == 0);
        const Image e0 = readImage(dir / "env0.png"), f0 = readImage(dir / "env/f_0000.png");
        const Image f2 = readImage(dir / "env/f_0002.png");
        REQUIRE(f0.sameShape(e0));
        CHECK_FALSE(std::filesystem::exists(dir / "env/f_0003.png"));
        double first = 0.0, half = 0.0;
        for (std::size_t i = 0; i < e0.values().size(); ++i) {
            first = std::max(first, double(std::fabs(f0.values()[i] - e0.values()[i])));
            half += std::fabs(f2.values()[i] - e0.values()[i]);
        }
        CHECK(first <= 1.0 / 255.0 + 1e-6);  // one 8-bit level: the lights turned back and forth
        CHECK(half / e0.values().size() > 0.01);
    }
    SECTION("bad sweeps fail in one line before rendering") {
        r = test::runAnicoat(base + " --sweep env-rotate:0:90:10 --out " + (dir / "e.webm").string(), dir);
        CHECK(r.status == 1);
        CHECK(r.output.find("env-rotate needs --env") != std::string::npos);
        r = test::runAnicoat(base + " --sweep spin:0:90:10 --out " + (dir / "e.webm").string(), dir);
        CHECK(r.status == 1);
        CHECK(r.output.find("spin") != std::string::npos);
        r = test::runAnicoat(base + " --sweep orbit:0:90:10 --out " + (dir / "e.avi").string(), dir);
        CHECK(r.status == 1);
        CHECK(r.output.find(".mp4, .webm, .webp or .png") != std::string::npos);
        CHECK_FALSE(std::filesystem::exists(dir / "e.webm"));
    }
}

TEST_CASE("anicoat render and figure read --alignment-field; bad fields fail naming the field",
          "[cli][gpu][alignment]") {
    test::TempDir dir("fieldcli");
    saveCoating(test::analyticCoating(16), dir / "coat");
    // Reference mode: the isotropic one would not see the direction at all.
    const std::string base =
        "render --coating " + (dir / "coat").string() + " --mode reference --size 64x64 --exposure 0";
    std::ofstream(dir / "u.json") << R"({"kind": "uniform", "angleDeg": 30})";
    std::ofstream(dir / "r.json") << R"({"kind": "radial", "centre": [0, 0.1, 1]})";
    test::CommandRun r = test::runAnicoat(base + " --alignment 30 --out " + (dir / "a.png").string(), dir);
    REQUIRE(r.status == 0);
    r = test::runAnicoat(
        base + " --alignment-field " + (dir / "u.json").string() + " --out " + (dir / "u.png").string(), dir);
    INFO(r.output);
    REQUIRE(r.status == 0);
    CHECK(readImage(dir / "u.png") == readImage(dir / "a.png"));  // a uniform field is --alignment
    r = test::runAnicoat(
        base + " --alignment-field " + (dir / "r.json").string() + " --out " + (dir / "r.png").string(), dir);
    REQUIRE(r.status == 0);
    CHECK_FALSE(readImage(dir / "r.png") == readImage(dir / "a.png"));
    r = test::runAnicoat("figure --coating " + (dir / "coat").string() + " --size 48x48 --alignment-field " +
                             (dir / "r.json").string() + " --out " + (dir / "fig.png").string(),
                         dir);
    // The analytic coating has its full set, so the figure runs.
    CHECK(r.status == 0);

    std::ofstream(dir / "bad.json") << R"({"kind": "swirl", "twistDegPerMm": "fast"})";
    r = test::runAnicoat(
        base + " --alignment-field " + (dir / "bad.json").string() + " --out " + (dir / "b.png").string(), dir);
    CHECK(r.status == 1);
    CHECK(r.output.find("bad.json: twistDegPerMm: must be a number") != std::string::npos);
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
    std::ofstream(dir / "img.json") << R"({"kind": "angle-map", "image": "missing.png"})";
    r = test::runAnicoat(
        base + " --alignment-field " + (dir / "img.json").string() + " --out " + (dir / "b.png").string(), dir);
    CHECK(r.status == 1);
    CHECK(r.output.find("img.json: image: ") != std::string::npos);
    CHECK(r.output.find("missing.png") != std::string::npos);
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
    CHECK_FALSE(std::filesystem::exists(dir / "b.png"));
}
