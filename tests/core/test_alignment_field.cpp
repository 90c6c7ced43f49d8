// Alignment fields (alignment_field.h): each kind against its definition at sample points, the
// global rotation, the image maps, continuity, and the alignment.json codec and its errors.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <tuple>
#include <fstream>
#include <memory>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "anicoat/core/shading/alignment_field.h"
#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/image_io.h"
#include "support/temp_dir.h"

using namespace anicoat;

namespace {

// Points on the unit sphere's front half with their normals and a uv tangent (∂P/∂φ).
struct Point {
    glm::dvec3 p, n, t;
    glm::dvec2 uv;
};
std::vector<Point> spherePoints() {
    std::vector<Point> pts;
    for (double th : {0.9, 1.3, 1.6, 2.0})
        for (double ph : {-1.9, -1.5, -1.2, -0.8}) {
            const glm::dvec3 n(std::sin(th) * std::cos(ph), std::cos(th), -std::sin(th) * std::sin(ph));
            const glm::dvec3 t(-std::sin(ph), 0.0, -std::cos(ph));
            pts.push_back({n, n, t, {ph + 2.0 * kPi, th}});
        }
    return pts;
}

ShadingSettings withField(const AlignmentField& f, double metresPerUnit = 0.005) {
    ShadingSettings s;
    s.metresPerUnit = metresPerUnit;
    s.field = std::make_shared<AlignmentField>(f);
    return s;
}

glm::dvec3 projectUnit(const glm::dvec3& v, const glm::dvec3& n) { return glm::normalize(v - n * glm::dot(n, v)); }

// v rotated by angle about n (v in the tangent plane).
glm::dvec3 rotateAbout(const glm::dvec3& v, const glm::dvec3& n, double angle) {
    return std::cos(angle) * v + std::sin(angle) * glm::cross(n, v);
}

void requireDir(const glm::dvec3& got, const glm::dvec3& want, double tol = 1e-9) {
    INFO("got (" << got.x << ", " << got.y << ", " << got.z << "), want (" << want.x << ", " << want.y << ", " << want.z
                 << ")");
    REQUIRE(glm::length(got - want) < tol);
}

}  // namespace

