// Window-free parts of the viewer: the script format, undo history, recent list, display
// transfer, split/difference composition, orbit camera and the edit pipeline.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "anicoat/app/scene.h"
#include "anicoat/app/scene_file.h"
#include "anicoat/core/shading/alignment_field.h"
#include "anicoat/core/shading/environment.h"
#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "support/test_coating.h"
#include "support/temp_dir.h"
#include "anicoat/view/edit_pipeline.h"
#include "anicoat/view/orbit_camera.h"
#include "anicoat/view/slice_plots.h"
#include "anicoat/view/view_script.h"
#include "anicoat/view/view_state.h"

using namespace anicoat;

TEST_CASE("Viewer scripts parse every action and resolve paths against the script folder", "[viewer]") {
    const std::string text =
        "# a comment\n"
        "open coat\n"
        "drop other\n"
        "mesh sphere\n"
        "mesh /abs/car.gltf\n"
        "mode shift\n"
        "compare diff isotropic\n"
        "compare off\n"
        "light 1 2 3 40\n"
        "exposure -1.5\n"
        "edit muPhi2Deg=90\n"
        "edit lobe=cauchy\n"
        "alignment 45\n"
        "source 2\n"
        "camera orbit 10 -5\n"
        "camera fit\n"
        "undo\n"
        "reset\n"
        "save-params p.json\n"
        "wait 3\n"
        "\n"
        "screenshot out/a.png\n"
        "quit\n";
    const auto actions = parseScript(text, "/base", "s.txt");
    REQUIRE(actions.size() == 21);
    CHECK(actions[1].verb == ScriptVerb::Drop);
    CHECK(actions[1].args[0] == "/base/other");
    CHECK(actions[0].verb == ScriptVerb::Open);
    CHECK(actions[0].args[0] == "/base/coat");
    CHECK(actions[2].args[0] == "sphere");
    CHECK(actions[3].args[0] == "/abs/car.gltf");
    CHECK(actions[5].args == std::vector<std::string>{"diff", "isotropic"});
    CHECK(actions[7].numbers == std::vector<double>{1, 2, 3, 40});
    CHECK(actions[9].args == std::vector<std::string>{"muPhi2Deg", "90"});
    CHECK(actions[9].numbers == std::vector<double>{90});
    CHECK(actions[10].args == std::vector<std::string>{"lobe", "cauchy"});
    CHECK(actions[12].numbers == std::vector<double>{2});
    CHECK(actions[13].args[0] == "orbit");
    CHECK(actions[13].numbers == std::vector<double>{10, -5});
    CHECK(actions[19].verb == ScriptVerb::Screenshot);
    CHECK(actions[19].args[0] == "/base/out/a.png");
    CHECK(actions[19].line == 22);
    CHECK(actions[20].verb == ScriptVerb::Quit);
}

TEST_CASE("An unknown script action is named on one line with every action the scripts know", "[viewer]") {
    try {
        parseScript("fly away\n", "/b", "s.txt");
        FAIL("accepted an unknown action");
    } catch (const FormatError& e) {
        const std::string msg = e.what();
        CHECK(msg.find('\n') == std::string::npos);
        CHECK(msg.find("s.txt:1: unknown action 'fly', not one of open, drop, mesh, mode, compare,") !=
              std::string::npos);
        CHECK(msg.find("marker, field-set, field-save (in 'fly away')") != std::string::npos);
    }
    // Each verb's name is the word that parses to it.
    for (const char* line : {"undo", "reset", "redo", "fit", "quit"}) {
        const std::vector<ScriptAction> a = parseScript(std::string(line) + "\n", "/b");
        REQUIRE(a.size() == 1);
        CHECK(std::string(scriptVerbName(a[0].verb)) == line);
    }
    // The first words of compare and camera, one table each.
    CHECK(findCompareForm("relative") == CompareForm::Relative);
    CHECK(findCompareForm("diff") == CompareForm::Difference);
    CHECK(!findCompareForm("difference"));
    CHECK(findCameraMove("pan") == CameraMove::Pan);
    CHECK(!findCameraMove("spin"));
}

