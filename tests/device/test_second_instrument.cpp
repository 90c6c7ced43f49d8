// The instrument recipe of docs/development.md followed once: a second axis arrangement, defined
// in this file alone, chosen by an instrument file's "kinematics" field, planned and captured
// through the simulator and the real serial stack like the built-in four-axis gonioreflectometer.
#include <catch2/catch.hpp>

#include <fstream>
#include <random>
#include <nlohmann/json.hpp>

#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "anicoat/device/capture.h"
#include "anicoat/device/kinematics.h"
#include "anicoat/device/plan.h"
#include "anicoat/device/simulator.h"
#include "support/temp_dir.h"

using namespace anicoat;
using namespace anicoat::device;
namespace fs = std::filesystem;

namespace {

// Two full arms and a sample rotation stage, five axes: the camera arm first (zenith, azimuth),
// then the light arm (zenith, azimuth), then the stage. Both arms reach any direction above the
// sample, so the stage stays at its home angle ρ and only turns the frame: a sample-frame
// direction d is Rz(ρ)·d in the instrument frame.
class TwoArmKinematics final : public Kinematics {
public:
    static constexpr std::array<std::string_view, 5> kNames = {"camera_zenith", "camera_azimuth", "light_zenith",
                                                               "light_azimuth", "stage_rotation"};
    std::string_view kind() const override { return "test-two-arm"; }
    std::span<const std::string_view> axisNames() const override { return kNames; }
    std::string checkAxes(std::span<const AxisSpec> axes) const override {
        for (std::size_t k : {0, 2})
            if (axes[k].min < 0.0 || axes[k].max >= kPi / 2) return "arm zeniths must lie in [0°, 90°)";
        return {};
    }
    DirectionPair forward(const AxisPositions& p) const override {
        return {rotateZ(sphericalDirection(p[2], p[3]), -p[4]), rotateZ(sphericalDirection(p[0], p[1]), -p[4])};
    }
    std::optional<AxisPositions> inverse(const DirectionPair& dirs, std::span<const AxisSpec> axes,
                                         std::string*) const override {
        const double rho = axes[4].home;
        AxisPositions p(kNames.size());
        auto arm = [&](const glm::dvec3& d, std::size_t zenith) {
            const double rxy = std::hypot(d.x, d.y);
            p[zenith] = std::atan2(rxy, d.z);
            p[zenith + 1] =
                rxy > kPoleEpsilon ? azimuthDifference(std::atan2(d.y, d.x) + rho, 0.0) : axes[zenith + 1].home;
        };
        arm(dirs.wo, 0);
        arm(dirs.wi, 2);
        p[4] = rho;
        return p;
    }
};

void registerOnce() {
    if (!findKinematics("test-two-arm")) registerKinematics(std::make_shared<TwoArmKinematics>());
}

nlohmann::json twoArmJson() {
    nlohmann::json j = defaultInstrument().source;
    j["name"] = "two-arm test instrument";
    j["kinematics"] = "test-two-arm";
    auto axis = [](const char* name, double lo, double hi, double home, double speed) {
        return nlohmann::json{{"name", name},     {"min_deg", lo},        {"max_deg", hi},
                              {"home_deg", home}, {"speed_deg_s", speed}, {"accel_deg_s2", 2 * speed},
                              {"settle_s", 0.5}};
    };
    j["axes"] = {axis("camera_zenith", 0, 85, 30, 6), axis("camera_azimuth", -180, 180, 0, 12),
                 axis("light_zenith", 0, 85, 30, 8), axis("light_azimuth", -180, 180, 0, 12),
                 axis("stage_rotation", -180, 180, 20, 20)};
    return j;
}

}  // namespace

