// The GL renderer under an environment against the CPU reference: the same median-cut lights,
// the clear coat's prefiltered reflection, the background and the ground (tests on llvmpipe).
#include <catch2/catch.hpp>

#include <cmath>
#include <algorithm>
#include <functional>

#include <glm/geometric.hpp>

#include "anicoat/app/scene.h"
#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/shading/environment.h"
#include "anicoat/core/geometry/mesh.h"
#include "support/render_fixture.h"
#include "support/test_coating.h"

using namespace anicoat;
using namespace anicoat::test;

namespace {

constexpr int kEnvSize = 128;

Image renderSphereGl(const Coating& coating, RenderMode mode, const ShadingSettings& s, int size = kEnvSize) {
    CoatingRenderer& r = gl().renderer;
    r.setCoating(coating);
    r.setMode(mode);
    r.setMesh(makeUvSphere(1.0, 192, 96));
    r.setSettings(s);
    REQUIRE(r.render(size, size));
    return r.readPixels();
}

Coating constantCoating(float brdf) {
    Coating c = analyticCoating(8, 0.0);
    for (Image& im : c.full->images)
        for (float& v : im.values()) v = brdf;
    for (Image& im : c.characteristic->images)
        for (float& v : im.values()) v = brdf;
    return c;
}

ShadingSettings envSettings(int lights, double rotationDeg = 0.0) {
    ShadingSettings s = testSettings(0.004);
    s.light.intensity = 0.0;
    s.environment = studioEnvironment();
    s.environmentRotationDeg = rotationDeg;
    s.lights = environmentLights(*s.environment, lights, degToRad(rotationDeg), 1.0);
    s.coat.enabled = true;
    return s;
}

// The complement of the covered pixels, shrunk by one pixel (away from the silhouette).
std::vector<unsigned char> exterior(const std::vector<unsigned char>& coverage, int w, int h) {
    std::vector<unsigned char> m(coverage.size(), 0);
    for (int y = 1; y + 1 < h; ++y)
        for (int x = 1; x + 1 < w; ++x) {
            bool none = true;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) none = none && !coverage[(y + dy) * w + x + dx];
            m[y * w + x] = none;
        }
    return m;
}

}  // namespace

TEST_CASE("GL and CPU agree under the environment on the sphere", "[gpu][environment]") {
    const Coating coating = analyticCoating();
    ShadingSettings s = envSettings(16);
    s.backgroundMode = BackgroundMode::Blurred;
    for (bool coat : {false, true}) {
        s.coat.enabled = coat;
        const Image glImg = renderSphereGl(coating, RenderMode::Reference, s);
        const CpuShadingData data(coating, referenceTable(coating.grid));
        std::vector<unsigned char> coverage;
        const Image cpu = renderSphereCpu(data, s, kEnvSize, kEnvSize, &coverage);
        const auto in = interior(coverage, kEnvSize, kEnvSize), out = exterior(coverage, kEnvSize, kEnvSize);
        const double d = meanRelativeDifference(glImg, cpu, &in), bg = meanRelativeDifference(glImg, cpu, &out);
        WARN("GL vs CPU, sphere, studio, 16 lights, coat " << coat << ": object " << d << ", background " << bg);
        CHECK(imageSum(cpu) > 1.0);
        CHECK(d < 0.01);
        CHECK(bg < 0.001);
    }
}

TEST_CASE("GL and CPU agree under the environment on the car with the ground", "[gpu][environment]") {
    const Coating coating = analyticCoating();
    const SceneMesh car = loadSceneMesh("car");
    ShadingSettings s = defaultSettings(car);
    s.metresPerUnit = 0.02;
    s.light.intensity = 0.0;
    s.environment = studioEnvironment();
    s.environmentRotationDeg = 30.0;
    s.lights = environmentLights(*s.environment, 16, degToRad(30.0), 1.0);
    s.coat.enabled = true;
    s.backgroundMode = BackgroundMode::Environment;
    s.ground = groundUnder(car.mesh);
    CoatingRenderer& r = gl().renderer;
    r.setCoating(coating);
    r.setTable(RenderMode::Shift, modeTable(coating, RenderMode::Shift));
    r.setMode(RenderMode::Shift);
    r.setMesh(car.mesh);
    r.setSettings(s);
    REQUIRE(r.render(kEnvSize, kEnvSize));
    const Image glImg = r.readPixels();
    const CpuShadingData data(coating, modeTable(coating, RenderMode::Shift));
    std::vector<unsigned char> coverage;
    const Image cpu = renderMeshCpu(data, s, car.mesh, kEnvSize, kEnvSize, &coverage);
    const auto in = interior(coverage, kEnvSize, kEnvSize), out = exterior(coverage, kEnvSize, kEnvSize);
    const double d = meanRelativeDifference(glImg, cpu, &in), bg = meanRelativeDifference(glImg, cpu, &out);
    WARN("GL vs CPU, car, studio, 16 lights, coat, ground: object " << d << ", background + ground " << bg);
    CHECK(imageSum(cpu) > 1.0);
    CHECK(d < 0.01);
    CHECK(bg < 0.001);
}

