// Alignment fields in the GL renderer (shaders/common_alignment.glsl) against the CPU reference
// (alignment_field.h), whose directions the core tests check against each kind's definition.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <memory>

#include <glm/geometric.hpp>

#include "anicoat/core/shading/alignment_field.h"
#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/geometry/mesh.h"
#include "support/temp_dir.h"
#include "support/render_fixture.h"
#include "support/test_coating.h"

using namespace anicoat;
using namespace anicoat::test;

namespace {

constexpr int kAlignSize = 128;

Image renderField(const Coating& coating, const ShadingSettings& s) {
    CoatingRenderer& r = gl().renderer;
    r.setCoating(coating);
    r.setMode(RenderMode::Reference);
    r.setMesh(makeUvSphere(1.0, 192, 96));
    r.setSettings(s);
    REQUIRE(r.render(kAlignSize, kAlignSize));
    return r.readPixels();
}

ShadingSettings fieldSettings(const AlignmentField& f) {
    ShadingSettings s = testSettings(0.005);  // 5 mm per unit: the visible cap is about 8 mm across
    s.field = std::make_shared<AlignmentField>(f);
    return s;
}

std::vector<std::pair<std::string, AlignmentField>> everyKind() {
    std::vector<std::pair<std::string, AlignmentField>> v;
    AlignmentField f;
    f.kind = FieldKind::Uniform;
    f.angleDeg = 50.0;
    v.emplace_back("uniform", f);
    f = {};
    f.kind = FieldKind::WorldAxis;
    f.direction = {1, 1, 0};
    v.emplace_back("axis", f);
    f = {};
    f.kind = FieldKind::Body;
    v.emplace_back("body", f);
    f = {};
    f.kind = FieldKind::Radial;
    f.centre = {0.2, 0.1, 0.97};
    v.emplace_back("radial", f);
    f.kind = FieldKind::Concentric;
    v.emplace_back("concentric", f);
    f.kind = FieldKind::Swirl;
    f.angleDeg = 30.0;
    f.twistDegPerMm = 20.0;
    v.emplace_back("swirl", f);
    f = {};
    f.kind = FieldKind::Stripes;
    f.angleDeg = 45.0;
    f.angle2Deg = -45.0;
    f.periodMm = 1.5;
    f.transitionMm = 0.3;
    v.emplace_back("stripes", f);
    f = {};
    f.kind = FieldKind::Swipe;
    f.path = {{-1.0, -0.6, 0.9}, {-0.2, 0.1, 1.0}, {0.4, 0.2, 0.95}, {1.0, 0.8, 0.6}};
    f.widthMm = 0.8;
    v.emplace_back("swipe", f);
    f = {};
    f.kind = FieldKind::AngleMap;
    Image deg(9, 7, 1);
    for (int y = 0; y < 7; ++y)
        for (int x = 0; x < 9; ++x) deg.at(x, y, 0) = static_cast<float>(40.0 * x + 75.0 * y);
    f.directions = std::make_shared<Image>(decodeAngleMap(deg, 1.0, "test"));
    f.sizeMm = {6.0, 5.0};
    f.originMm = {1.0, -2.0};
    v.emplace_back("angle-map", f);
    return v;
}

}  // namespace

TEST_CASE("GL and CPU renders agree for every alignment field kind", "[gpu][alignment]") {
    const Coating coating = analyticCoating();
    const CpuShadingData data(coating, referenceTable(coating.grid));
    AlignmentField plain;
    const Image uniform0 = renderField(coating, fieldSettings(plain));
    auto kinds = everyKind();
    // The swipe: the GL renderer bakes it for its sphere mesh; the CPU reference once exact, once
    // with the same bake (bakeSwipeField), so both paths of evaluateField are compared with GL.
    for (const auto& [name, f] : everyKind())
        if (f.kind == FieldKind::Swipe)
            kinds.emplace_back("swipe, CPU baked", bakeSwipeField(f, makeUvSphere(1.0, 192, 96), 0.005));
    for (const auto& [name, f] : kinds) {
        const ShadingSettings s = fieldSettings(f);
        const Image glImg = renderField(coating, s);
        std::vector<unsigned char> coverage;
        const Image cpu = renderSphereCpu(data, s, kAlignSize, kAlignSize, &coverage);
        const auto mask = interior(coverage, kAlignSize, kAlignSize);
        const double d = meanRelativeDifference(glImg, cpu, &mask);
        const double change = meanRelativeDifference(glImg, uniform0, &mask);
        WARN("field " << name << ": GL vs CPU " << d << ", against the plain uv tangent " << change);
        CHECK(imageSum(cpu) > 1.0);
        CHECK(d < 0.01);       // the GL/CPU tolerance of the plain renderer
        CHECK(change > 0.02);  // the field does change the image
    }
}

