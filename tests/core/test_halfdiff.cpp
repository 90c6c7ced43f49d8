#include <random>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/geometry/grid.h"
#include "anicoat/core/geometry/halfdiff.h"

using namespace anicoat;

namespace {

glm::dvec3 randomUpperDirection(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    // Uniform on the upper hemisphere, kept a little above the horizon.
    const double z = 0.02 + 0.98 * u(rng);
    const double phi = 2.0 * kPi * u(rng);
    const double r = std::sqrt(1.0 - z * z);
    return {r * std::cos(phi), r * std::sin(phi), z};
}

}  // namespace

TEST_CASE("half/difference round trip on random directions", "[halfdiff]") {
    std::mt19937_64 rng(1234);
    double worst = 0.0;
    for (int i = 0; i < 100000; ++i) {
        const glm::dvec3 wi = randomUpperDirection(rng);
        const glm::dvec3 wo = randomUpperDirection(rng);
        const HalfDiff hd = toHalfDiff(wi, wo);
        const DirectionPair back = fromHalfDiff(hd);
        worst = std::max({worst, angleBetween(wi, back.wi), angleBetween(wo, back.wo)});
    }
    INFO("worst direction error " << worst << " rad");
    CHECK(worst < 1e-9);
}

TEST_CASE("angles -> directions -> angles round trip away from the poles", "[halfdiff]") {
    std::mt19937_64 rng(99);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double worst = 0.0;
    for (int i = 0; i < 100000; ++i) {
        HalfDiff hd{degToRad(0.5 + 84.0 * u(rng)), 2.0 * kPi * u(rng), degToRad(0.5 + 59.0 * u(rng)),
                    2.0 * kPi * u(rng)};
        const DirectionPair p = fromHalfDiff(hd);
        const HalfDiff back = toHalfDiff(p.wi, p.wo);
        worst = std::max({worst, std::abs(back.theta_h - hd.theta_h), std::abs(azimuthDifference(back.phi_h, hd.phi_h)),
                          std::abs(back.theta_d - hd.theta_d), std::abs(azimuthDifference(back.phi_d, hd.phi_d))});
    }
    INFO("worst angle error " << worst << " rad");
    CHECK(worst < 1e-9);
}

TEST_CASE("hand-derived half/difference cases", "[halfdiff]") {
    SECTION("normal incidence and exitance: all angles zero") {
        const HalfDiff hd = toHalfDiff({0, 0, 1}, {0, 0, 1});
        CHECK(hd.theta_h == Approx(0.0).margin(1e-15));
        CHECK(hd.theta_d == Approx(0.0).margin(1e-15));
        CHECK(hd.phi_h == 0.0);
        CHECK(hd.phi_d == 0.0);
    }
    SECTION("mirror pair at 45 degrees in the xz plane: theta_h 0, theta_d 45, phi_d 0") {
        const double s = std::sqrt(0.5);
        const HalfDiff hd = toHalfDiff({s, 0, s}, {-s, 0, s});
        CHECK(hd.theta_h == Approx(0.0).margin(1e-12));
        CHECK(hd.theta_d == Approx(kPi / 4).margin(1e-12));
        CHECK(hd.phi_d == Approx(0.0).margin(1e-12));
    }
    SECTION("retro-reflection at 30 degrees along y: theta_h 30, phi_h 90, theta_d 0") {
        const glm::dvec3 w{0, std::sin(kPi / 6), std::cos(kPi / 6)};
        const HalfDiff hd = toHalfDiff(w, w);
        CHECK(hd.theta_h == Approx(kPi / 6).margin(1e-12));
        CHECK(hd.phi_h == Approx(kPi / 2).margin(1e-12));
        CHECK(hd.theta_d == Approx(0.0).margin(1e-12));
    }
    SECTION("light at zenith, view at 60 degrees along x: half at 30 degrees, difference 30 degrees at phi_d 180") {
        const HalfDiff hd = toHalfDiff({0, 0, 1}, {std::sin(kPi / 3), 0, std::cos(kPi / 3)});
        CHECK(hd.theta_h == Approx(kPi / 6).margin(1e-12));
        CHECK(hd.phi_h == Approx(0.0).margin(1e-12));
        CHECK(hd.theta_d == Approx(kPi / 6).margin(1e-12));
        CHECK(hd.phi_d == Approx(kPi).margin(1e-12));
    }
    SECTION("inverse at the poles is defined: theta_h = theta_d = 0 gives the normal twice") {
        const DirectionPair p = fromHalfDiff({0.0, 1.234, 0.0, 2.5});
        CHECK(angleBetween(p.wi, {0, 0, 1}) < 1e-12);
        CHECK(angleBetween(p.wo, {0, 0, 1}) < 1e-12);
    }
    SECTION("theta_d = 0 gives wi = wo = H") {
        const DirectionPair p = fromHalfDiff({0.6, 1.0, 0.0, 0.0});
        CHECK(angleBetween(p.wi, p.wo) < 1e-12);
        CHECK(angleBetween(p.wi, halfVector(0.6, 1.0)) < 1e-12);
    }
}

TEST_CASE("phi_d = 90 deg identities: theta_i = theta_o and cos theta_i = cos theta_d cos theta_h", "[halfdiff]") {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < 10000; ++i) {
        const double th = degToRad(85.0 * u(rng)), td = degToRad(60.0 * u(rng)), ph = 2 * kPi * u(rng);
        const DirectionPair p = fromHalfDiff({th, ph, td, kPi / 2});
        REQUIRE(p.wi.z == Approx(p.wo.z).margin(1e-12));
        REQUIRE(p.wi.z == Approx(std::cos(td) * std::cos(th)).margin(1e-12));
    }
}

TEST_CASE("every point of the paper's 18 x 5 grid is above the horizon", "[halfdiff][grid]") {
    const AngularGrid g = AngularGrid::paperDefault();
    for (double th : g.theta_h)
        for (double td : g.theta_d)
            for (double ph : g.phi_h) {
                const DirectionPair p = fromHalfDiff({th, ph, td, g.phi_d});
                REQUIRE(p.wi.z > 0.0);
                REQUIRE(p.wo.z > 0.0);
            }
}

TEST_CASE("opposite directions are rejected", "[halfdiff]") {
    CHECK_THROWS_WITH(toHalfDiff({1, 0, 0}, {-1, 0, 0}), Catch::Contains("opposite"));
}
