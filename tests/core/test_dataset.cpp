#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/atomic_file.h"
#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/dataset/grid_json.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/util/json_limits.h"
#include "anicoat/core/util/parse_number.h"
#include "support/temp_dir.h"

using namespace anicoat;
namespace fs = std::filesystem;

namespace {

Image randomImage(int w, int h, std::mt19937& rng, float scale) {
    std::uniform_real_distribution<float> u(0.0f, scale);
    Image img(w, h, 3);
    for (float& v : img.values()) v = u(rng);
    roundToHalf(img);
    return img;
}

// A small coating with all three parts: 3 x 2 x 4 grid, 8 x 6 tiles.
Coating smallCoating(bool withFull = true) {
    Coating c;
    c.name = "small";
    c.grid = AngularGrid::uniformDeg(3, 5.0, 2, 15.0, 4, 90.0, 90.0);
    c.tileWidthPx = 8;
    c.tileHeightPx = 6;
    c.pixelPitchUm = 42.0;
    c.provenance = {{"source", "test"}};
    std::mt19937 rng(42);
    CharacteristicSlice ch;
    ch.phi_h = degToRad(90.0);
    for (std::size_t i = 0; i < c.grid.nTheta_h() * c.grid.nTheta_d(); ++i)
        ch.images.push_back(randomImage(8, 6, rng, 3.0f));
    c.characteristic = ch;
    AnisotropicSlice an;
    std::uniform_real_distribution<double> u(0.01, 5.0);
    for (std::size_t i = 0; i < c.grid.nTheta_h() * c.grid.nPhi_h(); ++i) an.values.push_back(u(rng));
    c.anisotropic = an;
    if (withFull) {
        FullSet f;
        for (std::size_t i = 0; i < c.grid.nTheta_h() * c.grid.nTheta_d() * c.grid.nPhi_h(); ++i)
            f.images.push_back(randomImage(8, 6, rng, 2.0f));
        c.full = f;
    }
    return c;
}

nlohmann::json readManifest(const fs::path& dir) {
    std::ifstream in(dir / kManifestName);
    return nlohmann::json::parse(in);
}

void writeManifest(const fs::path& dir, const nlohmann::json& m) {
    std::ofstream out(dir / kManifestName);
    out << m.dump(1);
}

// The single problem of a folder after one defect was injected.
DatasetIssue onlyIssue(const fs::path& dir) {
    const auto issues = validateDataset(dir);
    INFO("issues found: " << issues.size());
    for (const auto& i : issues) UNSCOPED_INFO(i.message);
    REQUIRE(issues.size() >= 1);
    return issues.front();
}

std::string firstCharFile(const fs::path& dir) {
    return readManifest(dir)["characteristic"]["images"][0]["file"].get<std::string>();
}

}  // namespace

TEST_CASE("dataset save/load round trip is bit-exact for half floats", "[dataset]") {
    test::TempDir tmp("ds");
    const Coating c = smallCoating();
    saveCoating(c, tmp / "coat");
    CHECK(validateDataset(tmp / "coat").empty());
    const Coating back = loadCoating(tmp / "coat");
    CHECK(back.name == c.name);
    CHECK(back.grid == c.grid);
    CHECK(back.tileWidthPx == 8);
    CHECK(back.tileHeightPx == 6);
    CHECK(back.pixelPitchUm == 42.0);
    CHECK(back.provenance == c.provenance);
    REQUIRE(back.characteristic);
    CHECK(back.characteristic->phi_h == c.characteristic->phi_h);
    REQUIRE(back.characteristic->images.size() == c.characteristic->images.size());
    for (std::size_t i = 0; i < c.characteristic->images.size(); ++i)
        REQUIRE(back.characteristic->images[i] == c.characteristic->images[i]);
    REQUIRE(back.anisotropic);
    CHECK(back.anisotropic->values == c.anisotropic->values);
    REQUIRE(back.full);
    for (std::size_t i = 0; i < c.full->images.size(); ++i) REQUIRE(back.full->images[i] == c.full->images[i]);
}