TEST_CASE("Each alignment field kind follows its definition at sample points", "[alignment]") {
    const glm::dvec3 centre(0.1, -0.2, 1.0);
    for (const Point& q : spherePoints()) {
        AlignmentField f;
        SECTION("uniform equals today's alignment angle") {
            f.kind = FieldKind::Uniform;
            f.angleDeg = 25.0;
            f.rotationDeg = 10.0;
            ShadingSettings legacy;
            legacy.alignmentDeg = 35.0;
            ShadingSettings s = withField(f);
            const ShadingFrame a = alignmentFrame(q.p, q.n, q.t, q.uv, s), b = shadingFrame(q.n, q.t, legacy);
            requireDir(a.t, b.t);
            requireDir(a.b, b.b);
        }
        SECTION("world axis equals today's --axis") {
            f.kind = FieldKind::WorldAxis;
            f.direction = {1.0, 1.0, 0.0};
            ShadingSettings legacy;
            legacy.axis = AnisotropyAxis::WorldDirection;
            legacy.axisDirection = f.direction;
            requireDir(alignmentFrame(q.p, q.n, q.t, q.uv, withField(f)).t, shadingFrame(q.n, q.t, legacy).t);
        }
        SECTION("body: the length axis projected") {
            f.kind = FieldKind::Body;
            f.bodyAxis = bodyLengthAxis({4.4, 1.45, 1.8});
            REQUIRE(f.bodyAxis == glm::dvec3(1, 0, 0));
            requireDir(alignmentFrame(q.p, q.n, q.t, q.uv, withField(f)).t, projectUnit({1, 0, 0}, q.n));
        }
        SECTION("radial: away from the centre") {
            f.kind = FieldKind::Radial;
            f.centre = centre;
            requireDir(alignmentFrame(q.p, q.n, q.t, q.uv, withField(f)).t, projectUnit(q.p - centre, q.n));
        }
        SECTION("concentric: around the centre") {
            f.kind = FieldKind::Concentric;
            f.centre = centre;
            requireDir(alignmentFrame(q.p, q.n, q.t, q.uv, withField(f)).t,
                       glm::cross(q.n, projectUnit(q.p - centre, q.n)));
        }
        SECTION("swirl: radial turned by angle + twist x radius") {
            f.kind = FieldKind::Swirl;
            f.centre = centre;
            f.angleDeg = 30.0;
            f.twistDegPerMm = 4.0;
            const double rMm = glm::length(q.p - centre) * 5.0;
            requireDir(alignmentFrame(q.p, q.n, q.t, q.uv, withField(f)).t,
                       rotateAbout(projectUnit(q.p - centre, q.n), q.n, degToRad(30.0 + 4.0 * rMm)));
        }
        SECTION("stripes: alternate between two angles from their direction") {
            f.kind = FieldKind::Stripes;
            f.direction = {1, 0, 0};
            f.across = {0, 1, 0};
            f.angleDeg = 40.0;
            f.angle2Deg = -40.0;
            f.periodMm = 2.0;
            f.transitionMm = 0.0;
            const double stripe = std::floor(q.p.y * 5.0 / 2.0);
            const double a = std::fmod(std::fabs(stripe), 2.0) == 0.0 ? 40.0 : -40.0;
            requireDir(alignmentFrame(q.p, q.n, q.t, q.uv, withField(f)).t,
                       rotateAbout(projectUnit({1, 0, 0}, q.n), q.n, degToRad(a)));
        }
        SECTION("swipe: a straight path's direction") {
            f.kind = FieldKind::Swipe;
            f.path = {{-2.0, 0.5, 1.0}, {0.0, 0.5, 1.0}, {2.0, 0.5, 1.0}};
            requireDir(alignmentFrame(q.p, q.n, q.t, q.uv, withField(f)).t, projectUnit({1, 0, 0}, q.n));
        }
        SECTION("angle map: the angle of the texel from the uv tangent") {
            f.kind = FieldKind::AngleMap;
            Image deg(4, 2, 1);
            for (int y = 0; y < 2; ++y)
                for (int x = 0; x < 4; ++x) deg.at(x, y, 0) = 70.0f;
            f.directions = std::make_shared<Image>(decodeAngleMap(deg, 1.0, "t"));
            ShadingSettings legacy;
            legacy.alignmentDeg = 70.0;
            // The map holds float (cos, sin).
            requireDir(alignmentFrame(q.p, q.n, q.t, q.uv, withField(f)).t, shadingFrame(q.n, q.t, legacy).t, 1e-7);
        }
    }
}

TEST_CASE("Swipe directions follow a bent path near each of its segments", "[alignment]") {
    AlignmentField f;
    f.kind = FieldKind::Swipe;
    f.path = {{-1, 0, 0}, {0, 0, 0}, {0, 1, 0}};  // along +x, then along +y
    f.widthMm = 0.1;
    const glm::dvec3 n(0, 0, 1), t(1, 0, 0);
    const ShadingSettings s = withField(f, 0.001);  // 1 mm per unit
    CHECK(alignmentFrame({-0.6, 0.05, 0}, n, t, {}, s).t.x > 0.999);
    CHECK(alignmentFrame({0.05, 0.6, 0}, n, t, {}, s).t.y > 0.999);
    // Half way round the corner: both segments equally near, the bisector.
    const glm::dvec3 mid = alignmentFrame({0.3, -0.3, 0}, n, t, {}, s).t;
    CHECK(mid.x == Approx(mid.y).margin(1e-9));
}