TEST_CASE("A uniform field renders exactly like --alignment", "[gpu][alignment]") {
    const Coating coating = analyticCoating();
    ShadingSettings legacy = testSettings(0.005);
    legacy.alignmentDeg = 35.0;
    const Image a = renderField(coating, legacy);
    AlignmentField f;
    f.kind = FieldKind::Uniform;
    f.angleDeg = 25.0;
    f.rotationDeg = 10.0;
    const Image b = renderField(coating, fieldSettings(f));
    CHECK(meanRelativeDifference(b, a) < 1e-6);
    // The default (no field) keeps the legacy path itself: the same pixels as before.
    legacy.alignmentDeg = 0.0;
    CHECK(meanRelativeDifference(renderField(coating, fieldSettings(AlignmentField{})), renderField(coating, legacy)) <
          1e-6);
}

TEST_CASE("Radial turned by 90 degrees renders as concentric in GL", "[gpu][alignment]") {
    const Coating coating = analyticCoating();
    AlignmentField radial;
    radial.kind = FieldKind::Radial;
    radial.centre = {0.2, 0.1, 0.97};
    AlignmentField concentric = radial;
    concentric.kind = FieldKind::Concentric;
    const Image c = renderField(coating, fieldSettings(concentric));
    const Image r0 = renderField(coating, fieldSettings(radial));
    radial.rotationDeg = 90.0;
    const Image r90 = renderField(coating, fieldSettings(radial));
    const double same = meanRelativeDifference(r90, c), other = meanRelativeDifference(r0, c);
    INFO("radial+90 vs concentric " << same << ", radial vs concentric " << other);
    CHECK(same < 1e-4);
    CHECK(other > 0.02);
}

TEST_CASE("An angle map and the equivalent direction map render the same in GL", "[gpu][alignment]") {
    const Coating coating = analyticCoating();
    TempDir dir("alignr");
    Image deg(16, 12, 1), vec(16, 12, 3, 0.0f);
    for (int y = 0; y < 12; ++y)
        for (int x = 0; x < 16; ++x) {
            const double a = 23.0 * x + 31.0 * y + 10.0 * std::sin(x * y);
            deg.at(x, y, 0) = static_cast<float>(a);
            vec.at(x, y, 0) = static_cast<float>(std::cos(degToRad(a)));
            vec.at(x, y, 1) = static_cast<float>(std::sin(degToRad(a)));
        }
    writeExr(dir / "angles.exr", deg, PixelStorage::Float);
    writeExr(dir / "dirs.exr", vec, PixelStorage::Float);
    std::ofstream(dir / "a.json") << R"({"kind": "angle-map", "image": "angles.exr", "sizeMm": [8, 6]})";
    std::ofstream(dir / "d.json") << R"({"kind": "direction-map", "image": "dirs.exr", "sizeMm": [8, 6]})";
    const Image a = renderField(coating, fieldSettings(loadAlignmentField(dir / "a.json")));
    const Image d = renderField(coating, fieldSettings(loadAlignmentField(dir / "d.json")));
    const Image plain = renderField(coating, fieldSettings(AlignmentField{}));
    const double same = meanRelativeDifference(d, a), change = meanRelativeDifference(a, plain);
    INFO("angle vs direction map " << same << ", map vs plain " << change);
    CHECK(same < 1e-4);
    CHECK(change > 0.02);
}

namespace {

// A coating whose full set encodes φh itself: (R, G, B) = (0.5 + 0.4 cos φh, 0.5 + 0.4 sin φh, 0.5)
// on a 15° φh grid, flat tiles. A GL render of it reads back the lookup's φh at every pixel, so
// the frame the field gave there can be compared with the field's definition.
Coating phiCoating() {
    Coating c = analyticCoating(8, 1.0, 2, AngularGrid::uniformDeg(18, 5.0, 5, 15.0, 24, 15.0, 90.0));
    const AngularGrid& g = c.grid;
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < g.nTheta_d(); ++id)
            for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip) {
                Image& img = c.full->images[g.fullIndex(ih, id, ip)];
                for (int y = 0; y < img.height(); ++y)
                    for (int x = 0; x < img.width(); ++x) {
                        img.at(x, y, 0) = static_cast<float>(0.5 + 0.4 * std::cos(g.phi_h[ip]));
                        img.at(x, y, 1) = static_cast<float>(0.5 + 0.4 * std::sin(g.phi_h[ip]));
                        img.at(x, y, 2) = 0.5f;
                    }
            }
    return c;
}

