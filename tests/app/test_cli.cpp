// `anicoat render` and `anicoat figure` end to end (the built executable), and the shader
// library's search order and fallbacks.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "anicoat/app/coating_renderer.h"
#include "anicoat/app/shader_library.h"
#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/image_io.h"
#include "support/hostile_files.h"
#include "support/run_anicoat.h"
#include "support/run_limited.h"
#include "support/temp_dir.h"
#include "support/render_fixture.h"
#include "support/test_coating.h"

using namespace anicoat;

namespace {

using Run = test::CommandRun;

Run anicoatCmd(const std::string& args, const test::TempDir& dir) { return test::runAnicoat(args, dir); }

}  // namespace

TEST_CASE("anicoat render writes PNG, EXR and sweeps, and rejects bad input in one line", "[cli][gpu][long]") {
    test::TempDir dir("render");
    saveCoating(test::analyticCoating(16), dir / "coat");
    const std::string coat = " --coating " + (dir / "coat").string();

    Run r = anicoatCmd("render" + coat + " --size 64x48 --out " + (dir / "a.png").string(), dir);
    INFO(r.output);
    REQUIRE(r.status == 0);
    const Image png = readImage(dir / "a.png");
    CHECK(png.width() == 64);
    CHECK(png.height() == 48);

    r = anicoatCmd("render" + coat + " --mode shift --mesh car --size 64x64 --out " + (dir / "b.exr").string(), dir);
    REQUIRE(r.status == 0);
    const Image exr = readImage(dir / "b.exr");
    CHECK(meanLuminance(exr) > 0.0);

    r = anicoatCmd(
        "render" + coat + " --mode iso --size 32x32 --sweep alignment:0:90:45 --out " + (dir / "s.png").string(), dir);
    REQUIRE(r.status == 0);
    for (const char* f : {"s_0000.png", "s_0001.png", "s_0002.png"}) CHECK(std::filesystem::exists(dir / f));
    CHECK_FALSE(std::filesystem::exists(dir / "s_0003.png"));

    saveParams(dir / "p.json", AnisoModelParams{});
    r = anicoatCmd("figure" + coat + " --params " + (dir / "p.json").string() + " --size 48x48 --out " +
                       (dir / "fig.png").string(),
                   dir);
    REQUIRE(r.status == 0);
    CHECK(readImage(dir / "fig.png").width() == 4 * 48 + 3 * 4);

    // Bad input: exit status 1 and a message naming the problem.
    std::ofstream(dir / "broken.gltf") << "{\"asset\": {\"version\": \"2.0\"}, \"buffers\": [";
    r = anicoatCmd("render" + coat + " --mesh " + (dir / "broken.gltf").string() + " --out " + (dir / "c.png").string(),
                   dir);
    CHECK(r.status == 1);
    CHECK(r.output.find("broken.gltf") != std::string::npos);
    r = anicoatCmd("render" + coat + " --mode bogus", dir);
    CHECK(r.status == 1);
    CHECK(r.output.find("unknown render mode") != std::string::npos);
    r = anicoatCmd("render" + coat + " --mode parametric --out " + (dir / "d.png").string(), dir);
    CHECK(r.status == 1);
    CHECK(r.output.find("--params") != std::string::npos);
    r = anicoatCmd("render" + coat + " --camera 1,2,3 --out " + (dir / "e.png").string(), dir);
    CHECK(r.status == 1);
    CHECK(r.output.find("--camera") != std::string::npos);
    r = anicoatCmd("render" + coat + " --out " + (dir / "f.jpg").string(), dir);
    CHECK(r.status == 1);
    CHECK(r.output.find(".exr or .png") != std::string::npos);
}

TEST_CASE("Shaders come from the first directory that has them, else the embedded copy", "[gpu]") {
    test::TempDir dir("shaders");
    const ShaderLibrary lib({dir.path()});
    CHECK(lib.load("surface_coating.frag").origin == "embedded");
    CHECK(lib.load("surface_coating.frag").text.find("halfDiffAngles") != std::string::npos);  // include expanded
    std::ofstream(dir / "bench_floor.frag") << "// local copy\n";
    CHECK(lib.load("bench_floor.frag").origin == (dir / "bench_floor.frag").string());
    CHECK_THROWS_AS(lib.load("missing.frag"), Error);
    CHECK_THROWS_AS(lib.load("../etc/passwd"), Error);
    CHECK(embeddedShader("common_shading.glsl") != nullptr);

    // A broken shader on reload is reported and the working one stays.
    std::ofstream(dir / "surface_coating.frag") << "#version 330 core\nthis does not compile\n";
    RendererOptions o;
    o.shaders = ShaderLibrary({dir.path()});
    test::gl();  // the context
    CHECK_THROWS_WITH(CoatingRenderer(HeadlessContext::getProcAddress(), o), Catch::Contains("surface_coating.frag"));
    CoatingRenderer& r = test::gl().renderer;
    r.setCoating(test::analyticCoating(16));
    r.setMesh(makeUvSphere(1.0, 16, 8));
    r.setSettings(test::testSettings());
    CHECK(r.render(16, 16));
    CHECK(r.reloadShaders());  // the default library: the source tree's copies
}