TEST_CASE("White furnace on the GL renderer", "[gpu][environment]") {
    const Coating coating = constantCoating(static_cast<float>(1.0 / kPi));
    ShadingSettings s = testSettings(0.004);
    s.light.intensity = 0.0;
    s.environment = makeEnvironment(Image(256, 128, 3, 1.0f), "furnace");
    s.lights = environmentLights(*s.environment, 256, 0.0, 1.0);
    std::vector<unsigned char> coverage;
    const CpuShadingData data(coating, referenceTable(coating.grid));
    renderSphereCpu(data, s, kEnvSize, kEnvSize, &coverage);
    const auto in = interior(coverage, kEnvSize, kEnvSize);
    for (bool coat : {false, true}) {
        s.coat.enabled = coat;
        const Image img = renderSphereGl(coating, RenderMode::Reference, s);
        double sum = 0.0, worst = 0.0, most = 0.0;
        int n = 0;
        for (int y = 0; y < kEnvSize; ++y)
            for (int x = 0; x < kEnvSize; ++x)
                if (in[y * kEnvSize + x]) {
                    const double v = img.at(x, y, 1);
                    sum += v;
                    worst = std::max(worst, std::fabs(v - 1.0));
                    most = std::max(most, v);
                    ++n;
                }
        WARN("GL furnace, 256 lights, coat " << coat << ": mean " << sum / n << ", worst |L - 1| " << worst
                                             << ", brightest " << most);
        if (!coat) {
            CHECK(sum / n == Approx(1.0).margin(0.003));
            CHECK(worst < 0.012);  // 256 lights: 0.6 % on the CPU, plus half-float texels
        } else {
            CHECK(most <= 1.0 + 0.012);
        }
    }
}

TEST_CASE("Rotating the environment by 360 degrees gives the same image, by 180 another", "[gpu][environment]") {
    const Coating coating = analyticCoating();
    ShadingSettings a = envSettings(16, 20.0), b = envSettings(16, 380.0), c = envSettings(16, 200.0);
    for (ShadingSettings* s : {&a, &b, &c}) s->backgroundMode = BackgroundMode::Environment;
    const Image ia = renderSphereGl(coating, RenderMode::Reference, a);
    const Image ib = renderSphereGl(coating, RenderMode::Reference, b);
    const Image ic = renderSphereGl(coating, RenderMode::Reference, c);
    const double same = meanRelativeDifference(ib, ia), other = meanRelativeDifference(ic, ia);
    WARN("environment rotated 360°: " << same << ", 180°: " << other);
    CHECK(same < 1e-4);
    CHECK(other > 0.05);
}

