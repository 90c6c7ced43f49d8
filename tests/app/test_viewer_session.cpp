// The viewer session on the shared renderer in a headless (OSMesa) context: modes, live edits,
// undo, comparison, screenshots, and bad input that leaves the previous state in place.
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <fstream>

#include <GL/glcorearb.h>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "anicoat/app/headless_context.h"
#include "anicoat/app/scene.h"
#include "anicoat/app/scene_file.h"
#include "anicoat/view/hover_probe.h"
#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/shading/environment.h"
#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/image_io.h"
#include "support/test_coating.h"
#include "support/test_render_mode.h"
#include "support/window_target.h"
#include "support/temp_dir.h"
#include "anicoat/view/viewer_session.h"

using namespace anicoat;

// Under the sanitizer build, LeakSanitizer reports a few hundred bytes that libOSMesa allocates
// in OSMesaMakeCurrent and never frees; they are the driver's, not the viewer's, and would fail
// every case of this executable at exit. LeakSanitizer reads this hook of the program.
extern "C" const char* __lsan_default_suppressions() { return "leak:libOSMesa.so\n"; }

namespace {

struct SessionFixture {
    HeadlessContext context;
    ViewerSession session{HeadlessContext::getProcAddress()};
};

SessionFixture& fixture() {
    static SessionFixture f;
    return f;
}

constexpr int kViewW = 96, kViewH = 72;

double imageSum(const Image& a) {
    double s = 0.0;
    for (float v : a.values()) s += v;
    return s;
}

Image render(ViewerSession& s) {
    REQUIRE(s.renderFrame(kViewW, kViewH));
    return s.frame();
}

double maxAbsDiff(const Image& a, const Image& b) {
    REQUIRE(a.sameShape(b));
    double m = 0.0;
    for (std::size_t i = 0; i < a.values().size(); ++i)
        m = std::max(m, double(std::fabs(a.values()[i] - b.values()[i])));
    return m;
}

}  // namespace

TEST_CASE("Viewer session: every mode renders, edits show at once and undo restores the image", "[viewer][gpu]") {
    ViewerSession& s = fixture().session;
    s.setCoating(test::analyticCoating(16));
    for (RenderMode m : {RenderMode::Reference, RenderMode::Isotropic, RenderMode::Shift, RenderMode::Parametric,
                         RenderMode::Weighting}) {
        INFO(renderModeName(m));
        REQUIRE(s.modeAvailable(m));
        s.setMode(m);
        const Image img = render(s);
        CHECK(imageSum(img) > 0.0);
    }
    s.setMode(RenderMode::Parametric);
    const Image before = render(s);
    s.editParam("muPhi2Deg", "90");
    CHECK(s.history().size() == 1);
    const Image edited = render(s);
    CHECK(maxAbsDiff(before, edited) > 1e-3);
    s.editParam("lobe", "cauchy");
    CHECK(s.params().lobe == lobeType<CauchyLobe>());
    REQUIRE(s.undo());
    REQUIRE(s.undo());
    CHECK_FALSE(s.undo());
    CHECK(maxAbsDiff(before, render(s)) == 0.0);
    // An invalid edit changes nothing.
    CHECK_THROWS_AS(s.editParam("sigmaPhi2Deg", "-5"), ValueError);
    CHECK_THROWS_AS(s.editParam("nope", "1"), ValueError);
    CHECK_THROWS_AS(s.editParam("symmetric", "maybe"), ValueError);
    CHECK(s.history().empty());
    CHECK(maxAbsDiff(before, render(s)) == 0.0);
    // Reset is undoable.
    s.editParam("a2", "5");
    s.resetParams();
    CHECK(maxAbsDiff(before, render(s)) == 0.0);
    CHECK(s.history().size() == 2);
}

TEST_CASE("Viewer session: comparison views and screenshots", "[viewer][gpu]") {
    test::TempDir dir("viewer-session");
    ViewerSession& s = fixture().session;
    s.setCoating(test::analyticCoating(16));
    s.setMode(RenderMode::Shift);
    const Image single = render(s);
    s.setCompare(CompareMode::Difference, RenderMode::Shift);
    const Image self = render(s);
    CHECK(imageSum(self) == 0.0);
    s.setCompare(CompareMode::Difference, RenderMode::Isotropic);
    CHECK(imageSum(render(s)) > 0.0);
    s.setCompare(CompareMode::SideBySide, RenderMode::Isotropic);
    CHECK(render(s).width() == kViewW);
    s.setCompare(CompareMode::Off, RenderMode::Isotropic);
    CHECK(maxAbsDiff(single, render(s)) == 0.0);

    s.screenshot(dir / "a.exr");
    s.screenshot(dir / "a.png");
    const Image exr = readImage(dir / "a.exr");
    CHECK(maxAbsDiff(exr, single) == 0.0);  // float EXR: the linear frame exactly
    CHECK(readImageHeader(dir / "a.png").width == kViewW);
    CHECK_THROWS_AS(s.screenshot(dir / "a.jpg"), ValueError);
}

