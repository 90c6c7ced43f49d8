// Alignment fields in the GL renderer (shaders/common_alignment.glsl) against the CPU reference
// (alignment_field.h), whose directions the core tests check against each kind's definition.
#include <catch2/catch.hpp>

#include <fstream>
#include <memory>

#include "anicoat/core/alignment_field.h"
#include "anicoat/core/angles.h"
#include "anicoat/core/image_io.h"
#include "anicoat/core/mesh.h"
#include "common/temp_dir.h"
#include "render_fixture.h"
#include "test_coating.h"

using namespace anicoat;
using namespace anicoat::test;

namespace {

constexpr int kSize = 128;

Image renderField(const Coating& coating, const ShadingSettings& s) {
    CoatingRenderer& r = gl().renderer;
    r.setCoating(coating);
    r.setMode(RenderMode::Reference);
    r.setMesh(makeUvSphere(1.0, 192, 96));
    r.setSettings(s);
    REQUIRE(r.render(kSize, kSize));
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
    for (const auto& [name, f] : everyKind()) {
        const ShadingSettings s = fieldSettings(f);
        const Image glImg = renderField(coating, s);
        std::vector<unsigned char> coverage;
        const Image cpu = renderSphereCpu(data, s, kSize, kSize, &coverage);
        const auto mask = interior(coverage, kSize, kSize);
        const double d = meanRelativeDifference(glImg, cpu, &mask);
        const double change = meanRelativeDifference(glImg, uniform0, &mask);
        WARN("field " << name << ": GL vs CPU " << d << ", against the plain uv tangent " << change);
        CHECK(imageSum(cpu) > 1.0);
        CHECK(d < 0.01);        // the GL/CPU tolerance of the plain renderer
        CHECK(change > 0.02);   // the field does change the image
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