TEST_CASE("file names carry the angles and the manifest all four angles", "[dataset]") {
    test::TempDir tmp("ds");
    saveCoating(smallCoating(), tmp / "coat");
    CHECK(fs::exists(tmp / "coat/characteristic/th05.00_td15.00.exr"));
    CHECK(fs::exists(tmp / "coat/full/th10.00_td15.00_ph270.00.exr"));
    const auto m = readManifest(tmp / "coat");
    const auto& e = m["characteristic"]["images"][3];
    CHECK(e.contains("theta_h_deg"));
    CHECK(e.contains("theta_d_deg"));
    CHECK(e["phi_h_deg"].get<double>() == 90.0);
    CHECK(e["phi_d_deg"].get<double>() == 90.0);
}

TEST_CASE("actual angles survive the round trip", "[dataset]") {
    test::TempDir tmp("ds");
    Coating c = smallCoating(false);
    c.anisotropic->actual.assign(c.anisotropic->values.size(), HalfDiff{0.1, 0.2, degToRad(2.0), degToRad(90.0)});
    c.characteristic->actual.assign(c.characteristic->images.size(), HalfDiff{0.3, 0.4, 0.5, degToRad(90.0)});
    saveCoating(c, tmp / "coat");
    const Coating back = loadCoating(tmp / "coat");
    REQUIRE(back.anisotropic->actual.size() == c.anisotropic->actual.size());
    CHECK(back.anisotropic->actual[5].theta_d == Approx(degToRad(2.0)));
    REQUIRE(back.characteristic->actual.size() == c.characteristic->actual.size());
    CHECK(back.characteristic->actual[2].theta_d == Approx(0.5));
}

TEST_CASE("bad dataset: missing manifest", "[dataset][bad]") {
    test::TempDir tmp("ds");
    saveCoating(smallCoating(false), tmp / "coat");
    fs::remove(tmp / "coat" / kManifestName);
    const DatasetIssue i = onlyIssue(tmp / "coat");
    CHECK(i.problem == DatasetProblem::MissingManifest);
    CHECK_THROWS_AS(loadCoating(tmp / "coat"), FormatError);
    CHECK_THROWS_WITH(loadCoating(tmp / "coat"), Catch::Contains("coating.json"));
}

TEST_CASE("bad dataset: manifest is not JSON", "[dataset][bad]") {
    test::TempDir tmp("ds");
    saveCoating(smallCoating(false), tmp / "coat");
    std::ofstream(tmp / "coat" / kManifestName) << "{ not json";
    const DatasetIssue i = onlyIssue(tmp / "coat");
    CHECK(i.problem == DatasetProblem::BadManifest);
    CHECK_THAT(i.message, Catch::Contains("coating.json") && Catch::Contains("JSON"));
}

TEST_CASE("bad dataset: unknown format version", "[dataset][bad]") {
    test::TempDir tmp("ds");
    saveCoating(smallCoating(false), tmp / "coat");
    auto m = readManifest(tmp / "coat");
    m["format_version"] = 99;
    writeManifest(tmp / "coat", m);
    const DatasetIssue i = onlyIssue(tmp / "coat");
    CHECK(i.problem == DatasetProblem::UnknownVersion);
    CHECK_THAT(i.message, Catch::Contains("99"));
}

TEST_CASE("bad dataset: missing image file", "[dataset][bad]") {
    test::TempDir tmp("ds");
    saveCoating(smallCoating(false), tmp / "coat");
    const std::string rel = firstCharFile(tmp / "coat");
    fs::remove(tmp / "coat" / rel);
    const DatasetIssue i = onlyIssue(tmp / "coat");
    CHECK(i.problem == DatasetProblem::MissingFile);
    CHECK_THAT(i.message, Catch::Contains(rel));
}

TEST_CASE("bad dataset: extra file", "[dataset][bad]") {
    test::TempDir tmp("ds");
    saveCoating(smallCoating(false), tmp / "coat");
    std::ofstream(tmp / "coat/characteristic/stray.exr") << "x";
    const DatasetIssue i = onlyIssue(tmp / "coat");
    CHECK(i.problem == DatasetProblem::ExtraFile);
    CHECK_THAT(i.message, Catch::Contains("stray.exr"));
}