TEST_CASE("Viewer session: a coating, mesh or params file that fails to load keeps the previous one", "[viewer][gpu]") {
    test::TempDir dir("viewer-bad");
    ViewerSession& s = fixture().session;
    const Coating good = test::analyticCoating(16);
    saveCoating(good, dir / "good");
    s.openCoating(dir / "good");
    s.setMode(RenderMode::Shift);
    const Image before = render(s);

    std::filesystem::create_directories(dir / "broken");
    std::ofstream(dir / "broken" / "coating.json") << "{ not json";
    CHECK_THROWS_AS(s.openCoating(dir / "broken"), Error);
    CHECK_THROWS_AS(s.openCoating(dir / "missing"), Error);
    std::ofstream(dir / "bad.gltf") << "{\"asset\": 3}";
    CHECK_THROWS_AS(s.setMesh((dir / "bad.gltf").string()), Error);
    CHECK_THROWS_AS(s.setMesh((dir / "none.gltf").string()), Error);
    std::ofstream(dir / "p.json") << "{\"version\": 99}";
    CHECK_THROWS_AS(s.loadParams(dir / "p.json"), Error);
    CHECK_THROWS_AS(s.setMode(static_cast<RenderMode>(99)), Error);
    CHECK(s.meshName() == "sphere");
    CHECK(s.coatingDir() == dir / "good");
    CHECK(maxAbsDiff(before, render(s)) == 0.0);

    // Save and load the params round trip.
    s.editParam("sigmaPhi2Deg", "40");
    s.saveParams(dir / "saved.json");
    s.resetParams();
    s.loadParams(dir / "saved.json");
    CHECK(radToDeg(s.params().sigmaPhi2) == Approx(40.0));
}

TEST_CASE("Viewer session: the anisotropy of another coating drives the shift mode", "[viewer][gpu][long]") {
    test::TempDir dir("viewer-transfer");
    ViewerSession& s = fixture().session;
    saveCoating(test::analyticCoating(16, 0.0), dir / "iso");
    saveCoating(test::analyticCoating(16, 1.0), dir / "aniso");
    s.openCoating(dir / "iso");
    s.openCoating(dir / "aniso");
    s.setMode(RenderMode::Shift);
    s.setAnisotropySource({AnisotropySource::Kind::Own, 0});
    const Image own = render(s);
    std::size_t isoIndex = s.sources().size();
    for (std::size_t i = 0; i < s.sources().size(); ++i)
        if (s.sources()[i].dir == dir / "iso") isoIndex = i;
    REQUIRE(isoIndex < s.sources().size());
    s.setAnisotropySource({AnisotropySource::Kind::Coating, isoIndex});
    const Image transferred = render(s);
    CHECK(maxAbsDiff(own, transferred) > 1e-3);
    // The isotropic source's anisotropy is flat: shift renders like the isotropic mode.
    s.setMode(RenderMode::Isotropic);
    const Image iso = render(s);
    float peak = 0.0f;
    for (float v : iso.values()) peak = std::max(peak, v);
    // 1e-5 of the peak: the table's scales are B/B_C rounded to float, 1 ± a few ulp here.
    CHECK(maxAbsDiff(transferred, iso) <= 1e-5 * peak);
    CHECK_THROWS_AS(s.setAnisotropySource({AnisotropySource::Kind::Coating, 99}), ValueError);
}

