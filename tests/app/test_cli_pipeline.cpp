// The data subcommands end to end on the built executable: synth, validate, info, reconstruct,
// compare, fit, transfer and import, each with its one-line errors for bad input.
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "anicoat/core/dataset/dataset.h"
#include "support/run_anicoat.h"
#include "support/temp_dir.h"

using namespace anicoat;
namespace fs = std::filesystem;

namespace {

test::CommandRun run(const std::string& args, const test::TempDir& dir) { return test::runAnicoat(args, dir); }

std::size_t lines(const std::string& s) {
    std::size_t n = 0;
    for (char c : s) n += c == '\n';
    return n;
}

}  // namespace

TEST_CASE("data subcommands chain on the built executable and fail in one line on bad input", "[cli][long]") {
    test::TempDir dir("pipe");
    const std::string coat = (dir / "coat").string(), rec = (dir / "rec").string();

    test::CommandRun r = run("synth --list", dir);
    REQUIRE(r.status == 0);
    CHECK(lines(r.output) >= 8);

    r = run("synth aligned-gold --out " + coat + " --full --size 12", dir);
    INFO(r.output);
    REQUIRE(r.status == 0);
    CHECK(run("validate " + coat, dir).status == 0);
    r = run("info " + coat, dir);
    CHECK(r.status == 0);
    CHECK_THAT(r.output, Catch::Contains("full set:        2160 RGB images"));

    r = run("reconstruct " + coat + " --out " + rec + " --method shift", dir);
    INFO(r.output);
    REQUIRE(r.status == 0);
    CHECK(validateDataset(rec).empty());

    r = run("compare " + rec + " " + coat + " --out " + (dir / "cmp").string() + " --no-diff-images", dir);
    INFO(r.output);
    REQUIRE(r.status == 0);
    std::ifstream cj(dir / "cmp/compare.json");
    const auto j = nlohmann::json::parse(cj);
    CHECK(j["overall"]["images"].get<int>() == 2160);

    r = run("fit " + coat + " --out " + (dir / "p.json").string() + " --no-plot", dir);
    INFO(r.output);
    REQUIRE(r.status == 0);
    r = run("synth silver-fine --out " + (dir / "iso").string() + " --size 12", dir);
    REQUIRE(r.status == 0);
    r = run("transfer --anisotropy " + (dir / "p.json").string() + " --to " + (dir / "iso").string() + " --out " +
                (dir / "iso-aligned").string(),
            dir);
    INFO(r.output);
    REQUIRE(r.status == 0);
    CHECK(validateDataset(dir / "iso-aligned").empty());

    SECTION("bad input: one line naming the culprit, exit 1") {
        r = run("reconstruct " + (dir / "nothere").string() + " --out " + rec + "2", dir);
        CHECK(r.status == 1);
        CHECK(lines(r.output) == 1);
        CHECK_THAT(r.output, Catch::Contains("nothere"));

        r = run("compare " + rec + " " + (dir / "iso").string(), dir);  // the reference has no full set
        CHECK(r.status == 1);
        CHECK(lines(r.output) == 1);

        r = run("synth no-such-preset --out " + (dir / "x").string(), dir);
        CHECK(r.status == 1);
        CHECK_THAT(r.output, Catch::Contains("no-such-preset"));

        std::ofstream(dir / "bad.json") << "{\"format\": \"anicoat-aniso-params\", \"version\": 99}";
        r = run("transfer --anisotropy " + (dir / "bad.json").string() + " --to " + (dir / "iso").string() + " --out " +
                    (dir / "y").string(),
                dir);
        CHECK(r.status == 1);
        CHECK_THAT(r.output, Catch::Contains("bad.json"));
        CHECK_FALSE(fs::exists(dir / "y"));

        r = run("import " + (dir / "empty-folder").string() + " --out " + (dir / "z").string(), dir);
        CHECK(r.status == 1);
        CHECK_THAT(r.output, Catch::Contains("empty-folder"));
    }
}

TEST_CASE("synth --phi-rule chooses phi* by the median or the paper's mean rule; render --colour-true", "[cli]") {
    test::TempDir dir("cli-phi-rule");
    const auto median = run("synth aligned-gold --out " + (dir / "median").string() + " --size 8", dir);
    REQUIRE(median.status == 0);
    const auto mean = run("synth aligned-gold --out " + (dir / "mean").string() + " --size 8 --phi-rule log-mean", dir);
    REQUIRE(mean.status == 0);
    const Coating a = loadCoating(dir / "median"), b = loadCoating(dir / "mean");
    CHECK(a.provenance.at("phiStarRule") == "log-median");
    CHECK(b.provenance.at("phiStarRule") == "log-mean");
    CHECK(a.anisotropic->values == b.anisotropic->values);
    CHECK(a.characteristic->phi_h != b.characteristic->phi_h);
    const auto bad = run("synth aligned-gold --out " + (dir / "bad").string() + " --size 8 --phi-rule median", dir);
    CHECK(bad.status != 0);
    CHECK(lines(bad.output) == 1);
    CHECK(bad.output.find("'median'") != std::string::npos);
    CHECK(bad.output.find("log-mean, log-median") != std::string::npos);
    // The colour-true table renders (and differs from the plain one).
    const std::string base = "render --coating " + (dir / "median").string() + " --mode shift --size 48x48 --out ";
    REQUIRE(run(base + (dir / "plain.exr").string(), dir).status == 0);
    REQUIRE(run(base + (dir / "colour.exr").string() + " --colour-true", dir).status == 0);
    CHECK(fs::file_size(dir / "colour.exr") > 0);
    std::ifstream p(dir / "plain.exr", std::ios::binary), c(dir / "colour.exr", std::ios::binary);
    const std::string ps((std::istreambuf_iterator<char>(p)), {}), cs((std::istreambuf_iterator<char>(c)), {});
    CHECK(ps != cs);
}
