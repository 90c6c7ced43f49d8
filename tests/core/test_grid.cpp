#include <catch2/catch.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/geometry/grid.h"

using namespace anicoat;

TEST_CASE("paper grid has 18 x 5 x 24 samples and phi_d 90", "[grid]") {
    const AngularGrid g = AngularGrid::paperDefault();
    CHECK(g.nTheta_h() == 18);
    CHECK(g.nTheta_d() == 5);
    CHECK(g.nPhi_h() == 24);
    CHECK(radToDeg(g.theta_h.back()) == Approx(85.0));
    CHECK(radToDeg(g.theta_d.back()) == Approx(60.0));
    CHECK(radToDeg(g.phi_h.back()) == Approx(345.0));
    CHECK(radToDeg(g.phi_d) == Approx(90.0));
    CHECK(g.nTheta_h() * g.nTheta_d() * g.nPhi_h() == 2160);
    CHECK_NOTHROW(g.validate());
}

TEST_CASE("grid validation names the bad axis", "[grid]") {
    AngularGrid g = AngularGrid::paperDefault();
    SECTION("not increasing") {
        std::swap(g.theta_d[1], g.theta_d[2]);
        CHECK_THROWS_WITH(g.validate(), Catch::Contains("theta_d") && Catch::Contains("increasing"));
    }
    SECTION("out of range") {
        g.theta_h.push_back(degToRad(95.0));
        CHECK_THROWS_WITH(g.validate(), Catch::Contains("theta_h") && Catch::Contains("outside"));
    }
    SECTION("empty") {
        g.phi_h.clear();
        CHECK_THROWS_WITH(g.validate(), Catch::Contains("phi_h") && Catch::Contains("empty"));
    }
}

TEST_CASE("azimuth helpers wrap", "[grid]") {
    CHECK(azimuthDifference(degToRad(350), degToRad(10)) == Approx(degToRad(-20)));
    CHECK(azimuthDifference(degToRad(10), degToRad(350)) == Approx(degToRad(20)));
    CHECK(azimuthDifference(kPi, 0.0) == Approx(kPi));
    CHECK(azimuthDifference(-kPi, 0.0) == Approx(kPi));
    CHECK(wrapAzimuth(-0.5) == Approx(2 * kPi - 0.5));
}