TEST_CASE("bad dataset: wrong image size", "[dataset][bad]") {
    test::TempDir tmp("ds");
    saveCoating(smallCoating(false), tmp / "coat");
    const std::string rel = firstCharFile(tmp / "coat");
    writeExr(tmp / "coat" / rel, Image(9, 6, 3, 0.5f));
    const DatasetIssue i = onlyIssue(tmp / "coat");
    CHECK(i.problem == DatasetProblem::BadImageSize);
    CHECK_THAT(i.message, Catch::Contains(rel) && Catch::Contains("9x6"));
}

TEST_CASE("bad dataset: wrong channel count", "[dataset][bad]") {
    test::TempDir tmp("ds");
    saveCoating(smallCoating(false), tmp / "coat");
    const std::string rel = firstCharFile(tmp / "coat");
    writeExr(tmp / "coat" / rel, Image(8, 6, 1, 0.5f));
    const DatasetIssue i = onlyIssue(tmp / "coat");
    CHECK(i.problem == DatasetProblem::BadChannelCount);
    CHECK_THAT(i.message, Catch::Contains(rel) && Catch::Contains("1 channels"));
}

TEST_CASE("bad dataset: NaN, infinite and negative image values", "[dataset][bad]") {
    test::TempDir tmp("ds");
    saveCoating(smallCoating(false), tmp / "coat");
    const std::string rel = firstCharFile(tmp / "coat");
    const float bad = GENERATE(std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), -1.0f);
    Image img(8, 6, 3, 0.5f);
    img.at(3, 2, 1) = bad;
    writeExr(tmp / "coat" / rel, img, PixelStorage::Float);
    const DatasetIssue i = onlyIssue(tmp / "coat");
    CHECK(i.problem == DatasetProblem::BadValue);
    CHECK_THAT(i.message, Catch::Contains(rel) && Catch::Contains(bad < 0 ? "negative" : "NaN or infinite"));
}

TEST_CASE("bad dataset: NaN in the anisotropic table", "[dataset][bad]") {
    test::TempDir tmp("ds");
    saveCoating(smallCoating(false), tmp / "coat");
    std::ofstream(tmp / "coat/anisotropic.csv", std::ios::app) << "";
    std::ifstream in(tmp / "coat/anisotropic.csv");
    std::string all((std::istreambuf_iterator<char>(in)), {});
    in.close();
    const auto pos = all.find('\n', all.find('\n') + 1);  // end of first data row
    const auto comma = all.rfind(',', pos);
    all.replace(comma + 1, pos - comma - 1, "nan");
    std::ofstream(tmp / "coat/anisotropic.csv") << all;
    const DatasetIssue i = onlyIssue(tmp / "coat");
    CHECK(i.problem == DatasetProblem::BadValue);
    CHECK_THAT(i.message, Catch::Contains("anisotropic.csv") && Catch::Contains("line 2"));
}

TEST_CASE("bad dataset: grid disagrees with the files", "[dataset][bad]") {
    test::TempDir tmp("ds");
    saveCoating(smallCoating(false), tmp / "coat");
    auto m = readManifest(tmp / "coat");
    m["grid"]["theta_h_deg"].push_back(15.0);
    writeManifest(tmp / "coat", m);
    const auto issues = validateDataset(tmp / "coat");
    REQUIRE(!issues.empty());
    bool mismatch = false;
    for (const auto& i : issues) mismatch |= i.problem == DatasetProblem::GridMismatch;
    CHECK(mismatch);
    CHECK_THROWS_WITH(loadCoating(tmp / "coat"), Catch::Contains("grid"));
}

TEST_CASE("bad dataset: an image whose angles are off the grid", "[dataset][bad]") {
    test::TempDir tmp("ds");
    saveCoating(smallCoating(false), tmp / "coat");
    auto m = readManifest(tmp / "coat");
    m["characteristic"]["images"][1]["theta_d_deg"] = 7.5;
    writeManifest(tmp / "coat", m);
    const DatasetIssue i = onlyIssue(tmp / "coat");
    CHECK(i.problem == DatasetProblem::GridMismatch);
    CHECK_THAT(i.message, Catch::Contains("not on the grid"));
}