TEST_CASE("The coat reflects a bright patch where the mapping says (GL)", "[gpu][environment]") {
    const Coating coating = constantCoating(0.0f);
    ShadingSettings s = testSettings(0.004);
    s.camera.eye = {0.0, 0.0, 4.2};
    s.light.intensity = 0.0;
    Image map(256, 128, 3, 0.0f);
    for (int y = 50; y < 53; ++y)
        for (int x = 76; x < 79; ++x)
            for (int c = 0; c < 3; ++c) map.at(x, y, c) = 1000.0f;
    s.environment = makeEnvironment(map, "patch");
    s.environmentRotationDeg = -60.0;
    s.coat.enabled = true;
    s.coat.roughness = 0.0;
    const glm::dvec3 d = envToWorld(envUvToDirection({77.5 / 256, 51.5 / 128}), degToRad(-60.0));
    glm::dvec3 n = glm::normalize(s.camera.eye);
    for (int i = 0; i < 100; ++i) n = glm::normalize(glm::normalize(s.camera.eye - n) + d);
    const glm::dvec3 fwd = glm::normalize(s.camera.target - s.camera.eye);
    const glm::dvec3 right = glm::normalize(glm::cross(fwd, s.camera.up)), up = glm::cross(right, fwd);
    const double ty = std::tan(degToRad(s.camera.fovYDeg) * 0.5);
    const glm::dvec3 rel = n - s.camera.eye;
    const double ex = (glm::dot(rel, right) / (glm::dot(rel, fwd) * ty) + 1.0) * 0.5 * kEnvSize;
    const double ey = (1.0 - glm::dot(rel, up) / (glm::dot(rel, fwd) * ty)) * 0.5 * kEnvSize;
    const Image img = renderSphereGl(coating, RenderMode::Reference, s);
    int bx = 0, by = 0;
    for (int y = 0; y < kEnvSize; ++y)
        for (int x = 0; x < kEnvSize; ++x)
            if (img.at(x, y, 1) > img.at(bx, by, 1)) bx = x, by = y;
    WARN("GL: patch reflection expected at (" << ex << ", " << ey << "), brightest pixel (" << bx + 0.5 << ", "
                                              << by + 0.5 << ")");
    CHECK(img.at(bx, by, 1) > 1.0);
    CHECK(std::hypot(bx + 0.5 - ex, by + 0.5 - ey) < 2.5);
}

TEST_CASE("present applies the ACES and AgX tone curves like toDisplay", "[gpu][environment]") {
    const Coating coating = analyticCoating();
    ShadingSettings s = envSettings(16);
    s.backgroundMode = BackgroundMode::Environment;
    const Image linear = renderSphereGl(coating, RenderMode::Reference, s, 33);
    CoatingRenderer& r = gl().renderer;
    // The OSMesa default framebuffer is 1×1: present the centre pixel and read it back.
    using ReadPixels = void (*)(int, int, int, int, unsigned, unsigned, void*);
    const auto readPixels = reinterpret_cast<ReadPixels>(HeadlessContext::getProcAddress()("glReadPixels"));
    REQUIRE(readPixels);
    for (ToneCurve curve : {ToneCurve::Clip, ToneCurve::Aces, ToneCurve::Agx})
        for (double ev : {-1.0, 1.5, 4.0}) {
            CoatingRenderer::PresentOptions o;
            o.exposureEv = ev;
            o.toneCurve = curve;
            REQUIRE(r.present(0, 0, 0, 1, 1, o));
            unsigned char px[4] = {0, 0, 0, 0};
            readPixels(0, 0, 1, 1, 0x1908 /* GL_RGBA */, 0x1401 /* GL_UNSIGNED_BYTE */, px);
            Image one(1, 1, 3);
            for (int c = 0; c < 3; ++c) one.at(0, 0, c) = linear.at(16, 16, c);
            const Image expected = toDisplay(one, ev, curve);
            INFO(toneCurveName(curve) << " at " << ev << " EV");
            for (int c = 0; c < 3; ++c) CHECK(px[c] / 255.0 == Approx(expected.at(0, 0, c)).margin(1.5 / 255.0));
        }
    // The curves differ from the clip where it saturates.
    Image bright(1, 1, 3, 4.0f);
    CHECK(toDisplay(bright, 0.0, ToneCurve::Clip).at(0, 0, 0) == Approx(1.0));
    CHECK(toDisplay(bright, 0.0, ToneCurve::Aces).at(0, 0, 0) < 0.995);
    CHECK(toDisplay(bright, 0.0, ToneCurve::Agx).at(0, 0, 0) < 0.995);
}

TEST_CASE("readPixels reports the object's coverage under a background and ground", "[gpu][environment]") {
    const Coating coating = analyticCoating();
    ShadingSettings s = envSettings(4);
    s.backgroundMode = BackgroundMode::Environment;
    s.ground = groundUnder(makeUvSphere(1.0, 192, 96));
    renderSphereGl(coating, RenderMode::Reference, s);
    std::vector<unsigned char> glCoverage, cpuCoverage;
    const Image img = gl().renderer.readPixels(0, &glCoverage);
    REQUIRE(glCoverage.size() == static_cast<std::size_t>(kEnvSize) * kEnvSize);
    const CpuShadingData data(coating, referenceTable(coating.grid));
    renderSphereCpu(data, s, kEnvSize, kEnvSize, &cpuCoverage);
    const auto in = interior(cpuCoverage, kEnvSize, kEnvSize), out = exterior(cpuCoverage, kEnvSize, kEnvSize);
    int inside = 0, outside = 0, wrong = 0;
    for (std::size_t i = 0; i < glCoverage.size(); ++i) {
        if (in[i]) ++inside, wrong += !glCoverage[i];
        if (out[i]) ++outside, wrong += glCoverage[i];
    }
    INFO(inside << " interior, " << outside << " exterior pixels");
    CHECK(inside > 1000);
    CHECK(outside > 1000);
    CHECK(wrong == 0);
    CHECK(imageSum(img) > 1.0);
}