TEST_CASE("Viewer scripts reject bad lines naming the file and line", "[viewer]") {
    const auto fails = [](const std::string& line, const std::string& what) {
        try {
            parseScript("wait 1\n" + line + "\n", "/b", "s.txt");
            FAIL("accepted: " << line);
        } catch (const FormatError& e) {
            const std::string msg = e.what();
            CHECK(msg.find("s.txt:2") != std::string::npos);
            CHECK(msg.find(what) != std::string::npos);
        }
    };
    fails("fly away", "unknown action 'fly'");
    fails("light 1 2", "takes 3 to 4");
    fails("light 1 2 x", "'x' is not a finite number");
    fails("light 1 2 3 -1", "intensity");
    fails("edit a1", "NAME=VALUE");
    fails("edit a1=abc", "'abc' is not a finite number");
    fails("wait 1.5", "frame count");
    fails("screenshot a.jpg", ".png or .exr");
    fails("window-shot a.exr", "must end in .png");
    fails("compare side", "needs a mode");
    fails("camera spin", "orbit, zoom, pan or fit");
    fails("camera zoom 0", "zoom factor");
    fails("source 0", "1-based");
    fails("quit now", "takes 0");
    CHECK_THROWS_AS(loadScript("/nonexistent/anicoat/script.txt"), IoError);
}

TEST_CASE("Edit history undoes edits newest first and is bounded", "[viewer]") {
    EditHistory h;
    CHECK_FALSE(h.undo().has_value());
    AnisoModelParams p;
    for (int i = 0; i < 300; ++i) {
        p.a2 = i;
        h.push(p);
    }
    CHECK(h.size() == EditHistory::kMaxUndo);
    CHECK(h.undo()->a2 == 299);
    CHECK(h.undo()->a2 == 298);
    CHECK(h.size() == EditHistory::kMaxUndo - 2);
}

TEST_CASE("Recent list keeps the newest first without duplicates and round-trips", "[viewer]") {
    test::TempDir dir("recent");
    RecentList r;
    r.add("/a");
    r.add("/b");
    r.add("/a");
    REQUIRE(r.items().size() == 2);
    CHECK(r.items()[0] == "/a");
    for (int i = 0; i < 20; ++i) r.add("/c" + std::to_string(i));
    CHECK(r.items().size() == RecentList::kMaxRecent);
    CHECK(r.items()[0] == "/c19");
    r.save(dir / "sub/recent.txt");
    RecentList q;
    q.load(dir / "sub/recent.txt");
    CHECK(q.items() == r.items());
    RecentList missing;
    missing.load(dir / "none.txt");
    CHECK(missing.items().empty());
}

TEST_CASE("Difference is |a-b| x 3, split view puts the halves side by side", "[viewer]") {
    Image a(2, 1, 3, 0.0f), b(2, 1, 3, 0.0f);
    a.at(0, 0, 0) = 0.25f;
    a.at(1, 0, 1) = 4.0f;
    b.at(0, 0, 0) = 0.05f;
    const Image x3 = differenceX3(a, b);
    CHECK(x3.at(0, 0, 0) == Approx(0.6f));
    CHECK(x3.at(1, 0, 1) == Approx(12.0f));
    const Image s = sideBySide(a, b);
    CHECK(s.width() == 4);
    CHECK(s.at(2, 0, 0) == b.at(0, 0, 0));
    CHECK_THROWS_AS(differenceX3(a, Image(3, 1, 3)), ValueError);
    CHECK_THROWS_AS(sideBySide(a, Image(2, 2, 3)), ValueError);
}

TEST_CASE("Orbit camera orbits, zooms, pans and fits", "[viewer]") {
    OrbitCamera c;
    c.setPose({0.0, 0.0, 5.0}, {0.0, 0.0, 0.0});
    CHECK(c.distance() == Approx(5.0));
    CHECK(c.yawDeg() == Approx(0.0).margin(1e-9));
    c.orbit(90.0, 0.0);
    CHECK(c.pose().eye.x == Approx(5.0));
    CHECK(c.pose().eye.z == Approx(0.0).margin(1e-9));
    c.orbit(0.0, 500.0);
    CHECK(c.pitchDeg() == Approx(OrbitCamera::kMaxPitchDeg));
    c.orbit(0.0, -c.pitchDeg());
    c.zoom(0.5);
    CHECK(c.distance() == Approx(2.5));
    c.zoom(-1.0);  // ignored
    CHECK(c.distance() == Approx(2.5));
    const glm::dvec3 before = c.pose().eye;
    c.pan(0.1, 0.0);
    CHECK(glm::length(c.pose().eye - before) > 0.0);
    CHECK(c.distance() == Approx(2.5));  // pan keeps the distance
    c.fit({-1.0, -1.0, -1.0}, {1.0, 1.0, 1.0});
    CHECK(c.target().x == Approx(0.0));
    // The bounding sphere (radius √3) fits the vertical field of view with a margin.
    CHECK(c.distance() * std::sin(degToRad(c.fovYDeg() / 2)) > std::sqrt(3.0));
    const glm::dvec3 l = orbitPoint({0.0, 0.0, 3.0}, {0.0, 0.0, 0.0}, 90.0, 0.0);
    CHECK(l.x == Approx(3.0));
    CHECK(glm::length(l) == Approx(3.0));
}