TEST_CASE("second kinematics: the instrument file's field picks it, an unknown one is one line",
          "[device][kinematics]") {
    test::TempDir dir("kin");
    auto write = [&](const nlohmann::json& j) {
        std::ofstream(dir / "two-arm.json") << j.dump(2);
        return dir / "two-arm.json";
    };
    nlohmann::json j = twoArmJson();
    j["kinematics"] = "no-such-arrangement";
    CHECK_THROWS_WITH(loadInstrument(write(j)), Catch::Contains("two-arm.json") && Catch::Contains("'kinematics'") &&
                                                    Catch::Contains("no-such-arrangement") &&
                                                    Catch::Contains("four-axis-gonio"));
    try {
        loadInstrument(write(j));
    } catch (const FormatError& e) {
        CHECK(std::string(e.what()).find('\n') == std::string::npos);  // one line
    }
    j["kinematics"] = 5;
    CHECK_THROWS_WITH(loadInstrument(write(j)), Catch::Contains("two-arm.json") && Catch::Contains("'kinematics'"));
    registerOnce();
    CHECK_THROWS_AS(registerKinematics(std::make_shared<TwoArmKinematics>()), ValueError);
    const InstrumentSpec spec = loadInstrument(write(twoArmJson()));
    CHECK(spec.kinematics->kind() == "test-two-arm");
    CHECK(spec.axisCount() == 5);
    CHECK(spec.axes[4].name == "stage_rotation");
    // The file lists the arrangement's axes, by name and count; its own limit rule applies.
    j = twoArmJson();
    j["axes"].erase(4);
    CHECK_THROWS_WITH(loadInstrument(write(j)), Catch::Contains("exactly 5 axes") && Catch::Contains("stage_rotation"));
    j = twoArmJson();
    j["axes"][2]["max_deg"] = 95.0;
    CHECK_THROWS_WITH(loadInstrument(write(j)), Catch::Contains("two-arm.json") && Catch::Contains("arm zeniths"));
    // An instrument file without the field keeps the four-axis gonioreflectometer.
    CHECK(defaultInstrument().kinematics->kind() == kDefaultKinematicsKind);
    CHECK(defaultInstrument().axisCount() == 4);

    // Inverse then forward kinematics return the directions (Rusinkiewicz 1998 geometries).
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int reachable = 0;
    for (int k = 0; k < 500; ++k) {
        const HalfDiff hd{degToRad(70.0 * u(rng)), degToRad(360.0 * u(rng)), degToRad(4.0 + 40.0 * u(rng)),
                          degToRad(360.0 * u(rng))};
        const DirectionPair d = fromHalfDiff(hd);
        const auto ax = inverseKinematics(spec, d);
        if (!ax) continue;
        ++reachable;
        REQUIRE(ax->size() == 5);
        CHECK((*ax)[4] == spec.axes[4].home);
        const DirectionPair back = forwardKinematics(spec, *ax);
        CHECK(angleBetween(back.wi, d.wi) < 1e-9);
        CHECK(angleBetween(back.wo, d.wo) < 1e-9);
    }
    CHECK(reachable > 400);
}