TEST_CASE("Viewer session: a reduced drag frame is presented scaled up to the window", "[viewer][gpu]") {
    ViewerSession& s = fixture().session;
    s.setCoating(test::analyticCoating(16));
    s.setMesh("sphere");
    s.setMode(RenderMode::Shift);
    constexpr int kWinW = 160, kWinH = 120;
    const test::WindowTarget target(kWinW, kWinH);
    const GLuint fbo = target.fbo;
    const auto window = [&] { return target.read(); };
    REQUIRE(s.renderViews(kWinW, kWinH));
    REQUIRE(s.present(fbo, kWinW, kWinH));
    const auto full = window();
    REQUIRE(s.renderViews(kWinW / 4, kWinH / 4, true));  // a drag: quarter size, coarse sphere
    REQUIRE(s.present(fbo, kWinW, kWinH));
    const auto scaled = window();
    // The scaled-up frame fills the whole window like the full one: same background in the
    // corners, the lit sphere in the centre, and close on average (it is a blurrier copy).
    const auto at = [&](const std::vector<unsigned char>& p, int x, int y, int c) {
        return p[(y * kWinW + x) * 4 + c];
    };
    for (int c = 0; c < 3; ++c) {
        CHECK(at(scaled, 1, 1, c) == at(full, 1, 1, c));
        CHECK(at(scaled, kWinW - 2, kWinH - 2, c) == at(full, kWinW - 2, kWinH - 2, c));
    }
    CHECK(at(scaled, kWinW / 2, kWinH / 2, 1) > at(full, 1, 1, 1) + 20);
    double diff = 0.0;
    for (std::size_t i = 0; i < full.size(); ++i) diff += std::abs(int(full[i]) - int(scaled[i]));
    CHECK(diff / full.size() < 12.0);  // mean over channels, of 255
    // Back to a full frame: the loaded mesh is drawn again, bit for bit.
    REQUIRE(s.renderViews(kWinW, kWinH));
    REQUIRE(s.present(fbo, kWinW, kWinH));
    CHECK(window() == full);
}

TEST_CASE("Viewer session: params come from the coating's file, the demo's params folder, or a fit",
          "[viewer][gpu][long]") {
    test::TempDir dir("viewer-params");
    ViewerSession& s = fixture().session;
    const Coating c = test::analyticCoating(16);
    // The demo's layout: coatings/NAME and params/NAME.json beside it.
    saveCoating(c, dir / "demo" / "coatings" / "c1");
    AnisoModelParams file = initialParams(c);
    file.muPhi2 = degToRad(33.0);
    std::filesystem::create_directories(dir / "demo" / "params");
    saveParams(dir / "demo" / "params" / "c1.json", file);
    CHECK(findParamsFor(dir / "demo" / "coatings" / "c1") == dir / "demo" / "params" / "c1.json");
    s.openCoating(dir / "demo" / "coatings" / "c1");
    CHECK(s.paramsOrigin() == ParamsOrigin::Loaded);
    CHECK(s.paramsFile() == dir / "demo" / "params" / "c1.json");
    CHECK(radToDeg(s.params().muPhi2) == Approx(33.0));
    // DIR/params.json wins over the demo's file.
    saveParams(dir / "demo" / "coatings" / "c1" / "params.json", initialParams(c));
    CHECK(findParamsFor(dir / "demo" / "coatings" / "c1") == dir / "demo" / "coatings" / "c1" / "params.json");

    // No params anywhere: the coating's own fit, not the model's defaults.
    saveCoating(c, dir / "plain");
    CHECK(findParamsFor(dir / "plain").empty());
    s.openCoating(dir / "plain");
    CHECK(s.paramsOrigin() == ParamsOrigin::Fitted);
    CHECK(s.history().empty());
    CHECK_FALSE(s.params() == initialParams(c));
    const AnisoModelParams fitted = s.params();

    // The modes that read the model.
    s.setMode(RenderMode::Shift);
    CHECK_FALSE(s.modelInUse());
    s.setAnisotropySource({AnisotropySource::Kind::Model, 0});
    CHECK(s.modelInUse());
    s.setAnisotropySource({AnisotropySource::Kind::Own, 0});
    s.setMode(RenderMode::Parametric);
    CHECK(s.modelInUse());

    // Edit, undo back to the fit, redo the edit; Fit again is one more undo step.
    const Image atFit = render(s);
    s.editParam("muPhi2Deg", "200");
    CHECK(s.paramsOrigin() == ParamsOrigin::Edited);
    const Image edited = render(s);
    CHECK(maxAbsDiff(atFit, edited) > 1e-3);
    REQUIRE(s.undo());
    CHECK(s.paramsOrigin() == ParamsOrigin::Fitted);
    CHECK(s.params() == fitted);
    REQUIRE(s.redo());
    CHECK_FALSE(s.redo());
    CHECK(maxAbsDiff(edited, render(s)) == 0.0);
    s.fitParams();
    CHECK(s.paramsOrigin() == ParamsOrigin::Fitted);
    CHECK(s.history().size() == 2);
    CHECK(maxAbsDiff(edited, render(s)) > 1e-3);
    // A coating without an anisotropic slice cannot be fitted; nothing changes.
    Coating iso = c;
    iso.anisotropic.reset();
    s.setCoating(iso);
    CHECK(s.paramsOrigin() == ParamsOrigin::Defaults);
    CHECK_THROWS_AS(s.fitParams(), ValueError);
}