TEST_CASE("Radial and concentric fields turn with the global rotation", "[alignment]") {
    AlignmentField radial;
    radial.kind = FieldKind::Radial;
    radial.centre = {0.2, 0.1, 0.9};
    AlignmentField concentric = radial;
    concentric.kind = FieldKind::Concentric;
    for (const Point& q : spherePoints()) {
        for (double rot : {0.0, 33.0, 90.0, 200.0}) {
            radial.rotationDeg = rot;
            const glm::dvec3 r = alignmentFrame(q.p, q.n, q.t, q.uv, withField(radial)).t;
            requireDir(r, rotateAbout(projectUnit(q.p - radial.centre, q.n), q.n, degToRad(rot)));
        }
        // Radial + 90° is concentric; concentric − 90° is radial; the sweep's alignmentDeg adds.
        radial.rotationDeg = 90.0;
        concentric.rotationDeg = 0.0;
        requireDir(alignmentFrame(q.p, q.n, q.t, q.uv, withField(radial)).t,
                   alignmentFrame(q.p, q.n, q.t, q.uv, withField(concentric)).t);
        concentric.rotationDeg = -90.0;
        radial.rotationDeg = 0.0;
        requireDir(alignmentFrame(q.p, q.n, q.t, q.uv, withField(concentric)).t,
                   alignmentFrame(q.p, q.n, q.t, q.uv, withField(radial)).t);
        ShadingSettings swept = withField(radial);
        swept.alignmentDeg = 90.0;
        concentric.rotationDeg = 0.0;
        requireDir(alignmentFrame(q.p, q.n, q.t, q.uv, swept).t,
                   alignmentFrame(q.p, q.n, q.t, q.uv, withField(concentric)).t);
    }
}

TEST_CASE("Undefined points take the uv tangent; stripes turn continuously", "[alignment]") {
    const glm::dvec3 n(0, 0, 1), t(0, 1, 0);
    AlignmentField f;
    f.kind = FieldKind::Radial;
    f.centre = {0, 0, 0};
    CHECK(glm::length(alignmentFrame({0, 0, 0}, n, t, {}, withField(f)).t - t) < 1e-12);
    CHECK(glm::length(alignmentFrame({0, 0, 0.3}, n, t, {}, withField(f)).t - t) < 1e-12);  // on the normal
    CHECK(glm::length(alignmentFrame({1e-3, 0, 0}, n, t, {}, withField(f)).t - glm::dvec3(1, 0, 0)) < 1e-12);
    f.kind = FieldKind::Stripes;
    f.direction = {1, 0, 0};
    f.across = {0, 1, 0};
    f.angleDeg = 45.0;
    f.angle2Deg = -45.0;
    f.periodMm = 2.0;
    f.transitionMm = 0.5;
    const ShadingSettings s = withField(f, 0.001);
    // Walk across two stripes in 1 µm steps: no step turns the direction by more than 0.1°.
    double worst = 0.0;
    glm::dvec3 prev = alignmentFrame({0, -0.5, 0}, n, t, {}, s).t;
    for (int i = 1; i <= 5000; ++i) {
        const glm::dvec3 cur = alignmentFrame({0, -0.5 + i * 1e-3, 0}, n, t, {}, s).t;
        worst = std::max(worst, std::acos(std::clamp(glm::dot(prev, cur), -1.0, 1.0)));
        prev = cur;
    }
    // A jump would turn by 90°; the smoothstep's steepest slope is 1.5 × 90° / 0.5 mm = 0.27° per µm.
    INFO("largest turn per micrometre: " << radToDeg(worst) << " deg");
    CHECK(radToDeg(worst) < 0.271);
    CHECK(radToDeg(worst) > 0.2);
    // Inside the stripes the two angles hold.
    CHECK(alignmentFrame({0, 1.0, 0}, n, t, {}, s).t.y == Approx(std::sin(degToRad(45.0))).margin(1e-9));
    CHECK(alignmentFrame({0, 3.0, 0}, n, t, {}, s).t.y == Approx(std::sin(degToRad(-45.0))).margin(1e-9));
}

TEST_CASE("Angle maps interpolate directions and wrap like GL_REPEAT", "[alignment]") {
    // 2 × 1: 350° and 10°: the midpoint must be 0°, not 180°.
    Image deg(2, 1, 1);
    deg.at(0, 0, 0) = 350.0f;
    deg.at(1, 0, 0) = 10.0f;
    AlignmentField f;
    f.kind = FieldKind::AngleMap;
    f.directions = std::make_shared<Image>(decodeAngleMap(deg, 1.0, "t"));
    f.sizeMm = {2.0, 1.0};
    // Texel centres at u = 0.5 and 1.5 mm; u = 1.0 is half way; u = 0 (and 2) half way across the wrap.
    for (double u : {1.0, 0.0, 2.0, -2.0}) {
        const glm::dvec2 c = sampleDirections(f, {u, 0.5});
        INFO("u " << u);
        CHECK(std::atan2(c.y, c.x) == Approx(0.0).margin(1e-6));
    }
    const glm::dvec2 c = sampleDirections(f, {0.75, 0.5});  // quarter way from 350° to 10°
    CHECK(radToDeg(std::atan2(c.y, c.x)) == Approx(-5.0).margin(0.05));
}