TEST_CASE("second kinematics: plans and runs a short simulated capture through the serial stack", "[device][capture]") {
    registerOnce();
    test::TempDir dir("two-arm");
    std::ofstream(dir / "two-arm.json") << twoArmJson().dump(2);
    const InstrumentSpec spec = loadInstrument(dir / "two-arm.json");
    const AngularGrid grid = AngularGrid::uniformDeg(4, 20.0, 3, 30.0, 4, 90.0, 90.0);

    // The plan: the same cells and merges as on the gonioreflectometer, five axes per acquisition.
    const PhasePlan p1 = planAnisotropicPhase(spec, grid, spec.home());
    const PhasePlan p2 = planCharacteristicPhase(spec, grid, 1, p1);
    CHECK(p1.unreachable.empty());
    CHECK(p2.unreachable.empty());
    CHECK(p1.acquisitions.size() + p2.acquisitions.size() == 16 + 12 - 4);
    for (const PhasePlan* p : {&p1, &p2})
        for (const Acquisition& a : p->acquisitions) {
            REQUIRE(a.geometry.axes.size() == 5);
            CHECK(angleBetween(forwardKinematics(spec, a.geometry.axes).wo, a.geometry.dirs.wo) < 1e-12);
        }
    writePlanCsv(dir / "plan.csv", {&p1, &p2});
    std::ifstream csv(dir / "plan.csv");
    std::string header;
    std::getline(csv, header);
    CHECK(header.find("camera_azimuth_deg,light_zenith_deg,light_azimuth_deg,stage_rotation_deg,bracket_ms") !=
          std::string::npos);

    // The capture: the simulator speaks MOVE and POS with five positions.
    SimOptions so;
    so.spec = spec;
    so.timeScale = 0.002;
    so.width = so.height = 16;
    so.seed = 11;
    Simulator sim(so);
    sim.start();
    CaptureOptions o;
    o.port = sim.portPath();
    o.outDir = dir / "run";
    o.grid = grid;
    o.client.timeScale = so.timeScale;
    o.client.replyTimeout = std::chrono::milliseconds(60);
    o.client.maxTries = 10;
    const CaptureSummary s = runCapture(spec, o);
    CHECK(s.acquiredNow == 24);
    CHECK(validateDataset(s.coatingDir).empty());
    const Coating c = loadCoating(s.coatingDir);
    REQUIRE(c.anisotropic);
    const JournalState j = readJournal(o.outDir / kJournalName);
    REQUIRE(j.entries.size() == 24);
    for (const JournalEntry& e : j.entries) {
        REQUIRE(e.axes.size() == 5);
        for (std::size_t a = 0; a < 5; ++a) CHECK(std::abs(e.axes[a] - e.planned[a]) <= spec.positionTolerance);
        const DirectionPair d = forwardKinematics(spec, e.axes), r = fromHalfDiff(e.actual);
        CHECK(angleBetween(d.wi, r.wi) < 1e-6);
        CHECK(angleBetween(d.wo, r.wo) < 1e-6);
    }
    // The values are the simulated coating's at the realised geometry (2% as in the gonio capture
    // test, where the value bracket's noise is below 1% above 0.01 1/sr).
    double worstRel = 0.0;
    for (std::size_t k = 0; k < c.anisotropic->values.size(); ++k) {
        const double truth = meanLuminance(sim.groundTruthAt(fromHalfDiff(c.anisotropic->actual[k])));
        if (truth > 0.01) worstRel = std::max(worstRel, std::abs(c.anisotropic->values[k] - truth) / truth);
    }
    INFO("worst relative error of the anisotropic values above 0.01 1/sr: " << worstRel);
    CHECK(worstRel < 0.02);

    // A journal whose positions do not fit the instrument is refused on resume, naming the journal.
    std::ifstream in(o.outDir / kJournalName);
    std::string text, line;
    bool edited = false;
    while (std::getline(in, line)) {
        nlohmann::json e = nlohmann::json::parse(line);
        if (!edited && e.value("event", "") == "acq") {
            e["axes_deg"].erase(4);
            e["planned_axes_deg"].erase(4);
            edited = true;
        }
        text += e.dump() + "\n";
    }
    in.close();
    REQUIRE(edited);
    std::ofstream(o.outDir / kJournalName) << text;
    o.resume = true;
    CHECK_THROWS_WITH(runCapture(spec, o), Catch::Contains("journal.jsonl") &&
                                               Catch::Contains("records 4 axis positions") &&
                                               Catch::Contains("has 5 axes"));
    std::ofstream(dir / "bad.jsonl")
        << "{\"event\":\"acq\",\"key\":\"p1-0001\",\"phase\":1,\"file\":\"f.exr\",\"axes_deg\":[],"
           "\"planned_axes_deg\":[],\"actual_deg\":[0,0,0,0],\"value\":0.1}\n";
    CHECK_THROWS_WITH(readJournal(dir / "bad.jsonl"), Catch::Contains("line 1") && Catch::Contains("'axes_deg'"));
    sim.stop();
}