// --- hostile input ------------------------------------------------------------------------------

namespace {

struct HostileCase {
    std::string name;
    std::function<std::vector<std::string>(const test::TempDir&)> setup;  // returns the arguments
    std::vector<std::string> mustName;                                    // substrings of the line
};

std::string readText(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

void writeText(const std::filesystem::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

// Replaces the first `from` in the coating's manifest.
void patchManifest(const std::filesystem::path& coat, const std::string& from, const std::string& to) {
    std::string m = readText(coat / kManifestName);
    const auto at = m.find(from);
    REQUIRE(at != std::string::npos);
    m.replace(at, from.size(), to);
    writeText(coat / kManifestName, m);
}

std::filesystem::path goodCoating(const test::TempDir& d) {
    saveCoating(test::analyticCoating(8), d / "coat");
    return d / "coat";
}

std::string exe() { return std::string(ANICOAT_BINARY_DIR) + "/app/anicoat"; }

}  // namespace

TEST_CASE("hostile inputs: each exits 1 with one line naming the file, field or option, fast and small",
          "[cli][hostile][long]") {
    namespace fs = std::filesystem;
    const std::vector<HostileCase> cases = {
        {"provenance nested 150,000 arrays deep (info)",
         [](const test::TempDir& d) {
             const fs::path c = goodCoating(d);
             patchManifest(c, "\"provenance\":", "\"provenance\": " + test::deepJsonArray(150000) + ", \"p2\":");
             return std::vector<std::string>{exe(), "info", c.string()};
         },
         {"coating.json", "nests deeper than 64"}},
        {"provenance nested 150,000 arrays deep (fit)",
         [](const test::TempDir& d) {
             const fs::path c = goodCoating(d);
             patchManifest(c, "\"provenance\":", "\"provenance\": " + test::deepJsonArray(150000) + ", \"p2\":");
             return std::vector<std::string>{exe(), "fit", c.string(), "--out", (d / "p.json").string(), "--no-plot"};
         },
         {"coating.json", "nests deeper"}},
        {"EXR tile whose header claims 14000 x 14000 pixels",
         [](const test::TempDir& d) {
             const fs::path c = goodCoating(d);
             const fs::path tile = fs::directory_iterator(c / "characteristic")->path();
             test::writeHugeExrHeader(tile, 14000, 14000);
             return std::vector<std::string>{exe(), "info", c.string()};
         },
         {"14000x14000", "the tile is 8x8"}},
        {"manifest grid of 6000 x 6000 (a 100 kB file)",
         [](const test::TempDir& d) {
             const fs::path c = goodCoating(d);
             std::string axis = "[0";
             for (int i = 1; i < 6000; ++i) axis += "," + std::to_string(i * 0.01);
             axis += "]";
             std::string m = readText(c / kManifestName);
             const auto a = m.find("\"theta_h_deg\": [");
             const auto e = m.find(']', a);
             m.replace(a, e - a + 1, "\"theta_h_deg\": " + axis);
             const auto p = m.find("\"phi_h_deg\": [");
             const auto pe = m.find(']', p);
             m.replace(p, pe - p + 1, "\"phi_h_deg\": " + axis);
             writeText(c / kManifestName, m);
             return std::vector<std::string>{exe(), "info", c.string()};
         },
         {"coating.json", "grid.theta_h_deg", "at most 1024"}},
        {"tile width_px 3e9 (no int wraparound)",
         [](const test::TempDir& d) {
             const fs::path c = goodCoating(d);
             patchManifest(c, "\"width_px\": 8", "\"width_px\": 3000000000");
             return std::vector<std::string>{exe(), "info", c.string()};
         },
         {"coating.json", "tile.width_px", "outside"}},
        {"mistyped manifest field phi_d_deg as a string",
         [](const test::TempDir& d) {
             const fs::path c = goodCoating(d);
             patchManifest(c, "\"phi_d_deg\": 90.0", "\"phi_d_deg\": \"90\"");
             return std::vector<std::string>{exe(), "info", c.string()};
         },
         {"coating.json", "characteristic.images[0].phi_d_deg", "must be a number, is string"}},
        {"a PNG renamed .exr as a coating tile",
         [](const test::TempDir& d) {
             const fs::path c = goodCoating(d);
             const fs::path tile = fs::directory_iterator(c / "characteristic")->path();
             fs::remove(tile);
             writePng8(d / "tile.png", Image(8, 8, 3));
             fs::rename(d / "tile.png", tile);
             return std::vector<std::string>{exe(), "info", c.string()};
         },
         {".exr", "PNG by its content"}},
        {"anisotropic.csv value 0.5abc",
         [](const test::TempDir& d) {
             const fs::path c = goodCoating(d);
             std::string csv = readText(c / "anisotropic.csv");
             const auto nl = csv.find('\n', csv.find('\n') + 1);  // end of line 2
             const auto comma = csv.rfind(',', nl);
             csv.replace(comma + 1, nl - comma - 1, "0.5abc");
             writeText(c / "anisotropic.csv", csv);
             return std::vector<std::string>{exe(), "info", c.string()};
         },
         {"anisotropic.csv", "line 2"}},
        {"a symbolic link in the coating that leads outside",
         [](const test::TempDir& d) {
             const fs::path c = goodCoating(d);
             writeText(d / "secret.txt", "x");
             fs::create_symlink(d / "secret.txt", c / "extra.txt");
             return std::vector<std::string>{exe(), "info", c.string()};
         },
         {"extra.txt", "symbolic link that leaves the coating folder"}},
        {"import --crop with int overflow 2147483000,0,1000,4",
         [](const test::TempDir& d) {
             fs::create_directories(d / "imgs");
             writeExr(d / "imgs" / "th00_td00_ph000.exr", Image(8, 8, 3));
             return std::vector<std::string>{
                 exe(), "import", (d / "imgs").string(), "--out", (d / "o").string(), "--crop", "2147483000,0,1000,4"};
         },
         {"--crop"}},
        {"import --crop a,b,c,d",
         [](const test::TempDir& d) {
             fs::create_directories(d / "imgs");
             writeExr(d / "imgs" / "th00_td00_ph000.exr", Image(8, 8, 3));
             return std::vector<std::string>{exe(),    "import", (d / "imgs").string(), "--out", (d / "o").string(),
                                             "--crop", "a,b,c,d"};
         },
         {"--crop X", "'a' is not an integer"}},
        {"import CSV naming ../secret.exr",
         [](const test::TempDir& d) {
             fs::create_directories(d / "imgs");
             writeExr(d / "secret.exr", Image(8, 8, 3));
             writeText(d / "a.csv", "file,theta_h_deg,theta_d_deg,phi_h_deg\n../secret.exr,0,0,0\n");
             return std::vector<std::string>{exe(),
                                             "import",
                                             (d / "imgs").string(),
                                             "--out",
                                             (d / "o").string(),
                                             "--angles",
                                             (d / "a.csv").string()};
         },
         {"a.csv line 2", "../secret.exr", "outside the image folder"}},
        {"import CSV naming an absolute path",
         [](const test::TempDir& d) {
             fs::create_directories(d / "imgs");
             writeExr(d / "secret.exr", Image(8, 8, 3));
             writeText(d / "a.csv",
                       "file,theta_h_deg,theta_d_deg,phi_h_deg\n" + (d / "secret.exr").string() + ",0,0,0\n");
             return std::vector<std::string>{exe(),
                                             "import",
                                             (d / "imgs").string(),
                                             "--out",
                                             (d / "o").string(),
                                             "--angles",
                                             (d / "a.csv").string()};
         },
         {"a.csv line 2", "outside the image folder"}},
        {"import of an EXR whose header claims 14000 x 14000 pixels",
         [](const test::TempDir& d) {
             fs::create_directories(d / "imgs");
             test::writeHugeExrHeader(d / "imgs" / "th00_td00_ph000.exr", 14000, 14000);
             return std::vector<std::string>{exe(), "import", (d / "imgs").string(), "--out", (d / "o").string()};
         },
         {"th00_td00_ph000.exr", "14000x14000"}},
        {"import CSV theta value 5abc",
         [](const test::TempDir& d) {
             fs::create_directories(d / "imgs");
             writeExr(d / "imgs" / "a.exr", Image(8, 8, 3));
             writeText(d / "a.csv", "file,theta_h_deg,theta_d_deg,phi_h_deg\r\na.exr,5abc,0,0\r\n");
             return std::vector<std::string>{exe(),
                                             "import",
                                             (d / "imgs").string(),
                                             "--out",
                                             (d / "o").string(),
                                             "--angles",
                                             (d / "a.csv").string()};
         },
         {"a.csv line 2 theta_h_deg", "'5abc' is not a number"}},
        {"slice --grid 899999:0.0001,24:15",
         [](const test::TempDir& d) {
             saveParams(d / "p.json", AnisoModelParams{});
             return std::vector<std::string>{exe(),
                                             "slice",
                                             (d / "p.json").string(),
                                             "--out",
                                             (d / "s.csv").string(),
                                             "--grid",
                                             "899999:0.0001,24:15"};
         },
         {"--grid", "at most 1024"}},
        {"synth --out below a regular file (an unwritable folder)",
         [](const test::TempDir& d) {
             writeText(d / "file", "x");
             return std::vector<std::string>{
                 exe(), "synth", "aligned-gold", "--size", "8", "--out", (d / "file" / "sub").string()};
         },
         {"file"}},
        {"synth --params nested 100,000 objects deep",
         [](const test::TempDir& d) {
             std::string j;
             for (int i = 0; i < 100000; ++i) j += "{\"a\":";
             j += "1" + std::string(100000, '}');
             writeText(d / "deep.json", j);
             return std::vector<std::string>{exe(),
                                             "synth",
                                             "aligned-gold",
                                             "--size",
                                             "8",
                                             "--out",
                                             (d / "o").string(),
                                             "--params",
                                             (d / "deep.json").string()};
         },
         {"deep.json", "nests deeper"}},
        {"slice with params nested 100,000 arrays deep",
         [](const test::TempDir& d) {
             writeText(d / "deep.json", test::deepJsonArray(100000));
             return std::vector<std::string>{exe(), "slice", (d / "deep.json").string(), "--out",
                                             (d / "s.csv").string()};
         },
         {"deep.json", "nests deeper"}},
    };
    double worstS = 0.0, worstMb = 0.0;
    for (const HostileCase& hc : cases) {
        test::TempDir d("hostile");
        const std::vector<std::string> args = hc.setup(d);
        const test::LimitedRun r = test::runLimited(args, (d / "log.txt").string(), 30.0);
        const auto lines = test::outputLines(r.output);
        INFO(hc.name << "\n  status " << r.status << ", " << r.wallS << " s, peak " << r.peakRssMb
                     << " MB\n  output: " << r.output);
        CHECK(r.status == 1);
        CHECK(lines.size() == 1);
        for (const std::string& s : hc.mustName) CHECK(r.output.find(s) != std::string::npos);
        CHECK(r.output.find("internal error") == std::string::npos);
        CHECK(r.wallS < 30.0);
        CHECK(r.peakRssMb < test::kHostilePeakRssMb);
        worstS = std::max(worstS, r.wallS);
        worstMb = std::max(worstMb, r.peakRssMb);
        std::printf("hostile: %-60s exit %d  %.2f s  %.0f MB\n", hc.name.c_str(), r.status, r.wallS, r.peakRssMb);
    }
    std::printf("hostile: %zu cases, slowest %.2f s, largest peak %.0f MB\n", cases.size(), worstS, worstMb);
}

TEST_CASE("validate lists a deep-nested or mistyped manifest in its problem lines, exit 1", "[cli][hostile]") {
    test::TempDir d("hostile-validate");
    const std::filesystem::path c = goodCoating(d);
    patchManifest(c, "\"provenance\":", "\"provenance\": " + test::deepJsonArray(150000) + ", \"p2\":");
    const test::LimitedRun r = test::runLimited({exe(), "validate", c.string()}, (d / "log.txt").string(), 30.0);
    INFO(r.output);
    CHECK(r.status == 1);
    CHECK(r.output.find("coating.json") != std::string::npos);
    CHECK(r.output.find("nests deeper") != std::string::npos);
    CHECK(r.peakRssMb < test::kHostilePeakRssMb);
}

TEST_CASE("render refuses a glTF nested 30,000 levels deep in one line", "[cli][hostile][gpu]") {
    test::TempDir d("hostile-gltf");
    const std::filesystem::path c = goodCoating(d);
    writeText(d / "deep.gltf", "{\"asset\":{\"version\":\"2.0\"},\"extras\":" + test::deepJsonArray(30000) + "}");
    const test::LimitedRun r = test::runLimited({exe(), "render", "--coating", c.string(), "--mesh",
                                                 (d / "deep.gltf").string(), "--out", (d / "x.png").string()},
                                                (d / "log.txt").string(), 30.0);
    std::printf("hostile: render with a glTF 30,000 levels deep: exit %d  %.2f s  %.0f MB\n", r.status, r.wallS,
                r.peakRssMb);
    INFO(r.output);
    CHECK(r.status == 1);
    CHECK(test::outputLines(r.output).size() == 1);
    CHECK(r.output.find("deep.gltf") != std::string::npos);
    CHECK(r.output.find("nests deeper") != std::string::npos);
    CHECK(r.peakRssMb < test::kHostilePeakRssMb);
}