TEST_CASE("Edit pipeline: an edit changes the parametric table, the model at phi* keeps B_C", "[viewer]") {
    const Coating c = test::analyticCoating(8);
    EditPipeline p(c);
    REQUIRE(p.ready());
    AnisoModelParams params = initialParams(c);
    const ShiftTable t0 = p.shiftTable(p.modelSlice(params));
    CHECK(t0.size() == c.grid.nTheta_h() * c.grid.nTheta_d() * c.grid.nPhi_h());
    // At φ* the composed BRDF is B_C itself, so every cell of that column maps to its own image.
    const std::size_t js = p.phiStarIndex();
    for (std::size_t ih = 0; ih < c.grid.nTheta_h(); ++ih) {
        CHECK(t0.source[c.grid.fullIndex(ih, 0, js)] == ih);
        CHECK(t0.scale[c.grid.fullIndex(ih, 0, js)] == Approx(1.0f));
    }
    setParam(params, "muPhi2Deg", 90.0);
    const ShiftTable t1 = p.shiftTable(p.modelSlice(params));
    CHECK((t1.source != t0.source || t1.scale != t0.scale));
    AnisoModelParams bad = params;
    bad.sigmaPhi2 = -1.0;
    CHECK_THROWS_AS(p.modelSlice(bad), ValueError);
    // The weighting scale is 1 at φ* (B = B_C there).
    const auto w = p.weightingScale(p.ownSlice(c));
    CHECK(w[c.grid.fullIndex(3, 1, js)] == Approx(1.0f));
    // A transfer from an isotropic coating flattens the modulation: every φh gets the B_C scale.
    const Coating iso = test::analyticCoating(8, 0.0);
    const AnisotropySlice moved = EditPipeline::transferredSlice(iso, c);
    const auto wt = p.weightingScale(moved);
    for (std::size_t ip = 0; ip < c.grid.nPhi_h(); ++ip)
        CHECK(wt[c.grid.fullIndex(2, 0, ip)] == Approx(1.0f).epsilon(1e-6));
    Coating noSlice = c;
    noSlice.anisotropic.reset();
    CHECK_THROWS_AS(EditPipeline::transferredSlice(noSlice, c), ValueError);
}

TEST_CASE("Interactive resolution adapts to the render time within its bounds", "[viewer]") {
    InteractiveResolution r;
    r.budgetMs = 10.0;
    r.update(40.0);  // 4x over budget: halve the side (at most x0.5 per frame)
    CHECK(r.scale == Approx(0.5));
    r.update(10.0 * 0.9);  // at the aim: unchanged
    CHECK(r.scale == Approx(0.5));
    r.update(1e6);
    r.update(1e6);
    r.update(1e6);
    CHECK(r.scale == Approx(InteractiveResolution::kMinScale));
    r.update(0.001);
    r.update(0.001);
    r.update(0.001);
    r.update(0.001);
    CHECK(r.scale == Approx(1.0));
    r.update(-1.0);  // ignored
    CHECK(r.scale == Approx(1.0));
    // The rest of the frame comes off the budget: 4 of 10 ms elsewhere leaves 5 ms (0.9 · 10 − 4)
    // for a render that took 20 ms: half the side.
    r.scale = 0.5;
    r.update(20.0, 4.0);
    CHECK(r.scale == Approx(0.25));
    // More than the budget elsewhere still leaves a tenth of it for the render.
    r.scale = 0.5;
    r.update(4.0, 50.0);
    CHECK(r.scale == Approx(0.5 * std::sqrt(1.0 / 4.0)));
    r.scale = 0.25;
    CHECK(r.apply(1280) == 320);
    CHECK(r.apply(40) == 16);
}

TEST_CASE("Drag-time sphere tessellation follows the render height", "[viewer]") {
    CHECK(dragSphereSegments(16) == 16);
    CHECK(dragSphereSegments(100) == 32);
    CHECK(dragSphereSegments(200) == 64);
    CHECK(dragSphereSegments(400) == 128);
    CHECK(dragSphereSegments(800) == 192);
    CHECK(dragSphereSegments(100000) == 192);
}