TEST_CASE("bad dataset: a path that leaves the folder", "[dataset][bad]") {
    test::TempDir tmp("ds");
    saveCoating(smallCoating(false), tmp / "coat");
    auto m = readManifest(tmp / "coat");
    const std::string rel = m["characteristic"]["images"][0]["file"];
    fs::rename(tmp / "coat" / rel, tmp / "outside.exr");
    m["characteristic"]["images"][0]["file"] = "../outside.exr";
    writeManifest(tmp / "coat", m);
    const DatasetIssue i = onlyIssue(tmp / "coat");
    CHECK(i.problem == DatasetProblem::UnsafePath);
    CHECK_THAT(i.message, Catch::Contains("../outside.exr") && Catch::Contains("leaves"));
}

TEST_CASE("bad dataset: an absolute path", "[dataset][bad]") {
    test::TempDir tmp("ds");
    saveCoating(smallCoating(false), tmp / "coat");
    auto m = readManifest(tmp / "coat");
    m["characteristic"]["images"][0]["file"] = "/etc/passwd";
    writeManifest(tmp / "coat", m);
    const auto issues = validateDataset(tmp / "coat");
    bool unsafe = false;
    for (const auto& i : issues) unsafe |= i.problem == DatasetProblem::UnsafePath;
    CHECK(unsafe);
}

TEST_CASE("an interrupted save leaves the previous coating in place", "[dataset][atomic]") {
    test::TempDir tmp("ds");
    Coating first = smallCoating(false);
    first.name = "first";
    saveCoating(first, tmp / "coat");
    Coating second = smallCoating(true);
    second.name = "second";
    const std::size_t failAt = GENERATE(1, 5, 20, 32);  // 32 files in all: the manifest is the last
    SaveOptions o;
    o.onFileWritten = [failAt](std::size_t n) {
        if (n == failAt) throw IoError("injected failure");
    };
    CHECK_THROWS_WITH(saveCoating(second, tmp / "coat", o), Catch::Contains("injected"));
    CHECK(validateDataset(tmp / "coat").empty());
    CHECK(loadCoating(tmp / "coat").name == "first");
    // No temporary folder is left beside it.
    int entries = 0;
    for (const auto& e : fs::directory_iterator(tmp.path())) {
        (void)e;
        ++entries;
    }
    CHECK(entries == 1);
}

TEST_CASE("an interrupted first save leaves nothing", "[dataset][atomic]") {
    test::TempDir tmp("ds");
    SaveOptions o;
    o.onFileWritten = [](std::size_t n) {
        if (n == 3) throw IoError("injected failure");
    };
    CHECK_THROWS(saveCoating(smallCoating(false), tmp / "coat", o));
    CHECK_FALSE(fs::exists(tmp / "coat"));
}

TEST_CASE("saving refuses to replace a folder that is not a coating", "[dataset][atomic]") {
    test::TempDir tmp("ds");
    fs::create_directories(tmp / "precious");
    std::ofstream(tmp / "precious/thesis.txt") << "keep me";
    CHECK_THROWS_WITH(saveCoating(smallCoating(false), tmp / "precious"), Catch::Contains("not a coating"));
    CHECK(fs::exists(tmp / "precious/thesis.txt"));
}

TEST_CASE("grid JSON codec: grids in degrees round-trip exactly, bad fields are named", "[dataset][bad]") {
    for (const AngularGrid& g : {AngularGrid::paperDefault(), AngularGrid::uniformDeg(6, 15.0, 3, 30.0, 6, 60.0, 90.0),
                                 AngularGrid::uniformDeg(7, 0.5, 4, 0.25, 720, 0.5, 37.5)}) {
        const nlohmann::json j = gridToJson(g);
        CHECK(gridFromJson(nlohmann::json::parse(j.dump())) == g);
        CHECK(j["phi_d_deg"].get<double>() == radToDeg(g.phi_d));
    }
    CHECK(gridToJson(AngularGrid::uniformDeg(3, 5.0, 2, 30.0, 4, 90.0, 90.0))["theta_h_deg"][1] ==
          5.0);  // not 5.000000000000001
    nlohmann::json j = gridToJson(AngularGrid::paperDefault());
    j["theta_d_deg"][2] = "30";
    CHECK_THROWS_WITH(gridFromJson(j, "grid"),
                      Catch::Contains("field 'grid.theta_d_deg[2]' must be a number, is string"));
    j = gridToJson(AngularGrid::paperDefault());
    j.erase("phi_h_deg");
    CHECK_THROWS_WITH(gridFromJson(j, "grid"), Catch::Contains("field 'grid.phi_h_deg' is missing"));
    j = gridToJson(AngularGrid::paperDefault());
    j["phi_d_deg"] = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_WITH(gridFromJson(j, "grid"), Catch::Contains("field 'grid.phi_d_deg' must be finite"));
    CHECK_THROWS_WITH(gridFromJson(nlohmann::json::array(), "grid"), Catch::Contains("field 'grid' must be an object"));
}