TEST_CASE("GL and CPU agree with the smooth remainder and the coat's point-light highlight", "[gpu][environment]") {
    const Coating coating = analyticCoating();
    const CpuShadingData data(coating, referenceTable(coating.grid));
    ShadingSettings s = envSettings(16);
    s.lightRemainder = environmentRemainder(*s.environment, s.lights, 0.0, 1.0);
    ShadingSettings point = testSettings(0.004);  // the point light alone, coat on, no environment
    point.coat.enabled = true;
    point.coat.roughness = 0.1;
    for (const auto& [what, st] :
         {std::pair{"16 lights + remainder, coat", s}, std::pair{"point light + coat", point}}) {
        const Image glImg = renderSphereGl(coating, RenderMode::Reference, st);
        std::vector<unsigned char> coverage;
        const Image cpu = renderSphereCpu(data, st, kEnvSize, kEnvSize, &coverage);
        const auto in = interior(coverage, kEnvSize, kEnvSize);
        const double d = meanRelativeDifference(glImg, cpu, &in);
        WARN("GL vs CPU, sphere, " << what << ": object " << d);
        CHECK(imageSum(cpu) > 1.0);
        CHECK(d < 0.01);
    }
}

TEST_CASE("Accumulating the refinement batches gives the render with all their lights", "[gpu][environment]") {
    const Coating coating = analyticCoating();
    ShadingSettings s = envSettings(64);
    s.backgroundMode = BackgroundMode::Blurred;
    s.ground = GroundPlane{true, 0.15, -1.0, glm::dvec3(0.0), glm::dvec3(1.0), 4.0};
    const Image all = renderSphereGl(coating, RenderMode::Reference, s);
    CoatingRenderer& r = gl().renderer;
    const auto batches = environmentLightBatches(*s.environment, 16, 64, 0.0, 1.0);
    REQUIRE(batches.size() == 4);
    double firstOnly = 0.0;
    for (std::size_t j = 0; j < batches.size(); ++j) {
        s.lights = batches[j];
        r.setSettings(s);
        REQUIRE(r.accumulate(kEnvSize, kEnvSize, 0, static_cast<int>(j)));
        if (j == 0) firstOnly = meanRelativeDifference(r.readPixels(), all);
    }
    const double d = meanRelativeDifference(r.readPixels(), all);
    WARN("running mean of 4 batches of 16 against 64 lights: " << d << " (the first batch alone: " << firstOnly << ")");
    // Float rounding of four blends only: the running mean is the 64-light render.
    CHECK(d < 1e-3);
    CHECK(firstOnly > 10.0 * d);
    // A slot of another size cannot be accumulated into.
    CHECK_FALSE(r.accumulate(kEnvSize / 2, kEnvSize, 0, 1));
    CHECK(r.lastError().find("accumulate") != std::string::npos);
}

namespace {

// The car's triangles of the simple materials whose names pass `keep`, as a mesh of its own
// (same vertices): its coverage is those parts' pixels.
Mesh partsOf(const Mesh& car, const std::function<bool(const std::string&)>& keep) {
    Mesh m = car;
    m.indices.clear();
    m.parts.clear();
    for (const MeshPart& part : car.parts) {
        if (part.material == MeshPart::kCoatingMaterial ||
            !keep(car.materials[static_cast<std::size_t>(part.material)].name))
            continue;
        MeshPart p = part;
        p.firstIndex = static_cast<std::uint32_t>(m.indices.size());
        m.indices.insert(m.indices.end(), car.indices.begin() + part.firstIndex,
                         car.indices.begin() + part.firstIndex + part.indexCount);
        m.parts.push_back(p);
    }
    return m;
}

// The median luminance of the pixels in `mask`: how the part reads, whatever a few highlights do.
double medianLuminance(const Image& img, const std::vector<unsigned char>& mask) {
    std::vector<double> y;
    for (int yy = 0; yy < img.height(); ++yy)
        for (int x = 0; x < img.width(); ++x)
            if (mask[static_cast<std::size_t>(yy) * img.width() + x])
                y.push_back(luminance709(img.at(x, yy, 0), img.at(x, yy, 1), img.at(x, yy, 2)));
    if (y.empty()) return 0.0;
    std::nth_element(y.begin(), y.begin() + static_cast<std::ptrdiff_t>(y.size() / 2), y.end());
    return y[y.size() / 2];
}

}  // namespace