TEST_CASE("Viewer session: the mesh's defaults (car alignment 90) are the command line's", "[viewer][gpu]") {
    ViewerSession& s = fixture().session;
    s.setCoating(test::analyticCoating(16));
    s.settings().alignmentDeg = 17.0;
    s.setMesh("car");
    const ShadingSettings d = defaultSettings(loadSceneMesh("car"));
    CHECK(s.settings().alignmentDeg == d.alignmentDeg);
    CHECK(s.settings().alignmentDeg == 90.0);
    CHECK(s.settings().metresPerUnit == d.metresPerUnit);
    const CameraPose p = s.viewPose(1.5);
    CHECK(glm::length(p.eye - d.camera.eye) < 1e-9);
    // Auto exposure on the first full frame, as `anicoat render` without --exposure.
    CHECK(s.autoExposurePending());
    REQUIRE(s.renderFrame(kViewW, kViewH));
    CHECK_FALSE(s.autoExposurePending());
    // As `anicoat render` (black background) computes it for the same view: the viewer's grey
    // background pixels do not count.
    ShadingSettings black = s.settings();
    black.background = {0.0, 0.0, 0.0};
    const CameraPose pose = s.renderedPose();
    black.camera = {pose.eye, pose.target, pose.up, pose.fovYDeg};
    s.renderer().setSettings(black);
    REQUIRE(s.renderer().render(kViewW, kViewH));
    CHECK(s.exposureEv == Approx(autoExposureEv(s.renderer().readPixels(0))));
    s.setMesh("sphere");
}

TEST_CASE("Viewer session: a narrow view moves the camera back so the framed sphere fits across", "[viewer][gpu]") {
    ViewerSession& s = fixture().session;
    s.setCoating(test::analyticCoating(16));
    s.setMesh("sphere");
    const CameraPose wide = s.viewPose(1.6);
    CHECK(glm::length(wide.eye - s.camera().pose().eye) == 0.0);
    const double a = degToRad(wide.fovYDeg) / 2, d = glm::length(wide.eye - wide.target);
    const double radius = d * std::sin(a);  // the sphere that just fills the vertical field of view
    for (double aspect : {0.9, 0.5, 0.25}) {
        const CameraPose p = s.viewPose(aspect);
        const double b = std::atan(aspect * std::tan(a));
        INFO("aspect " << aspect);
        CHECK(radius / glm::length(p.eye - p.target) == Approx(std::sin(b)).epsilon(1e-9));
        CHECK(glm::length(glm::normalize(p.eye - p.target) - glm::normalize(wide.eye - wide.target)) < 1e-12);
    }
}

TEST_CASE("Viewer session: a registered render mode is offered, rendered and saved in scene files",
          "[viewer][gpu][modes]") {
    // tests/support/test_render_mode.h: half-iso, iso's table at half the scale.
    const RenderMode half = test::halfIsoMode();
    test::TempDir dir("viewer-registered-mode");
    ViewerSession& s = fixture().session;
    saveCoating(test::analyticCoating(16), dir / "coat");
    s.openCoating(dir / "coat");
    // The combo and the `mode` script action list and parse through the registry.
    bool listed = false;
    for (const RenderModeSpec& m : renderModes()) listed = listed || m.mode == half;
    CHECK(listed);
    REQUIRE(s.modeAvailable(half));
    s.setMode(RenderMode::Isotropic);
    const Image iso = render(s);
    s.setMode(parseRenderMode("half-iso"));
    CHECK_FALSE(s.modelInUse());
    const Image img = render(s);
    // Every linear value is iso's halved (the sphere) or iso's own (the background, which no
    // table scales), and the sphere covers a good part of the frame.
    REQUIRE(img.sameShape(iso));
    std::size_t halvedValues = 0, otherValues = 0;
    for (std::size_t i = 0; i < img.values().size(); ++i) {
        const float a = img.values()[i], b = iso.values()[i];
        if (std::fabs(a - b) <= 1e-6f) continue;
        if (std::fabs(a - test::kHalfIsoScale * b) <= 1e-6f) ++halvedValues;
        else ++otherValues;
    }
    INFO("halved " << halvedValues << ", other " << otherValues << " of " << img.values().size());
    CHECK(otherValues == 0);
    CHECK(halvedValues > img.values().size() / 10);

    s.saveScene(dir / "scene.json");
    const SceneFile f = loadSceneFile(dir / "scene.json");
    CHECK(f.mode == half);
    CHECK(sceneToJson(f)["mode"]["name"] == "half-iso");
    const Image again = renderSceneFile(f, kViewW, kViewH, HeadlessContext::getProcAddress());
    CHECK(maxAbsDiff(again, s.frame()) < 1e-5);
}