TEST_CASE("describeCoating lists the slices", "[dataset]") {
    const std::string s = describeCoating(smallCoating());
    CHECK_THAT(s, Catch::Contains("characteristic:  6 RGB images"));
    CHECK_THAT(s, Catch::Contains("anisotropic:     12 luminance values"));
    CHECK_THAT(s, Catch::Contains("full set:        24 RGB images"));
}

// --- crash safety and hostile manifests ----------------------------------------------------------

namespace {

std::vector<std::string> entriesOf(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

// Saves smallCoating named `name` over `dir` in a fresh process (this test executable, see
// kSwapChild below; a plain fork would inherit the image library's thread pools in an
// unusable state) that SIGKILLs itself at swap step `killAt`.
void saveAndDieAt(const std::string& name, const fs::path& dir, const std::string& killAt, bool twoRenames) {
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        ::setenv("ANICOAT_SWAP_CHILD_DIR", dir.c_str(), 1);
        ::setenv("ANICOAT_SWAP_CHILD_NAME", name.c_str(), 1);
        ::setenv("ANICOAT_SWAP_CHILD_KILL_AT", killAt.c_str(), 1);
        ::setenv("ANICOAT_SWAP_CHILD_TWO_RENAMES", twoRenames ? "1" : "0", 1);
        const int devnull = ::open("/dev/null", O_WRONLY);
        ::dup2(devnull, 1);
        ::execl("/proc/self/exe", "anicoat_core_tests", static_cast<char*>(nullptr));
        ::_exit(127);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    INFO("child status " << status);
    REQUIRE(WIFSIGNALED(status));
    REQUIRE(WTERMSIG(status) == SIGKILL);
}

}  // namespace

namespace {

// The child process of the swap test: this executable started with ANICOAT_SWAP_CHILD_DIR set
// saves and kills itself at the requested step before the test framework starts. Exit status
// 3 means the step was never reached.
[[maybe_unused]] const bool kSwapChild = [] {
    const char* dir = std::getenv("ANICOAT_SWAP_CHILD_DIR");
    if (dir == nullptr) return false;
    Coating c = smallCoating(false);
    c.name = std::getenv("ANICOAT_SWAP_CHILD_NAME");
    const std::string killAt = std::getenv("ANICOAT_SWAP_CHILD_KILL_AT");
    SaveOptions o;
    o.forceTwoRenames = std::string(std::getenv("ANICOAT_SWAP_CHILD_TWO_RENAMES")) == "1";
    o.onSwapStep = [&](const char* step) {
        if (killAt == step) ::raise(SIGKILL);
    };
    try {
        saveCoating(c, dir, o);
    } catch (...) {}
    ::_exit(3);
}();

}  // namespace

TEST_CASE("a kill at each step of the coating swap leaves the old or the new coating; the next save cleans up",
          "[dataset][atomic][hostile]") {
    Coating first = smallCoating(false);
    first.name = "first";
    struct Step {
        const char* name;
        bool twoRenames;
        const char* expect;  // name at the destination right after the kill ("" = none)
    };
    // With RENAME_EXCHANGE the destination is always valid; the two-rename fallback leaves the
    // old version aside between its renames, which the next save moves back.
    const Step steps[] = {{"exchange", false, "first"},
                          {"exchanged", false, "second"},
                          {"aside", true, "first"},
                          {"place", true, ""},
                          {"placed", true, "second"}};
    for (const Step& s : steps) {
        INFO("killed at " << s.name << (s.twoRenames ? " (two renames)" : " (exchange)"));
        test::TempDir tmp("swap");
        saveCoating(first, tmp / "coat");
        saveAndDieAt("second", tmp / "coat", s.name, s.twoRenames);
        if (*s.expect) {
            REQUIRE(validateDataset(tmp / "coat").empty());
            CHECK(loadCoating(tmp / "coat").name == s.expect);
        } else {
            CHECK_FALSE(fs::exists(tmp / "coat"));
        }
        // The killed process left a temporary (or the aside copy) behind ...
        CHECK(entriesOf(tmp.path()).size() >= 2);
        // ... which the next save removes (or moves back first when the destination is missing).
        Coating third = smallCoating(false);
        third.name = "third";
        if (!*s.expect) {
            saveAndDieAt("third", tmp / "coat", "exchange", false);  // dies before its own swap
            REQUIRE(validateDataset(tmp / "coat").empty());
            CHECK(loadCoating(tmp / "coat").name == "first");  // recovered from the aside copy
        }
        saveCoating(third, tmp / "coat");
        CHECK(loadCoating(tmp / "coat").name == "third");
        CHECK(entriesOf(tmp.path()) == std::vector<std::string>{"coat"});
    }
}

TEST_CASE("hostile manifests: deep nesting, huge grids and tiles, mistyped fields are named", "[dataset][hostile]") {
    test::TempDir tmp("ds-hostile");
    saveCoating(smallCoating(false), tmp / "good");
    const std::string manifest = [&] {
        std::ifstream in(tmp / "good" / kManifestName);
        std::stringstream ss;
        ss << in.rdbuf();
        return ss.str();
    }();
    auto withManifest = [&](const std::string& from, const std::string& to) {
        fs::remove_all(tmp / "bad");
        fs::copy(tmp / "good", tmp / "bad", fs::copy_options::recursive);
        std::string m = manifest;
        const auto at = m.find(from);
        REQUIRE(at != std::string::npos);
        m.replace(at, from.size(), to);
        std::ofstream(tmp / "bad" / kManifestName) << m;
        return tmp / "bad";
    };
    auto firstProblem = [&](const fs::path& dir) {
        const auto issues = validateDataset(dir);
        REQUIRE_FALSE(issues.empty());
        return issues.front().message;
    };
    CHECK_THAT(firstProblem(withManifest("\"provenance\":", "\"provenance\": " + std::string(150000, '[') +
                                                                std::string(150000, ']') + ", \"p\":")),
               Catch::Contains("coating.json") && Catch::Contains("nests deeper than 64"));
    CHECK_THAT(firstProblem(withManifest("\"width_px\": 8", "\"width_px\": 3000000000")),
               Catch::Contains("tile.width_px") && Catch::Contains("outside [1, 8192]"));
    CHECK_THAT(firstProblem(withManifest("\"width_px\": 8", "\"width_px\": \"8\"")),
               Catch::Contains("tile.width_px") && Catch::Contains("must be an integer, is string"));
    CHECK_THAT(firstProblem(withManifest("\"grid\": {\n  \"phi_d_deg\": 90.0", "\"grid\": {\n  \"phi_d_deg\": \"90\"")),
               Catch::Contains("grid.phi_d_deg") && Catch::Contains("must be a number, is string"));
    CHECK_THAT(firstProblem(withManifest("\"phi_d_deg\": 90.0", "\"phi_d_deg\": null")),
               Catch::Contains("characteristic.images[0].phi_d_deg") && Catch::Contains("missing or null"));
    std::string axis = "[0";
    for (int i = 1; i < 90000; ++i) axis += "," + std::to_string(i * 0.0005);
    axis += "]";
    CHECK_THAT(firstProblem(withManifest("\"theta_h_deg\": [", "\"theta_h_deg\": " + axis + ", \"x\": [")),
               Catch::Contains("grid.theta_h_deg") && Catch::Contains("at most 1024"));
    // The grid cap itself: 1024 x 5 x 1024 cells exceed 2^20.
    AngularGrid g = AngularGrid::uniformDeg(1000, 0.05, 5, 1.0, 1000, 0.3, 90.0);
    CHECK_THROWS_WITH(g.validate(), Catch::Contains("exceeds the limit"));
    CHECK_THROWS_WITH(AngularGrid::uniformDeg(899999, 0.0001, 1, 1.0, 24, 15.0, 90.0), Catch::Contains("theta_h"));
}

TEST_CASE("strict numbers, bounded JSON and the atomic write", "[dataset][hostile]") {
    CHECK(parseDoubleStrict("0.5", "f") == 0.5);
    CHECK(parseDoubleStrict(" 0.5 \r", "f") == 0.5);
    CHECK_THROWS_WITH(parseDoubleStrict("0.5abc", "cell x"), Catch::Contains("cell x") && Catch::Contains("0.5abc"));
    CHECK_THROWS_WITH(parseDoubleStrict("", "cell x"), Catch::Contains("cell x"));
    CHECK_THROWS_WITH(parseDoubleStrict("nan", "v"), Catch::Contains("finite"));
    CHECK_THROWS_WITH(parseDoubleStrict("1e999", "v"), Catch::Contains("finite"));
    CHECK(parseIntegerStrict("42\r", "n", 0, 100) == 42);
    CHECK_THROWS_WITH(parseIntegerStrict("3000000000", "width", 1, 2147483647),
                      Catch::Contains("width") && Catch::Contains("outside"));
    CHECK_THROWS_WITH(parseIntegerStrict("4.5", "n"), Catch::Contains("not an integer"));
    CHECK_THROWS_WITH(parseIntegerStrict("99999999999999999999999", "n"), Catch::Contains("outside"));

    CHECK_NOTHROW(checkJsonDepth("[[[\"[[[[[[\"]]]", "x", 3));
    CHECK_THROWS_WITH(checkJsonDepth("[[[[]]]]", "file.json", 3),
                      Catch::Contains("file.json") && Catch::Contains("deeper than 3"));
    CHECK(parseJsonBounded("{\"a\": [1, 2]}", "x")["a"][1] == 2);
    CHECK_THROWS_WITH(parseJsonBounded("{\"a\": ", "p.json"),
                      Catch::Contains("p.json") && Catch::Contains("not valid JSON"));

    test::TempDir tmp("atomic");
    writeFileAtomic(tmp / "a.txt", "one");
    writeFileAtomic(tmp / "a.txt", "two");
    std::ifstream in(tmp / "a.txt");
    std::string text;
    in >> text;
    CHECK(text == "two");
    CHECK(entriesOf(tmp.path()) == std::vector<std::string>{"a.txt"});
    // A failing writer leaves no temporary behind, and the old file stays.
    CHECK_THROWS_WITH(writeFileAtomicWith(tmp / "a.txt",
                                          [](const fs::path& t) {
                                              std::ofstream(t) << "partial";
                                              throw IoError("injected");
                                          }),
                      Catch::Contains("injected"));
    CHECK(entriesOf(tmp.path()) == std::vector<std::string>{"a.txt"});
    CHECK_THROWS_AS(writeFileAtomic(tmp / "no-such-folder" / "b.txt", "x"), IoError);
    // Temporaries of a dead process are removed; a live one's stay.
    const pid_t dead = [] {
        const pid_t p = ::fork();
        if (p == 0) ::_exit(0);
        ::waitpid(p, nullptr, 0);
        return p;
    }();
    fs::create_directories(tmp / (".coat.saving-" + std::to_string(dead) + "-abc"));
    fs::create_directories(tmp / (".coat.saving-" + std::to_string(::getppid()) + "-abc"));
    CHECK(removeStaleTemporaries(tmp.path(), ".coat.saving-") == 1);
    CHECK(entriesOf(tmp.path()).size() == 2);
    // A killed writer's temporary file goes with the next write of the same name.
    std::ofstream(tmp / (".a.tmp-" + std::to_string(dead) + "-0123.txt")) << "partial";
    writeFileAtomic(tmp / "a.txt", "three");
    CHECK(entriesOf(tmp.path()).size() == 2);
}
