#include <catch2/catch.hpp>

#include <chrono>
#include <fstream>
#include <random>
#include <set>

#include <nlohmann/json.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "anicoat/device/plan.h"
#include "support/temp_dir.h"

using namespace anicoat;
using namespace anicoat::device;

TEST_CASE("paper plan: 432 values + 90 images merge to 504 acquisitions, ordered faster than raster",
          "[device][plan]") {
    const InstrumentSpec spec = defaultInstrument();
    const AngularGrid grid = AngularGrid::paperDefault();
    const auto t0 = std::chrono::steady_clock::now();
    const PhasePlan p1 = planAnisotropicPhase(spec, grid, spec.home());
    const PhasePlan p2 = planCharacteristicPhase(spec, grid, 5, p1);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    INFO(explainCounts(grid, p1, p2) << explainDurations(p1, p2) << "planning " << ms << " ms");
    CHECK(p1.acquisitions.size() == 432);
    CHECK(p1.unreachable.empty());
    CHECK(p2.unreachable.empty());
    // The θd = 0 column of the characteristic slice at φ* is the anisotropic slice's φ* column.
    CHECK(p2.reused.size() == 18);
    CHECK(p2.acquisitions.size() == 72);
    for (const auto& [cell, key] : p2.reused) {
        CHECK(cell.j == 0);
        CHECK(key.rfind("p1-", 0) == 0);
    }
    CHECK(ms < 1000.0);
    CHECK(p1.motionS < p1.rasterMotionS);
    CHECK(p2.motionS <= p2.rasterMotionS + 1e-9);
    // Each cell is served exactly once.
    std::set<std::tuple<int, std::size_t, std::size_t>> cells;
    for (const PhasePlan* p : {&p1, &p2}) {
        for (const auto& a : p->acquisitions)
            for (const auto& c : a.cells) CHECK(cells.insert({int(c.slice), c.ih, c.j}).second);
        for (const auto& [c, key] : p->reused) CHECK(cells.insert({int(c.slice), c.ih, c.j}).second);
    }
    CHECK(cells.size() == 432 + 90);
    // Every acquisition's axes realise its recorded actual angles, within the arms' limits.
    for (const PhasePlan* p : {&p1, &p2})
        for (const auto& a : p->acquisitions) {
            const DirectionPair d = forwardKinematics(spec, a.geometry.axes);
            CHECK(angleBetween(d.wi, a.geometry.dirs.wi) < 1e-12);
            CHECK(angleBetween(d.wi, d.wo) >= spec.minLightCamera - 1e-6);
            const double th = a.geometry.nominal.theta_d;
            CHECK(a.geometry.actual.theta_d == Approx(std::max(th, spec.minLightCamera / 2)).margin(1e-6));
        }
}

TEST_CASE("motion ordering is a permutation and beats the raster order on random points", "[device][plan]") {
    const InstrumentSpec spec = defaultInstrument();
    std::mt19937_64 rng(3);
    std::vector<AxisPositions> pts;
    for (int k = 0; k < 150; ++k) {
        AxisPositions p(spec.axisCount());
        for (std::size_t a = 0; a < spec.axisCount(); ++a)
            p[a] = spec.axes[a].min + (spec.axes[a].max - spec.axes[a].min) * double(rng() % 1000) / 1000.0;
        pts.push_back(p);
    }
    const auto order = orderForMotion(spec, spec.home(), pts, 0.5);
    REQUIRE(order.size() == pts.size());
    std::set<std::size_t> uniq(order.begin(), order.end());
    CHECK(uniq.size() == pts.size());
    std::vector<AxisPositions> ordered;
    for (auto k : order) ordered.push_back(pts[k]);
    const double a = pathMotionS(spec, spec.home(), ordered), b = pathMotionS(spec, spec.home(), pts);
    INFO("ordered " << a << " s, given order " << b << " s");
    CHECK(a < 0.6 * b);
}

TEST_CASE("plan CSV lists every acquisition with nominal and actual angles and axes", "[device][plan]") {
    const InstrumentSpec spec = defaultInstrument();
    const AngularGrid grid = AngularGrid::uniformDeg(4, 20.0, 3, 30.0, 4, 90.0, 90.0);
    const PhasePlan p1 = planAnisotropicPhase(spec, grid, spec.home());
    const PhasePlan p2 = planCharacteristicPhase(spec, grid, 1, p1);
    test::TempDir dir("plan");
    writePlanCsv(dir / "plan.csv", {&p1, &p2});
    std::ifstream in(dir / "plan.csv");
    std::string header, line;
    std::getline(in, header);
    CHECK(header.find("nominal_theta_h_deg") != std::string::npos);
    CHECK(header.find("actual_theta_d_deg") != std::string::npos);
    CHECK(header.find("turntable_deg") != std::string::npos);
    std::size_t rows = 0;
    while (std::getline(in, line)) {
        ++rows;
        CHECK(std::count(line.begin(), line.end(), ',') == std::count(header.begin(), header.end(), ','));
    }
    CHECK(rows == p1.acquisitions.size() + p2.acquisitions.size());
    CHECK(rows == 16 + 12 - 4);
    const auto j = planToJson({&p1, &p2});
    CHECK(j.size() == 2);
    CHECK(j[1]["reused"].size() == 4);
    CHECK_THROWS_AS(planCharacteristicPhase(spec, grid, 9, p1), ValueError);
}
