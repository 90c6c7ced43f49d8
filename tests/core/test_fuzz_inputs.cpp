// Bounded mutation fuzzing of the file front ends: coating.json and anisotropic.csv (the
// dataset reader), the import CSV, the model and synth parameter files and glTF. Every input
// must end in acceptance or an anicoat::Error, never a crash or a foreign exception. Run under
// the ASan build, a memory error fails the case. The budget is bounded for CI
// (ANICOAT_FUZZ_SECONDS, default 2 s per front end).
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/dataset/import.h"
#include "anicoat/core/util/json_limits.h"
#include "anicoat/core/geometry/mesh.h"
#include "anicoat/core/synth/synth.h"
#include "support/fuzz_mutate.h"
#include "support/temp_dir.h"

using namespace anicoat;
namespace fs = std::filesystem;

namespace {

double budgetS() {
    const char* e = std::getenv("ANICOAT_FUZZ_SECONDS");
    return e ? std::atof(e) : 2.0;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

void put(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

void report(const char* what, const test::FuzzStats& st) {
    std::printf("fuzz %-16s %6zu inputs: %zu accepted, %zu rejected, %zu foreign\n", what, st.runs, st.accepted,
                st.rejected, st.foreign);
    INFO(what << ": first foreign exception: " << st.firstForeign);
    CHECK(st.runs >= 20);  // the loop ran (under ASan a dataset load takes ~60 ms)
    CHECK(st.foreign == 0);
}

Coating tinyCoating() {
    Coating c;
    c.name = "fuzz";
    c.grid = AngularGrid::uniformDeg(2, 10.0, 2, 15.0, 3, 120.0, 90.0);
    c.tileWidthPx = c.tileHeightPx = 2;
    c.pixelPitchUm = 42.0;
    CharacteristicSlice ch;
    ch.phi_h = c.grid.phi_h[1];
    for (int i = 0; i < 4; ++i) ch.images.push_back(Image(2, 2, 3, 0.25f * float(i + 1)));
    c.characteristic = ch;
    AnisotropicSlice an;
    an.values.assign(6, 0.5);
    c.anisotropic = an;
    c.provenance = {{"source", "fuzz"}, {"list", {1, 2, 3}}};
    return c;
}

}  // namespace

TEST_CASE("fuzz: coating.json and anisotropic.csv through the dataset reader", "[fuzz][dataset]") {
    test::TempDir dir("fuzz-ds");
    saveCoating(tinyCoating(), dir / "c");
    const std::string manifest = slurp(dir / "c" / kManifestName);
    const std::string csv = slurp(dir / "c" / "anisotropic.csv");
    report("coating.json", test::fuzzFor({manifest}, budgetS(), 100000, 1, [&](const std::string& in) {
               put(dir / "c" / kManifestName, in);
               const auto issues = validateDataset(dir / "c");
               if (!issues.empty()) throw FormatError(issues.front().message);
           }));
    put(dir / "c" / kManifestName, manifest);
    report("anisotropic.csv", test::fuzzFor({csv}, budgetS(), 100000, 2, [&](const std::string& in) {
               put(dir / "c" / "anisotropic.csv", in);
               (void)loadCoating(dir / "c");
           }));
}

TEST_CASE("fuzz: the import angles CSV", "[fuzz][import]") {
    test::TempDir dir("fuzz-imp");
    fs::create_directories(dir / "raw");
    std::string csv = "file,theta_h_deg,theta_d_deg,phi_h_deg,phi_d_deg\n";
    for (int th : {0, 10})
        for (int ph : {0, 90}) {
            const std::string name = "i" + std::to_string(th) + "_" + std::to_string(ph) + ".exr";
            writeExr(dir / "raw" / name, Image(2, 2, 3, 0.5f));
            csv += name + "," + std::to_string(th) + ",0," + std::to_string(ph) + ",90\n";
        }
    ImportOptions o;
    o.imagesDir = dir / "raw";
    o.anglesCsv = dir / "a.csv";
    report("import CSV", test::fuzzFor({csv}, budgetS(), 100000, 3, [&](const std::string& in) {
               put(dir / "a.csv", in);
               (void)importCoating(o);
           }));
}

TEST_CASE("fuzz: model and synth parameter files", "[fuzz][params]") {
    test::TempDir dir("fuzz-params");
    saveParams(dir / "p.json", AnisoModelParams{});
    const std::string params = slurp(dir / "p.json");
    report("model params", test::fuzzFor({params}, budgetS(), 100000, 4, [&](const std::string& in) {
               put(dir / "p.json", in);
               (void)loadParams(dir / "p.json");
           }));
    const std::string synth = synthPreset("aligned-gold").toJson().dump(1);
    report("synth params", test::fuzzFor({synth}, budgetS(), 100000, 5, [&](const std::string& in) {
               try {
                   (void)SynthParams::fromJson(parseJsonBounded(in, "params"));
               } catch (const nlohmann::json::exception& e) {
                   // The CLI maps a mistyped value to FormatError naming the file (cmd_synth.cpp).
                   throw FormatError(e.what());
               }
           }));
}

TEST_CASE("fuzz: glTF front end", "[fuzz][gltf]") {
    test::TempDir dir("fuzz-gltf");
    saveGltf(makeUvSphere(1.0, 4, 3), dir / "s.gltf");
    const std::string seed = slurp(dir / "s.gltf");
    report("glTF", test::fuzzFor({seed}, budgetS(), 100000, 6, [&](const std::string& in) {
               put(dir / "f.gltf", in);
               (void)loadGltf(dir / "f.gltf");
           }));
}
