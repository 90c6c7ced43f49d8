// The viewer's alignment panel: picking the field's centre on the object.
#include <catch2/catch.hpp>

#include <glm/geometric.hpp>

#include "alignment_panel.h"
#include "anicoat/core/geometry/mesh.h"
#include "anicoat/core/util/error.h"

using namespace anicoat;

TEST_CASE("pickSurface finds the nearest surface point under a pixel", "[viewer][alignment]") {
    const Mesh sphere = makeUvSphere(1.0, 96, 48);
    Camera c;
    c.eye = {0.0, 0.0, 4.0};
    c.target = {0.0, 0.0, 0.0};
    c.fovYDeg = 30.0;
    // The centre of a 200 × 100 view: the sphere's front pole (tessellation: within 1e-3).
    const auto front = pickSurface(sphere, c, 200, 100, 100.0, 50.0);
    REQUIRE(front);
    CHECK(glm::length(*front - glm::dvec3(0, 0, 1)) < 1e-3);
    // Off centre: on the sphere, on the near side, along the pixel's ray (right of and above the
    // centre for a pixel right of and above the middle).
    const auto p = pickSurface(sphere, c, 200, 100, 130.0, 30.0);
    REQUIRE(p);
    CHECK(glm::length(*p) == Approx(1.0).margin(2e-3));
    CHECK(p->z > 0.0);
    CHECK(p->x > 0.0);
    CHECK(p->y > 0.0);
    // A corner misses.
    CHECK_FALSE(pickSurface(sphere, c, 200, 100, 1.0, 1.0));
}

TEST_CASE("The alignment panel's script controls set the field as its widgets do", "[viewer][alignment]") {
    AlignmentPanel panel;
    ShadingSettings s;
    panel.setPattern("radial", s);
    REQUIRE(s.field);
    CHECK(s.field->kind == FieldKind::Radial);
    panel.setParam("rotationDeg", 40.0, s);
    CHECK(s.field->rotationDeg == 40.0);
    // A bad value or name changes nothing and says what is wrong.
    CHECK_THROWS_WITH(panel.setParam("widthMm", -1.0, s), Catch::Contains("widthMm"));
    CHECK(panel.field().widthMm == 20.0);
    CHECK_THROWS_WITH(panel.setParam("centreX", 1.0, s), Catch::Contains("rotationDeg"));
    CHECK_THROWS_AS(panel.setPattern("spiral", s), ValueError);
    CHECK(s.field->kind == FieldKind::Radial);
    panel.setPattern("off", s);
    CHECK_FALSE(s.field);
}
