// `anicoat render` and `anicoat figure` end to end (the built executable), and the shader
// library's search order and fallbacks.
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "anicoat/app/coating_renderer.h"
#include "anicoat/app/shader_library.h"
#include "anicoat/core/aniso_model.h"
#include "anicoat/core/dataset.h"
#include "anicoat/core/error.h"
#include "anicoat/core/image_io.h"
#include "common/run_anicoat.h"
#include "common/temp_dir.h"
#include "render_fixture.h"
#include "test_coating.h"

using namespace anicoat;

namespace {

using Run = test::CommandRun;

Run anicoatCmd(const std::string& args, const test::TempDir& dir) { return test::runAnicoat(args, dir); }

}  // namespace

TEST_CASE("anicoat render writes PNG, EXR and sweeps, and rejects bad input in one line", "[cli][gpu]") {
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

    r = anicoatCmd("render" + coat + " --mode iso --size 32x32 --sweep alignment:0:90:45 --out " +
                       (dir / "s.png").string(),
                   dir);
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
    r = anicoatCmd("render" + coat + " --mesh " + (dir / "broken.gltf").string() + " --out " +
                       (dir / "c.png").string(),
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
    CHECK(lib.load("surface_coating.frag").text.find("lookupAngles") != std::string::npos);  // include expanded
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