TEST_CASE("An angle map and the equivalent direction map give the same frames", "[alignment]") {
    anicoat::test::TempDir dir("align");
    Image deg(7, 5, 1), vec(7, 5, 3, 0.0f);
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 7; ++x) {
            const double a = 37.0 * x + 61.0 * y;
            deg.at(x, y, 0) = static_cast<float>(a);
            vec.at(x, y, 0) = static_cast<float>(2.0 * std::cos(degToRad(a)));  // length does not matter
            vec.at(x, y, 1) = static_cast<float>(2.0 * std::sin(degToRad(a)));
        }
    writeExr(dir / "angles.exr", deg, PixelStorage::Float);
    writeExr(dir / "dirs.exr", vec, PixelStorage::Float);
    std::ofstream(dir / "a.json") << R"({"kind": "angle-map", "image": "angles.exr", "sizeMm": [7, 5]})";
    std::ofstream(dir / "d.json") << R"({"kind": "direction-map", "image": "dirs.exr", "sizeMm": [7, 5]})";
    const AlignmentField a = loadAlignmentField(dir / "a.json"), d = loadAlignmentField(dir / "d.json");
    for (const Point& q : spherePoints()) {
        const glm::dvec3 ta = alignmentFrame(q.p, q.n, q.t, q.uv, withField(a)).t;
        const glm::dvec3 td = alignmentFrame(q.p, q.n, q.t, q.uv, withField(d)).t;
        CHECK(glm::length(ta - td) < 1e-5);  // float storage of cos/sin
    }
}

TEST_CASE("alignment.json round-trips every kind", "[alignment]") {
    anicoat::test::TempDir dir("align");
    for (const char* kind : {"uniform", "axis", "body", "radial", "concentric", "stripes", "swirl", "swipe"}) {
        AlignmentField f;
        f.kind = parseFieldKind(kind);
        f.rotationDeg = 12.5;
        f.angleDeg = 20.0;
        f.angle2Deg = -30.0;
        f.centre = {0.1, 0.2, 0.3};
        f.direction = {0, 0, 1};
        f.across = {1, 0, 0};
        f.periodMm = 3.0;
        f.transitionMm = 0.25;
        f.twistDegPerMm = 2.0;
        f.path = {{0, 0, 0}, {1, 0, 0}};
        f.widthMm = 4.0;
        saveAlignmentField(dir / "f.json", f);
        const AlignmentField g = loadAlignmentField(dir / "f.json");
        INFO(kind);
        CHECK(g.kind == f.kind);
        CHECK(g.rotationDeg == f.rotationDeg);
        // The frame at a point is the same (only the kind's own keys are written).
        const glm::dvec3 p(0.3, 0.4, 0.866), n = glm::normalize(p), t(1, 0, 0);
        CHECK(glm::length(alignmentFrame(p, n, t, {1, 1}, withField(f)).t -
                          alignmentFrame(p, n, t, {1, 1}, withField(g)).t) < 1e-12);
    }
}