TEST_CASE("Viewer session: the scene file holds what was rendered and reads back", "[viewer][gpu]") {
    test::TempDir dir("viewer-scenefile");
    ViewerSession& s = fixture().session;
    saveCoating(test::analyticCoating(16), dir / "coat");
    s.openCoating(dir / "coat");
    s.setMode(RenderMode::Parametric);
    s.settings().alignmentDeg = 25.0;
    s.setExposure(0.5);
    s.camera().orbit(30.0, 5.0);
    REQUIRE(s.renderFrame(kViewW, kViewH));
    s.saveScene(dir / "scene.json");
    const SceneFile f = loadSceneFile(dir / "scene.json");
    CHECK(f.coating == std::filesystem::absolute(dir / "coat").lexically_normal());
    CHECK(f.mode == RenderMode::Parametric);
    REQUIRE(f.model);
    {
        // Equal up to the degree <-> radian round trip of the file (the params are fitted on open,
        // so they are arbitrary doubles).
        const nlohmann::json a = paramsToJson(*f.model), b = paramsToJson(s.params());
        REQUIRE(a.size() == b.size());
        for (auto it = b.begin(); it != b.end(); ++it) {
            INFO(it.key());
            REQUIRE(a.contains(it.key()));
            if (it->is_number())
                CHECK(a[it.key()].get<double>() == Approx(it->get<double>()).epsilon(1e-12).margin(1e-300));
            else CHECK(a[it.key()] == *it);
        }
    }
    CHECK(f.settings.alignmentDeg == 25.0);
    CHECK(f.exposureEv == 0.5);
    CHECK(f.width == kViewW);
    CHECK(f.height == kViewH);
    CHECK(glm::length(f.settings.camera.eye - s.renderedPose().eye) == 0.0);
    CHECK(f.settings.light.position == s.settings().light.position);
    // Rendered headless, it is the session's frame.
    const Image again = renderSceneFile(f, kViewW, kViewH, HeadlessContext::getProcAddress());
    CHECK(maxAbsDiff(again, s.frame()) < 1e-5);

    // Bad files name the file and the field.
    nlohmann::json j = sceneToJson(f);
    j["camera"].erase("eye");
    try {
        sceneFromJson(j, dir.path(), "s.json");
        FAIL("no error");
    } catch (const FormatError& e) {
        CHECK(std::string(e.what()).find("s.json: camera.eye") != std::string::npos);
    }
    j = sceneToJson(f);
    j["mode"]["name"] = "sparkly";
    CHECK_THROWS_AS(sceneFromJson(j, dir.path(), "s.json"), FormatError);
    j = sceneToJson(f);
    j["version"] = 7;
    CHECK_THROWS_WITH(sceneFromJson(j, dir.path(), "s.json"), Catch::Contains("version"));
    j = sceneToJson(f);
    j["mode"].erase("model");
    CHECK_THROWS_WITH(sceneFromJson(j, dir.path(), "s.json"), Catch::Contains("parametric needs"));
    // Relative paths are read against the scene file's folder.
    j = sceneToJson(f);
    j["coating"]["dir"] = "coat";
    CHECK(sceneFromJson(j, dir.path(), "s.json").coating == dir / "coat");
}