TEST_CASE("Edit history redoes what was undone until a new edit", "[viewer]") {
    EditHistory h;
    AnisoModelParams a, b, c;
    b.a2 = 2.0;
    c.a2 = 3.0;
    h.push(a);  // a -> b
    h.push(b);  // b -> c
    auto u = h.undo(c);
    REQUIRE(u);
    CHECK(*u == b);
    CHECK(h.redoSize() == 1);
    auto r = h.redo(b);
    REQUIRE(r);
    CHECK(*r == c);
    CHECK(h.size() == 2);
    CHECK_FALSE(h.redo(c));
    REQUIRE(h.undo(c));
    h.push(b);  // a new edit drops the redo side
    CHECK(h.redoSize() == 0);
}

TEST_CASE("Viewer scripts parse the workbench actions and reject their bad forms", "[viewer]") {
    const auto a = parseScript("redo\nfit\nsave-scene s.json\nsleep 1.5\nlayout l.json\n", "/base");
    REQUIRE(a.size() == 5);
    CHECK(a[0].verb == ScriptVerb::Redo);
    CHECK(a[1].verb == ScriptVerb::Fit);
    CHECK(a[2].verb == ScriptVerb::SaveScene);
    CHECK(a[2].args[0] == "/base/s.json");
    CHECK(a[3].numbers[0] == 1.5);
    CHECK(a[4].verb == ScriptVerb::Layout);
    CHECK_THROWS_WITH(parseScript("save-scene s.png\n", "/b", "t.txt"), Catch::Contains("t.txt:1"));
    CHECK_THROWS_WITH(parseScript("sleep -1\n", "/b", "t.txt"), Catch::Contains("0..600"));
    CHECK_THROWS_AS(parseScript("fit now\n", "/b"), FormatError);
    CHECK_THROWS_AS(parseScript("layout\n", "/b"), FormatError);
}

TEST_CASE("Viewer scripts parse antialias and the alignment panel's actions", "[viewer]") {
    CHECK(parseScript("marker off\n", "/b")[0].verb == ScriptVerb::Marker);
    const auto a = parseScript("antialias on\nfield radial\nfield-set rotationDeg=-12.5\nfield-save f.json\n", "/base");
    REQUIRE(a.size() == 4);
    CHECK(a[0].verb == ScriptVerb::Antialias);
    CHECK(a[0].args[0] == "on");
    CHECK(a[1].verb == ScriptVerb::Field);
    CHECK(a[1].args[0] == "radial");
    CHECK(a[2].verb == ScriptVerb::FieldSet);
    CHECK(a[2].args[0] == "rotationDeg");
    CHECK(a[2].numbers[0] == -12.5);
    CHECK(a[3].verb == ScriptVerb::FieldSave);
    CHECK(a[3].args[0] == "/base/f.json");
    CHECK_THROWS_WITH(parseScript("antialias 4\n", "/b", "t.txt"), Catch::Contains("on or off"));
    CHECK_THROWS_WITH(parseScript("field-set widthMm\n", "/b", "t.txt"), Catch::Contains("NAME=VALUE"));
    CHECK_THROWS_WITH(parseScript("field-set widthMm=wide\n", "/b", "t.txt"), Catch::Contains("not a finite number"));
    CHECK_THROWS_WITH(parseScript("field-save f.png\n", "/b", "t.txt"), Catch::Contains(".json"));
    CHECK_THROWS_AS(parseScript("field\n", "/b"), FormatError);
}

TEST_CASE("Slice plots: the residual is model minus measured, updated only when the params change", "[viewer]") {
    const Coating c = test::analyticCoating(8);
    REQUIRE(c.anisotropic);
    const AngularGrid& g = c.grid;
    AnisoModelParams p = initialParams(c);
    SlicePlotCache cache;
    CHECK(cache.update(g, &c.anisotropic->values, p));
    CHECK_FALSE(cache.update(g, &c.anisotropic->values, p));
    const SlicePlots& s = cache.plots();
    REQUIRE(s.measured.size() == g.nTheta_h() * g.nPhi_h());
    const auto model = evaluateSliceRemapped(p, g);
    double sum = 0.0;
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip) {
            const std::size_t i = g.anisoIndex(ih, ip);
            CHECK(s.measured[i] == Approx(remap(c.anisotropic->values[i], g.theta_h[ih], p.rhoRef)));
            CHECK(s.residual[i] == Approx(model[i] - s.measured[i]));
            CHECK(std::fabs(s.residual[i]) <= s.residualMax);
            CHECK(s.measured[i] >= s.lo);
            CHECK(s.model[i] <= s.hi);
            sum += s.residual[i] * s.residual[i];
        }
    CHECK(s.rmse == Approx(std::sqrt(sum / s.model.size())));
    p.muPhi2 += 0.5;
    CHECK(cache.update(g, &c.anisotropic->values, p));
    CHECK_FALSE(cache.plots().model == model);
    // Without a measured slice: the model alone.
    CHECK(cache.update(g, nullptr, p));
    CHECK(cache.plots().measured.empty());
    CHECK(cache.plots().residual.empty());
    const auto rows = profileRowsOf(19, 4);
    CHECK(rows.front() == 0);
    CHECK(rows.size() == 4);
    CHECK(std::is_sorted(rows.begin(), rows.end()));
    CHECK(rows.back() <= 9);
}