TEST_CASE("Bad alignment.json gives one error naming the field", "[alignment]") {
    anicoat::test::TempDir dir("align");
    Image two(2, 2, 1, 0.5f);
    writeExr(dir / "one.exr", two, PixelStorage::Float);
    std::ofstream(dir / "bad.png") << "not a png";
    const std::string deep = std::string(40, '[') + std::string(40, ']');
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"{", "not valid JSON"},
        {"[]", "top level"},
        {R"({"centre": [0, 0, 0]})", "kind: missing"},
        {R"({"kind": "spiral"})", "kind: alignment field kind 'spiral' is not one of uniform, axis"},
        {R"({"kind": "radial", "centre": [0, 0]})", "centre: needs 3 numbers"},
        {R"({"kind": "radial", "centre": [0, "a", 0]})", "centre: needs 3 numbers"},
        {R"({"kind": "radial", "centr": [0, 0, 0]})", "centr: unknown key"},
        {R"({"kind": "stripes", "periodMm": 0})", "periodMm must be > 0"},
        {R"({"kind": "stripes", "periodMm": "2"})", "periodMm: must be a number"},
        {R"({"kind": "swipe", "path": [[0, 0, 0]]})", "path: needs 2 to 16 points"},
        {R"({"kind": "axis", "direction": [0, 0, 0]})", "direction must be a finite non-zero vector"},
        {R"({"kind": "angle-map"})", "image: missing"},
        {R"({"kind": "angle-map", "image": "nope.exr"})", "image: "},
        {R"({"kind": "angle-map", "image": "bad.png"})", "image: "},
        {R"({"kind": "direction-map", "image": "one.exr"})", "a direction map needs two channels"},
        {R"({"kind": "uniform", "version": 2})", "version: must be 1"},
        {R"({"kind": "uniform", "x": )" + deep + "}", "nested deeper than 16 levels"},
    };
    for (const auto& [text, expect] : cases) {
        std::ofstream(dir / "f.json", std::ios::trunc) << text;
        INFO(text);
        try {
            loadAlignmentField(dir / "f.json");
            FAIL("accepted");
        } catch (const Error& e) {
            const std::string msg = e.what();
            INFO(msg);
            CHECK(msg.find("f.json") != std::string::npos);
            CHECK(msg.find(expect) != std::string::npos);
            CHECK(msg.find('\n') == std::string::npos);
        }
    }
    CHECK_THROWS_AS(loadAlignmentField(dir / "missing.json"), IoError);
}

namespace {

struct BakeError {
    double worstDeg = 0.0, meanDeg = 0.0;
    std::size_t points = 0, fromMap = 0;
};

// The baked against the exact swipe at points inside the mesh's coating triangles, interpolated as
// the rasterizer does (affine position, normal, tangent and uv): the angle between the two frames'
// tangents, in degrees. Every `stride`-th triangle, three points each.
BakeError bakeError(const AlignmentField& exact, const Mesh& mesh, double metresPerUnit, std::size_t stride,
                    SwipeBakeSummary* summary = nullptr) {
    const AlignmentField baked = bakeSwipeField(exact, mesh, metresPerUnit, {}, summary);
    REQUIRE(baked.directions);
    const ShadingSettings se = withField(exact, metresPerUnit), sb = withField(baked, metresPerUnit);
    const double bary[3][3] = {{1.0 / 3, 1.0 / 3, 1.0 / 3}, {0.7, 0.2, 0.1}, {0.05, 0.15, 0.8}};
    BakeError r;
    std::vector<std::uint32_t> tris;
    for (const MeshPart& part : mesh.parts)
        if (part.material == MeshPart::kCoatingMaterial)
            tris.insert(tris.end(), mesh.indices.begin() + part.firstIndex,
                        mesh.indices.begin() + part.firstIndex + part.indexCount);
    if (mesh.parts.empty()) tris = mesh.indices;
    for (std::size_t t = 0; t + 2 < tris.size(); t += 3 * stride)
        for (const auto& b : bary) {
            glm::dvec3 p(0.0), n(0.0), tu(0.0);
            glm::dvec2 uv(0.0);
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t i = tris[t + k];
                p += b[k] * glm::dvec3(mesh.positions[i]);
                n += b[k] * glm::dvec3(mesh.normals[i]);
                tu += b[k] * glm::dvec3(glm::vec3(mesh.tangents[i]));
                uv += b[k] * glm::dvec2(mesh.uvs[i]);
            }
            const glm::dvec2 uvScene = uv * mesh.uvScale;
            const ShadingFrame fe = alignmentFrame(p, n, tu, uvScene, se), fb = alignmentFrame(p, n, tu, uvScene, sb);
            const double e = radToDeg(std::acos(std::clamp(glm::dot(fe.t, fb.t), -1.0, 1.0)));
            const glm::dvec2 c = sampleDirections(baked, uvScene * metresPerUnit * 1e3);
            r.fromMap += glm::dot(c, c) >= kSwipeBakeTrust2;
            r.worstDeg = std::max(r.worstDeg, e);
            r.meanDeg += e;
            ++r.points;
        }
    r.meanDeg /= std::max<std::size_t>(r.points, 1);
    return r;
}

}  // namespace