TEST_CASE("Viewer session: the angle map behind the plots' highlight agrees with the hover probe", "[viewer][gpu]") {
    ViewerSession& s = fixture().session;
    s.setCoating(test::analyticCoating(16));
    s.setMesh("sphere");
    s.setMode(RenderMode::Parametric);
    s.settings().alignmentDeg = 35.0;
    REQUIRE(s.renderFrame(kViewW, kViewH));
    const AngleMap& m = s.angleMap(1000);  // the view's own size
    REQUIRE(m.width == kViewW);
    REQUIRE(m.height == kViewH);
    std::size_t compared = 0, covered = 0;
    for (int y = 2; y < kViewH; y += 5)
        for (int x = 2; x < kViewW; x += 5) {
            const ProbeResult p = s.probe(x + 0.5, y + 0.5);
            const float th = m.theta_h[static_cast<std::size_t>(y) * kViewW + x];
            covered += std::isfinite(th);
            if (!p.hit || !p.lit || !std::isfinite(th) || p.angles.theta_h < degToRad(5.0)) continue;
            ++compared;
            INFO("pixel " << x << ", " << y);
            CHECK(th == Approx(p.angles.theta_h).margin(degToRad(1.0)));
            const double dphi =
                std::remainder(m.phi_h[static_cast<std::size_t>(y) * kViewW + x] - p.angles.phi_h, 2.0 * kPi);
            CHECK(std::fabs(dphi) < degToRad(2.0));
        }
    CHECK(compared > 40);
    CHECK(covered > compared / 2);
    // Cached until the next render.
    CHECK(&s.angleMap(1000) == &m);
    CHECK(s.angleMap(1000).width == kViewW);
}

TEST_CASE("Viewer session: progressive refinement accumulates light batches into the full render",
          "[viewer][gpu][environment]") {
    ViewerSession& s = fixture().session;
    s.setCoating(test::analyticCoating(16));
    s.setMode(RenderMode::Reference);
    const ShadingSettings before = s.settings();
    const auto env = studioEnvironment();
    s.settings().light.intensity = 0.0;
    s.settings().environment = env;
    s.settings().backgroundMode = BackgroundMode::Blurred;
    s.settings().lights = environmentLights(*env, 64, 0.0, 1.0);
    s.setAccumulation(-1);
    const Image all = render(s);
    // The batches one frame after another, as EnvironmentPanel gives them once the view is still.
    const auto batches = environmentLightBatches(*env, 16, 64, 0.0, 1.0);
    Image mean;
    for (std::size_t j = 0; j < batches.size(); ++j) {
        s.settings().lights = batches[j];
        s.setAccumulation(static_cast<int>(j));
        mean = render(s);
    }
    s.setAccumulation(-1);
    const double scale = maxAbsDiff(all, Image(all.width(), all.height(), 3, 0.0f));
    WARN("running mean of the batches against 64 lights: max |diff| " << maxAbsDiff(mean, all) << " of " << scale);
    CHECK(maxAbsDiff(mean, all) < 1e-4 * scale);
    s.settings() = before;
}

TEST_CASE("Viewer session: 2x2 supersampling gives silhouettes intermediate coverage, none without it",
          "[viewer][gpu]") {
    test::TempDir dir("viewer-ssaa");
    ViewerSession& s = fixture().session;
    saveCoating(test::analyticCoating(16), dir / "coat");
    s.openCoating(dir / "coat");
    s.setMode(RenderMode::Isotropic);
    auto edges = [&](int factor, double& ms, std::size_t& object) {
        s.renderer().setSupersample(factor);
        REQUIRE(s.renderFrame(kViewW, kViewH));  // warm: tables and shaders
        const auto t0 = std::chrono::steady_clock::now();
        REQUIRE(s.renderFrame(kViewW, kViewH));
        ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        const Image a = s.renderer().readAlpha(0);
        REQUIRE(a.width() == kViewW);
        REQUIRE(a.height() == kViewH);
        std::size_t between = 0;
        object = 0;
        for (float v : a.values()) {
            between += v > 0.01f && v < 0.99f;
            object += v >= 0.99f;
        }
        return between;
    };
    double msOff = 0.0, msOn = 0.0;
    std::size_t objOff = 0, objOn = 0;
    const std::size_t off = edges(1, msOff, objOff), on = edges(2, msOn, objOn);
    WARN("coverage strictly between 0 and 1: " << off << " pixels without, " << on << " with 2x2 supersampling; "
                                               << objOff << " / " << objOn << " fully covered; frame " << msOff << " / "
                                               << msOn << " ms");
    CHECK(off == 0);
    // The sphere's outline is about π · 60 px long at this size: most of its pixels are partly covered.
    CHECK(on > 100);
    // The resolve keeps the image: the interior is the same object.
    CHECK(std::fabs(double(objOn) - double(objOff)) < 0.05 * objOff);
    // The scene file records it, and the command line's renderer uses it.
    s.saveScene(dir / "scene.json");
    const SceneFile f = loadSceneFile(dir / "scene.json");
    CHECK(f.supersample == 2);
    CHECK_THROWS_AS(s.renderer().setSupersample(3), ValueError);
    s.renderer().setSupersample(1);
}
