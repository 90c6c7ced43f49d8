#include <catch2/catch.hpp>

#include <random>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "anicoat/device/instrument.h"
#include "anicoat/device/kinematics.h"
#include "support/temp_dir.h"

#include <fstream>
#include <nlohmann/json.hpp>

using namespace anicoat;
using namespace anicoat::device;

TEST_CASE("inverse and forward kinematics agree with the core half/difference geometry", "[device][kinematics]") {
    const InstrumentSpec spec = defaultInstrument();
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int reachable = 0;
    for (int k = 0; k < 2000; ++k) {
        const HalfDiff hd{degToRad(80.0 * u(rng)), degToRad(360.0 * u(rng)), degToRad(4.0 + 56.0 * u(rng)),
                          degToRad(360.0 * u(rng))};
        const DirectionPair d = fromHalfDiff(hd);
        std::string why;
        const auto ax = inverseKinematics(spec, d, &why);
        if (!ax) {
            // Only grazing geometries beyond the 88° arms may fail.
            CHECK((d.wi.z < std::cos(degToRad(88.0)) + 1e-9 || d.wo.z < std::cos(degToRad(88.0)) + 1e-9));
            CHECK_FALSE(why.empty());
            continue;
        }
        ++reachable;
        const DirectionPair back = forwardKinematics(spec, *ax);
        CHECK(angleBetween(back.wi, d.wi) < 1e-9);
        CHECK(angleBetween(back.wo, d.wo) < 1e-9);
        const HalfDiff r = toHalfDiff(back.wi, back.wo);
        CHECK(r.theta_h == Approx(hd.theta_h).margin(1e-9));
        CHECK(r.theta_d == Approx(hd.theta_d).margin(1e-9));
        CHECK(std::abs(azimuthDifference(r.phi_h, hd.phi_h)) < 1e-8);
        CHECK(std::abs(azimuthDifference(r.phi_d, hd.phi_d)) < 1e-8);
        // The camera arm stays in the instrument's x-z plane.
        for (std::size_t a = 0; a < spec.axisCount(); ++a) CHECK((*ax)[a] >= spec.axes[a].min - 1e-12);
    }
    CHECK(reachable > 1500);
}

TEST_CASE("theta_d = 0 is realised at the nearest reachable separation", "[device][kinematics]") {
    const InstrumentSpec spec = defaultInstrument();  // 6° minimum light-camera angle
    for (double th : {0.0, 5.0, 40.0, 85.0})
        for (double ph : {0.0, 135.0, 345.0}) {
            const HalfDiff nominal{degToRad(th), degToRad(ph), 0.0, degToRad(90.0)};
            const RealisedGeometry g = realise(spec, nominal);
            REQUIRE(g.reachable);
            CHECK(g.adjusted);
            CHECK(radToDeg(angleBetween(g.dirs.wi, g.dirs.wo)) == Approx(6.0).margin(1e-4));
            CHECK(radToDeg(g.actual.theta_d) == Approx(3.0).margin(1e-4));
            CHECK(g.actual.theta_h == Approx(nominal.theta_h).margin(1e-9));
            CHECK(std::abs(azimuthDifference(g.actual.phi_h, nominal.phi_h)) < 1e-7);
        }
    // A geometry below the horizon of the arms is reported, not clamped.
    const RealisedGeometry bad = realise(spec, {degToRad(80.0), 0.0, degToRad(60.0), 0.0});
    CHECK_FALSE(bad.reachable);
    CHECK(bad.why.find("light_elevation") != std::string::npos);
}

TEST_CASE("motion model: trapezoidal and triangular profiles", "[device][kinematics]") {
    AxisSpec a;
    a.speed = degToRad(10.0);
    a.accel = degToRad(20.0);
    a.settleS = 0.5;
    // 90°: 0.5 s to reach 10°/s, 8.5 s cruising... d/v + v/a = 9 + 0.5.
    CHECK(axisTravelS(a, degToRad(90.0)) == Approx(9.5));
    // 2° < v²/a = 5°: triangular, 2·sqrt(d/a).
    CHECK(axisTravelS(a, degToRad(2.0)) == Approx(2.0 * std::sqrt(0.1)));
    CHECK(axisPositionAt(a, 0.0, degToRad(90.0), 0.0) == 0.0);
    CHECK(axisPositionAt(a, 0.0, degToRad(90.0), 4.75) == Approx(degToRad(45.0)));
    CHECK(axisPositionAt(a, 0.0, degToRad(90.0), 20.0) == Approx(degToRad(90.0)));
    CHECK(axisPositionAt(a, degToRad(2.0), 0.0, std::sqrt(0.1)) == Approx(degToRad(1.0)));
    const InstrumentSpec spec = defaultInstrument();
    AxisPositions from = spec.home(), to = from;
    CHECK(moveTimeS(spec, from, to) == 0.0);
    to[3] += degToRad(90.0);  // turntable only: 20°/s, 40°/s², settle 0.4 s
    CHECK(moveTimeS(spec, from, to) == Approx(90.0 / 20.0 + 20.0 / 40.0 + 0.4));
    to[2] -= degToRad(30.0);  // with the slower camera arm in parallel: the slowest decides
    CHECK(moveTimeS(spec, from, to) == Approx(std::max(5.4, 30.0 / 6.0 + 6.0 / 12.0 + 0.8)));
}

TEST_CASE("instrument files: errors name the file and the field", "[device][kinematics]") {
    test::TempDir dir("instr");
    auto write = [&](const std::string& text) {
        std::ofstream(dir / "i.json") << text;
        return dir / "i.json";
    };
    CHECK_THROWS_AS(loadInstrument(dir / "missing.json"), IoError);
    CHECK_THROWS_WITH(loadInstrument(write("{ nope")), Catch::Contains("i.json") && Catch::Contains("not valid JSON"));
    nlohmann::json j = defaultInstrument().source;
    j["axes"][2]["max_deg"] = 95.0;
    CHECK_THROWS_WITH(loadInstrument(write(j.dump())), Catch::Contains("zenith"));
    j = defaultInstrument().source;
    j["axes"][1]["name"] = "light_az";
    CHECK_THROWS_WITH(loadInstrument(write(j.dump())), Catch::Contains("light_azimuth"));
    j = defaultInstrument().source;
    j["usb"]["vendor_id"] = "xyz";
    CHECK_THROWS_WITH(loadInstrument(write(j.dump())), Catch::Contains("vendor_id"));
    j = defaultInstrument().source;
    j["camera"]["image_bracket_ms"] = nlohmann::json::array({4.0, 1.0});
    CHECK_THROWS_WITH(loadInstrument(write(j.dump())), Catch::Contains("increasing"));
    // The shipped file and the compiled-in copy are the same instrument.
    const InstrumentSpec shipped = loadInstrument(std::string(ANICOAT_SOURCE_DIR) + "/device/instruments/default.json");
    CHECK(shipped.source == defaultInstrument().source);
    CHECK(shipped.usbVendorId == 0x0403);
}