// A flat 2 × 2 quad in z = 0 facing +z, tangent +x, uv = (x, y) + 1 in scene units.
Mesh flatQuad() {
    Mesh m;
    m.name = "quad";
    const int n = 16;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const float x = -1.0f + 2.0f * i / n, y = -1.0f + 2.0f * j / n;
            m.positions.push_back({x, y, 0.0f});
            m.normals.push_back({0.0f, 0.0f, 1.0f});
            m.uvs.push_back({x + 1.0f, y + 1.0f});
            m.tangents.push_back({1.0f, 0.0f, 0.0f, 1.0f});
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const std::uint32_t a = j * (n + 1) + i, b = a + 1, c = a + (n + 1), d = c + 1;
            m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
        }
    return m;
}

}  // namespace

TEST_CASE("GL readback: each field's direction matches its definition at sample points", "[gpu][alignment]") {
    const Coating coating = phiCoating();
    const Mesh quad = flatQuad();
    ShadingSettings base;
    base.camera.eye = {0.0, 0.0, 3.0};
    base.camera.target = {0.0, 0.0, 0.0};
    base.camera.fovYDeg = 30.0;
    base.light.position = {0.9, 1.4, 2.2};
    base.light.intensity = 10.0;
    base.metresPerUnit = 0.01;  // 10 mm per unit
    const int W = 96, H = 96;
    CoatingRenderer& r = gl().renderer;
    r.setCoating(coating);
    r.setMode(RenderMode::Reference);
    r.setMesh(quad);

    const glm::dvec3 n(0, 0, 1), c0(0.15, -0.1, 0.0);
    struct Case {
        std::string name;
        AlignmentField field;
        std::function<glm::dvec3(const glm::dvec3&)> t;  // the definition: the tangent at p (unit)
    };
    std::vector<Case> cases;
    AlignmentField f;
    f.kind = FieldKind::Uniform;
    f.angleDeg = 35.0;
    cases.push_back({"uniform 35°", f, [](const glm::dvec3&) {
                         return glm::dvec3(std::cos(degToRad(35.0)), std::sin(degToRad(35.0)), 0.0);
                     }});
    f = {};
    f.kind = FieldKind::Radial;
    f.centre = c0;
    cases.push_back({"radial", f, [&](const glm::dvec3& p) { return glm::normalize(p - c0); }});
    f.kind = FieldKind::Concentric;
    cases.push_back({"concentric", f, [&](const glm::dvec3& p) { return glm::cross(n, glm::normalize(p - c0)); }});
    f.kind = FieldKind::Radial;
    f.rotationDeg = 60.0;
    cases.push_back({"radial + 60°", f, [&](const glm::dvec3& p) {
                         const glm::dvec3 r0 = glm::normalize(p - c0);
                         return std::cos(degToRad(60.0)) * r0 + std::sin(degToRad(60.0)) * glm::cross(n, r0);
                     }});
    f = {};
    f.kind = FieldKind::Swirl;
    f.centre = c0;
    f.angleDeg = 20.0;
    f.twistDegPerMm = 3.0;
    cases.push_back({"swirl", f, [&](const glm::dvec3& p) {
                         const glm::dvec3 r0 = glm::normalize(p - c0);
                         const double a = degToRad(20.0 + 3.0 * glm::length(p - c0) * 10.0);
                         return std::cos(a) * r0 + std::sin(a) * glm::cross(n, r0);
                     }});
    f = {};
    f.kind = FieldKind::Stripes;
    f.direction = {1, 1, 0};
    f.across = {0, 1, 0};
    f.angleDeg = 50.0;
    f.angle2Deg = -20.0;
    f.periodMm = 4.0;
    f.transitionMm = 0.0;
    cases.push_back({"stripes", f, [&](const glm::dvec3& p) {
                         const double s = std::floor(p.y * 10.0 / 4.0);
                         const double a = degToRad(std::fmod(std::fabs(s), 2.0) == 0.0 ? 50.0 : -20.0);
                         const glm::dvec3 d = glm::normalize(glm::dvec3(1, 1, 0));
                         return std::cos(a) * d + std::sin(a) * glm::cross(n, d);
                     }});
    f = {};
    f.kind = FieldKind::Swipe;
    f.path = {{-0.8, -0.5, 0.0}, {-0.2, 0.3, 0.0}, {0.4, 0.1, 0.0}, {0.85, 0.6, 0.0}};
    f.widthMm = 3.0;
    const AlignmentField swipe = f;
    // docs/alignment-fields.md: Σ wᵢ sᵢ, wᵢ = (σ² / (σ² + dᵢ²))², σ = widthMm (0.3 units here).
    cases.push_back({"swipe (baked by the renderer)", f, [swipe](const glm::dvec3& p) {
                         const double s2 = 0.3 * 0.3;
                         glm::dvec3 sum(0.0);
                         for (std::size_t i = 0; i + 1 < swipe.path.size(); ++i) {
                             const glm::dvec3 a = swipe.path[i], d = swipe.path[i + 1] - a;
                             const double t = std::clamp(glm::dot(p - a, d) / glm::dot(d, d), 0.0, 1.0);
                             const glm::dvec3 q = a + t * d - p;
                             const double w = s2 / (s2 + glm::dot(q, q));
                             sum += w * w * glm::normalize(d);
                         }
                         return glm::normalize(glm::dvec3(sum.x, sum.y, 0.0));
                     }});
    f = {};
    f.kind = FieldKind::AngleMap;
    Image deg(2, 1, 1);
    deg.at(0, 0, 0) = 80.0f;  // constant across a texel pair half way: sample at texel centres only
    deg.at(1, 0, 0) = 80.0f;
    f.directions = std::make_shared<Image>(decodeAngleMap(deg, 1.0, "test"));
    cases.push_back({"angle map 80°", f, [](const glm::dvec3&) {
                         return glm::dvec3(std::cos(degToRad(80.0)), std::sin(degToRad(80.0)), 0.0);
                     }});

    for (const Case& k : cases) {
        ShadingSettings s = base;
        s.field = std::make_shared<AlignmentField>(k.field);
        r.setSettings(s);
        REQUIRE(r.render(W, H));
        const Image img = r.readPixels();
        const double ty = std::tan(degToRad(base.camera.fovYDeg) * 0.5);
        int checked = 0;
        double worst = 0.0;
        for (int py = 6; py < H - 6; py += 6)
            for (int px = 6; px < W - 6; px += 6) {
                // The pixel centre's ray onto z = 0.
                const glm::dvec3 d = glm::normalize(
                    glm::dvec3((2.0 * (px + 0.5) / W - 1.0) * ty, (1.0 - 2.0 * (py + 0.5) / H) * ty, -1.0));
                const glm::dvec3 p = base.camera.eye + d * (-base.camera.eye.z / d.z);
                if (std::fabs(p.x) > 0.95 || std::fabs(p.y) > 0.95) continue;
                if (glm::length(p - c0) < 0.05) continue;  // the undefined centre
                if (k.name == "stripes" && std::fabs(std::remainder(p.y * 10.0, 4.0)) < 0.3) continue;  // boundaries
                const glm::dvec3 wi = glm::normalize(base.light.position - p), wo = glm::normalize(base.camera.eye - p);
                const glm::dvec3 h = glm::normalize(wi + wo);
                if (std::hypot(h.x, h.y) < 0.05) continue;  // φh ill-defined near θh = 0
                const glm::dvec3 t = k.t(p), b = glm::cross(n, t);
                const double want = std::atan2(glm::dot(h, b), glm::dot(h, t));
                const double bl = img.at(px, py, 2);
                if (!(bl > 1e-6)) continue;
                const double got = std::atan2((img.at(px, py, 1) / bl - 1.0), (img.at(px, py, 0) / bl - 1.0));
                worst = std::max(worst, std::fabs(radToDeg(std::remainder(got - want, 2.0 * kPi))));
                ++checked;
            }
        INFO(k.name << ": " << checked << " sample points, largest |φh(GL) − φh(definition)| " << worst << "°");
        WARN(k.name << ": " << checked << " points, worst " << worst << " deg");
        CHECK(checked > 100);
        // The 15° φh grid's linear interpolation of (cos, sin) bends the angle by up to about
        // 0.3°, half floats add about 0.1°; a wrong direction is off by tens of degrees.
        CHECK(worst < 1.0);
    }
}