TEST_CASE("The car's glass, chrome, lights and tyres reflect the environment, GL as the CPU reference",
          "[gpu][environment]") {
    const Coating coating = analyticCoating();
    const SceneMesh car = loadSceneMesh("car");
    ShadingSettings s = defaultSettings(car);
    s.metresPerUnit = 0.02;
    s.light.intensity = 0.0;
    s.environment = studioEnvironment();
    s.environmentRotationDeg = 30.0;
    s.lights = environmentLights(*s.environment, 16, degToRad(30.0), 1.0);
    s.lightRemainder = environmentRemainder(*s.environment, s.lights, degToRad(30.0), 1.0);
    s.backgroundMode = BackgroundMode::Colour;
    s.background = glm::dvec3(0.0);
    CoatingRenderer& r = gl().renderer;
    r.setCoating(coating);
    r.setTable(RenderMode::Shift, modeTable(coating, RenderMode::Shift));
    r.setMode(RenderMode::Shift);
    const CpuShadingData data(coating, modeTable(coating, RenderMode::Shift));
    auto both = [&](const Mesh& mesh, const ShadingSettings& settings, std::vector<unsigned char>& mask) {
        r.setMesh(mesh);
        r.setSettings(settings);
        REQUIRE(r.render(kEnvSize, kEnvSize));
        const Image glImg = r.readPixels();
        std::vector<unsigned char> coverage;
        const Image cpu = renderMeshCpu(data, settings, mesh, kEnvSize, kEnvSize, &coverage);
        mask = interior(coverage, kEnvSize, kEnvSize);
        return std::pair<Image, Image>(glImg, cpu);
    };
    // Every part that is not paint: GL and the CPU reference within 1 % (as the whole car).
    std::vector<unsigned char> mask;
    const Mesh nonPaint = partsOf(car.mesh, [](const std::string&) { return true; });
    REQUIRE(!nonPaint.indices.empty());
    const auto [glAll, cpuAll] = both(nonPaint, s, mask);
    const double d = meanRelativeDifference(glAll, cpuAll, &mask);
    WARN("GL vs CPU, the car's non-paint parts under the studio with the remainder: " << d);
    CHECK(imageSum(cpuAll) > 0.1);
    CHECK(d < 0.01);
    // The glass under the bright studio: a dielectric mirror reflects F0 = 4 % of the map
    // head-on and more towards grazing, so its median pixel must be a visible share of the map's
    // mean radiance (3 %; the glass sees the darker half of the studio too). Lit by the 16 lights
    // alone (the shading before, kept where there is no map) the median pixel is only its dark
    // base colour's diffuse light, 1.5 % of the map's mean, and a near-mirror lobe shows a light
    // only where one of the 16 points falls in it: with the map the median must be at least
    // twice that.
    const Mesh glass = partsOf(car.mesh, [](const std::string& n) { return n == "glass"; });
    REQUIRE(!glass.indices.empty());
    const auto [glGlass, cpuGlass] = both(glass, s, mask);
    const glm::dvec3 mapMeanRgb = s.environment->radiance({0, 1, 0}, s.environment->levelCount() - 1.0);
    const double mapMean = luminance709(mapMeanRgb.x, mapMeanRgb.y, mapMeanRgb.z);
    const double withMap = medianLuminance(glGlass, mask), withMapCpu = medianLuminance(cpuGlass, mask);
    ShadingSettings lightsOnly = s;
    lightsOnly.environment = nullptr;
    lightsOnly.lightRemainder = {};
    const auto [glOld, cpuOld] = both(glass, lightsOnly, mask);
    const double without = medianLuminance(glOld, mask);
    WARN("glass median luminance under the studio: " << withMap << " (CPU " << withMapCpu << "), lights only "
                                                     << without << ", the map's mean " << mapMean);
    CHECK(withMap > 0.03 * mapMean);
    CHECK(withMap > 2.0 * without);
    CHECK(std::fabs(withMap / withMapCpu - 1.0) < 0.01);
}