TEST_CASE("Scene files carry the environment, coat, ground, tone curve and alignment field", "[viewer][scene]") {
    SceneFile s;
    s.coating = "/data/coat";
    s.mesh = "car";
    s.settings.environment = studioEnvironment();
    s.settings.environmentRotationDeg = 40.0;
    s.settings.environmentIntensity = 1.5;
    s.settings.lights = environmentLights(*s.settings.environment, 16, degToRad(40.0), 1.5);
    s.settings.backgroundMode = BackgroundMode::Blurred;
    s.settings.coat.enabled = true;
    s.settings.coat.ior = 1.45;
    s.settings.ground.enabled = true;
    s.settings.ground.height = -0.25;
    s.settings.ground.halfExtent = {2.0, 0.7, 0.9};
    AlignmentField field;
    field.kind = FieldKind::Radial;
    field.centre = {0.1, 0.2, 0.3};
    field.rotationDeg = 30.0;
    s.settings.field = std::make_shared<AlignmentField>(field);
    s.tone = "agx";
    const SceneFile r = sceneFromJson(sceneToJson(s), "/data", "scene.json");
    REQUIRE(r.settings.environment);
    CHECK(r.settings.environment->name == "studio");
    CHECK(r.settings.environmentRotationDeg == 40.0);
    CHECK(r.settings.environmentIntensity == 1.5);
    // Median cut is deterministic: the same count, rotation and intensity give the same lights.
    REQUIRE(r.settings.lights.size() == s.settings.lights.size());
    for (std::size_t i = 0; i < r.settings.lights.size(); ++i) {
        CHECK(glm::length(r.settings.lights[i].direction - s.settings.lights[i].direction) < 1e-12);
        CHECK(glm::length(r.settings.lights[i].irradiance - s.settings.lights[i].irradiance) < 1e-12);
    }
    CHECK(r.settings.backgroundMode == BackgroundMode::Blurred);
    CHECK(r.settings.coat.enabled);
    CHECK(r.settings.coat.ior == 1.45);
    CHECK(r.settings.ground.enabled);
    CHECK(r.settings.ground.height == -0.25);
    CHECK(r.settings.ground.halfExtent.x == 2.0);
    CHECK(sceneToneCurve(r) == ToneCurve::Agx);
    REQUIRE(r.settings.field);
    CHECK(r.settings.field->kind == FieldKind::Radial);
    CHECK(r.settings.field->rotationDeg == 30.0);
    CHECK(glm::length(r.settings.field->centre - field.centre) < 1e-12);

    // Bad sections are named.
    nlohmann::json j = sceneToJson(s);
    j["environment"]["background"] = "sky";
    CHECK_THROWS_WITH(sceneFromJson(j, "/data", "scene.json"), Catch::Contains("environment.background"));
    j = sceneToJson(s);
    j["exposure"]["tone"] = "filmic";
    CHECK_THROWS_WITH(sceneFromJson(j, "/data", "scene.json"), Catch::Contains("exposure.tone"));
    j = sceneToJson(s);
    j["environment"]["name"] = "/no/such/map.exr";
    CHECK_THROWS_WITH(sceneFromJson(j, "/data", "scene.json"), Catch::Contains("/no/such/map.exr"));
}

TEST_CASE("A scene file nested 100,000 levels deep is refused in one error naming it", "[viewer][scene][hostile]") {
    test::TempDir dir("scene-deep");
    const auto path = dir / "deep.json";
    std::ofstream(path) << "{\"x\": " << std::string(100000, '[') << std::string(100000, ']') << "}";
    try {
        (void)loadSceneFile(path);
        FAIL("a 100,000-deep scene file was accepted");
    } catch (const FormatError& e) {
        CHECK_THAT(e.what(), Catch::Contains(path.string()) && Catch::Contains("deeper"));
    }
}