TEST_CASE("A baked swipe follows the exact swipe at sample points of the mesh", "[alignment]") {
    // The sphere of the GL tests (5 mm per unit, a 4-point path 0.8 mm wide) and of the benchmark
    // (1 cm per unit, 16 points, 2 mm wide): uvs are one chart but for the seam and the poles.
    const Mesh sphere = makeUvSphere(1.0, 192, 96);
    AlignmentField a;
    a.kind = FieldKind::Swipe;
    a.path = {{-1.0, -0.6, 0.9}, {-0.2, 0.1, 1.0}, {0.4, 0.2, 0.95}, {1.0, 0.8, 0.6}};
    a.widthMm = 0.8;
    AlignmentField b;
    b.kind = FieldKind::Swipe;
    for (int i = 0; i < 16; ++i) b.path.push_back({-1.0 + i / 7.5, 0.4 * std::sin(i * 0.7), 0.9});
    b.widthMm = 2.0;
    for (const auto& [name, f, mpu] :
         {std::tuple{"sphere, 4 points", a, 0.005}, std::tuple{"sphere, 16 points", b, 0.01}}) {
        SwipeBakeSummary s;
        const BakeError e = bakeError(f, sphere, mpu, 1, &s);
        WARN(name << ": map " << s.width << "x" << s.height << ", texel " << s.texelMm << " mm, " << s.texelsExact
                  << " of " << s.texelsWritten << " texels exact, bake " << s.ms << " ms; " << e.points << " points, "
                  << e.fromMap << " from the map, worst " << e.worstDeg << " deg, mean " << e.meanDeg);
        CHECK(s.texelMm == Approx(f.widthMm / 8.0));
        CHECK(e.fromMap > e.points * 90 / 100);  // the map, not the loop, almost everywhere
        CHECK(e.worstDeg < 0.5);                 // docs/alignment-fields.md, "Baked swipe"
    }
    // The car: box-projected uvs, so opposite sides share uv; where their fields disagree the
    // texels stay zero and the exact sum is used, so the error stays as small.
    const Mesh car = makeCarBody();
    AlignmentField c;
    c.kind = FieldKind::Swipe;
    c.path = {{-1.8, 0.6, 0.92}, {-0.5, 0.75, 0.92}, {0.6, 0.7, 0.92}, {1.7, 0.55, 0.9}};
    c.widthMm = 60.0;
    SwipeBakeSummary s;
    const BakeError e = bakeError(c, car, 1.0, 7, &s);
    WARN("car: map " << s.width << "x" << s.height << ", texel " << s.texelMm << " mm, " << s.texelsExact << " of "
                     << s.texelsWritten << " texels exact, bake " << s.ms << " ms; " << e.points << " points, "
                     << e.fromMap << " from the map, worst " << e.worstDeg << " deg, mean " << e.meanDeg);
    CHECK(e.worstDeg < 0.5);
}

TEST_CASE("Swipe bake: bad input names what is wrong", "[alignment]") {
    AlignmentField f;
    f.kind = FieldKind::Radial;
    const Mesh sphere = makeUvSphere(1.0, 16, 8);
    CHECK_THROWS_WITH(bakeSwipeField(f, sphere, 0.01), Catch::Contains("not a swipe"));
    f.kind = FieldKind::Swipe;
    f.path = {{0, 0, 1}, {1, 0, 1}};
    f.widthMm = 2.0;
    CHECK_THROWS_WITH(bakeSwipeField(f, sphere, -1.0), Catch::Contains("metres per unit"));
    SwipeBakeOptions o;
    o.maxSize = 1;
    CHECK_THROWS_WITH(bakeSwipeField(f, sphere, 0.01, o), Catch::Contains("maxSize"));
    // The cap: a 2 mm wide swipe over a 63 cm uv range would need 1257 texels; 256 at most.
    o.maxSize = 256;
    SwipeBakeSummary s;
    const AlignmentField b = bakeSwipeField(f, sphere, 0.01, o, &s);
    CHECK(s.width <= 256);
    CHECK(s.height <= 256);
    CHECK(b.directions->width() == s.width);
    // The baked copy is still a swipe in alignment.json: the map is never written.
    CHECK(alignmentFieldToJson(b) == alignmentFieldToJson(f));
}
