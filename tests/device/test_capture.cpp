// Captures through the real serial stack: the simulator on a pseudo-terminal, the client on its
// slave side, at a reduced size (16×16 tiles, a 6 × 3 × 6 grid) and 500× faster than real time.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <thread>
#include <nlohmann/json.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/framework/reconstruct.h"
#include "anicoat/device/capture.h"
#include "anicoat/device/kinematics.h"
#include "anicoat/device/simulator.h"
#include "support/run_limited.h"
#include "support/temp_dir.h"

using namespace anicoat;
using namespace anicoat::device;
namespace fs = std::filesystem;

namespace {

constexpr double kTimeScale = 0.002;

AngularGrid testGrid() { return AngularGrid::uniformDeg(6, 15.0, 3, 30.0, 6, 60.0, 90.0); }

SimOptions simOptions(std::uint64_t seed = 11) {
    SimOptions o;
    o.spec = defaultInstrument();
    o.timeScale = kTimeScale;
    o.width = o.height = 16;
    o.seed = seed;
    return o;
}

CaptureOptions captureOptions(const std::string& port, const fs::path& out) {
    CaptureOptions c;
    c.port = port;
    c.outDir = out;
    c.grid = testGrid();
    c.client.timeScale = kTimeScale;
    c.client.replyTimeout = std::chrono::milliseconds(60);
    c.client.maxTries = 10;
    return c;
}

// Predicted standard deviation of the HDR estimate of one sample (the simulator's noise model:
// shot noise signal/4 DN², read noise 2 DN, quantisation 1/12 DN²; frames clipped at saturation
// are left out as mergeBracket does).
double predictedSigma(double brdf, double cosTheta_i, const InstrumentSpec& spec, const std::vector<double>& bracket) {
    const auto& cam = spec.camera;
    double var = 0.0, time = 0.0;
    for (double t : bracket) {
        const double s = brdf * cosTheta_i * cam.dnPerRadianceMs * t;
        if (s + cam.blackLevelDn >= cam.saturationFraction * cam.fullScaleDn()) continue;
        var += s / 4.0 + 4.0 + 1.0 / 12.0;
        time += t;
    }
    if (time <= 0.0) return 1e30;
    return std::sqrt(var) / (time * cam.dnPerRadianceMs * cosTheta_i);
}

}  // namespace

TEST_CASE("a simulated two-slice capture matches the simulator's ground truth within the noise", "[device][capture]") {
    Simulator sim(simOptions());
    sim.start();
    test::TempDir dir("cap");
    const InstrumentSpec spec = defaultInstrument();
    std::size_t progressCalls = 0;
    CaptureOptions o = captureOptions(sim.portPath(), dir / "run");
    o.onProgress = [&](const CaptureProgress& p) {
        ++progressCalls;
        CHECK(p.done <= p.total);
    };
    const CaptureSummary s = runCapture(spec, o);
    const AngularGrid g = testGrid();
    CHECK(s.total == 36 + 18 - 6);
    CHECK(s.acquiredNow == s.total);
    CHECK(progressCalls == s.total);

    // The result is a valid coating in the dataset format.
    CHECK(validateDataset(s.coatingDir).empty());
    const Coating c = loadCoating(s.coatingDir);
    REQUIRE(c.anisotropic);
    REQUIRE(c.characteristic);
    CHECK(c.grid == g);
    CHECK(c.tileWidthPx == 16);
    CHECK(c.characteristic->phi_h == Approx(g.phi_h[s.phiStarIndex]));
    // φ* is the default rule (log-median) on the phase-1 values, recorded with its rule.
    CHECK(s.phiStarIndex == characteristicAzimuthIndex(g, c.anisotropic->values, AzimuthRule::LogMedian));
    CHECK(c.provenance.at("phi_star_rule") == "log-median");

    const JournalState j = readJournal(dir / "run" / kJournalName);
    CHECK(j.phiStarRule == AzimuthRule::LogMedian);
    REQUIRE(j.entries.size() == s.total);
    std::map<std::string, JournalEntry> byKey;
    for (const auto& e : j.entries) byKey[e.key] = e;

    // Values: mean luminance of the tile against the noiseless tile at the recorded geometry,
    // in units of the predicted noise of that mean (value bracket, Rec. 709 weights).
    double worstZ = 0.0, worstRel = 0.0;
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip) {
            const HalfDiff& a = c.anisotropic->actual[g.anisoIndex(ih, ip)];
            CHECK(a.theta_h == Approx(g.theta_h[ih]).margin(degToRad(0.03)));
            CHECK(radToDeg(a.theta_d) == Approx(3.0).margin(0.03));  // θd = 0 realised at 3°
            const DirectionPair d = fromHalfDiff(a);
            const Image truthImg = sim.groundTruthAt(d);
            const double truth = meanLuminance(truthImg);
            double var = 0.0;
            const double w[3] = {0.2126, 0.7152, 0.0722};
            for (std::size_t q = 0; q < truthImg.values().size(); ++q) {
                const double sg = predictedSigma(truthImg.values()[q], d.wi.z, spec, spec.camera.valueBracketMs);
                var += w[q % 3] * w[q % 3] * sg * sg;
            }
            const double sigma = std::sqrt(var) / double(truthImg.pixelCount());
            const double err = c.anisotropic->values[g.anisoIndex(ih, ip)] - truth;
            worstZ = std::max(worstZ, std::abs(err) / sigma);
            // Relative errors only where the value is well above the sensor's read noise; the
            // darkest grazing cells (~1e-3 1/sr) are noise-dominated and judged by z alone.
            if (truth > 0.01) worstRel = std::max(worstRel, std::abs(err) / truth);
        }
    INFO("anisotropic values: worst |error| " << worstZ << " sigma, worst relative error above 0.01 1/sr " << worstRel);
    CHECK(worstZ < 5.0);
    CHECK(worstRel < 0.02);

    // Images: per-sample errors against the predicted noise.
    double z2 = 0.0;
    std::size_t samples = 0, outliers = 0;
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < g.nTheta_d(); ++id) {
            const std::size_t k = g.charIndex(ih, id);
            const HalfDiff& a = c.characteristic->actual[k];
            const DirectionPair d = fromHalfDiff(a);
            const Image truth = sim.groundTruthAt(d);
            const Image& got = c.characteristic->images[k];
            REQUIRE(got.sameShape(truth));
            // Cells reused from phase 1 carry the shorter value bracket.
            const bool reused = id == 0;
            const auto& bracket = reused ? spec.camera.valueBracketMs : spec.camera.imageBracketMs;
            for (std::size_t q = 0; q < got.values().size(); ++q) {
                const double t = truth.values()[q];
                // Half-float storage: relative rounding 2^-11 on top of the sensor noise.
                const double sigma = std::hypot(predictedSigma(t, d.wi.z, spec, bracket), t * 4.9e-4);
                const double z = (got.values()[q] - t) / sigma;
                z2 += z * z;
                ++samples;
                if (std::abs(z) > 5.0) ++outliers;
            }
        }
    const double chi2 = z2 / double(samples);
    INFO("characteristic images: mean z^2 " << chi2 << ", |z| > 5: " << outliers << " of " << samples);
    CHECK(chi2 > 0.6);
    CHECK(chi2 < 1.6);
    CHECK(outliers <= samples / 1000);

    // The framework reconstructs the captured folder directly, with the φ* the capture chose.
    ReconstructSummary rs;
    const Coating full = reconstructCoating(c, {}, &rs);
    REQUIRE(full.full);
    CHECK(full.full->images.size() == g.nTheta_h() * g.nTheta_d() * g.nPhi_h());
    CHECK(rs.phiStarIndex == s.phiStarIndex);
    sim.stop();
}

TEST_CASE("capture completes with 5% dropped replies, 2% corrupted lines, a stall and one reset", "[device][capture]") {
    SimOptions so = simOptions(12);
    so.faults.dropReply = 0.05;
    so.faults.corruptReply = 0.02;
    so.faults.corruptRequest = 0.02;
    so.faults.resetAtRequest = 400;
    so.faults.stallAtRequest = 150;
    so.faults.stallMs = 300;
    Simulator sim(so);
    sim.start();
    test::TempDir dir("faults");
    const InstrumentSpec spec = defaultInstrument();
    const CaptureSummary s = runCapture(spec, captureOptions(sim.portPath(), dir / "run"));
    const SimCounters sc = sim.counters();
    INFO("requests " << sc.requests << ", dropped " << sc.dropped << ", corrupted replies " << sc.corruptedReplies
                     << ", corrupted requests " << sc.corruptedRequests << "; client retransmissions "
                     << s.link.retransmissions << ", acquisition retries " << s.acquisitionRetries);
    CHECK(s.total == 48);
    CHECK(sc.resets == 1);
    CHECK(sc.stalls == 1);
    CHECK(sc.dropped > 10);
    CHECK(sc.corruptedReplies > 3);
    CHECK(s.link.resetsSeen == 1);
    CHECK(s.link.retransmissions >= sc.dropped);
    CHECK(validateDataset(s.coatingDir).empty());
    // Every acquisition carries its verified geometry: read back within tolerance of the plan,
    // and the recorded actual angles are those of the read-back axes.
    const JournalState j = readJournal(dir / "run" / kJournalName);
    REQUIRE(j.entries.size() == 48);
    std::set<std::string> keys;
    for (const auto& e : j.entries) {
        CHECK(keys.insert(e.key).second);
        for (std::size_t a = 0; a < spec.axisCount(); ++a)
            CHECK(std::abs(e.axes[a] - e.planned[a]) <= spec.positionTolerance);
        const DirectionPair d = forwardKinematics(spec, e.axes);
        const DirectionPair r = fromHalfDiff(e.actual);
        CHECK(angleBetween(d.wi, r.wi) < 1e-6);
        CHECK(angleBetween(d.wo, r.wo) < 1e-6);
    }
    sim.stop();
}

TEST_CASE("a position that is never reached stops the capture with a clear error and a consistent journal",
          "[device][capture]") {
    SimOptions so = simOptions(13);
    so.faults.unreachableMove = 5;
    Simulator sim(so);
    sim.start();
    test::TempDir dir("unreach");
    const InstrumentSpec spec = defaultInstrument();
    CaptureOptions o = captureOptions(sim.portPath(), dir / "run");
    CHECK_THROWS_AS(runCapture(spec, o), PositionError);
    try {
        runCapture(spec, [&] {
            CaptureOptions r = o;
            r.resume = true;
            return r;
        }());
        FAIL("the resumed capture should stop at the same position");
    } catch (const PositionError& e) {
        const std::string m = e.what();
        INFO(m);
        CHECK(m.find("light_azimuth stopped at") != std::string::npos);
        CHECK(m.find(sim.portPath()) != std::string::npos);
        CHECK(m.find("p1-") != std::string::npos);
    }
    const JournalState j = readJournal(dir / "run" / kJournalName);
    CHECK(j.entries.size() == 4);  // the four moves before the fifth
    CHECK(j.ignoredTail == 0);
    sim.stop();
}

TEST_CASE("capture folder errors: a second fresh run and a resume without a capture", "[device][capture]") {
    Simulator sim(simOptions(14));
    sim.start();
    test::TempDir dir("errs");
    const InstrumentSpec spec = defaultInstrument();
    CaptureOptions o = captureOptions(sim.portPath(), dir / "none");
    o.resume = true;
    CHECK_THROWS_WITH(runCapture(spec, o), Catch::Contains("capture.json") && Catch::Contains("none"));
    // A folder holds a capture once its journal records an acquisition; capture.json alone is a
    // run that failed (or was killed) before its first acquisition, which a fresh run takes over.
    fs::create_directories(dir / "busy");
    std::ofstream(dir / "busy" / kCaptureManifest) << "{}";
    std::ofstream(dir / "busy" / kJournalName)
        << "{\"event\":\"acq\",\"key\":\"p1-001\",\"phase\":1,\"file\":\"frames/p1-001.exr\",\"axes_deg\":[0,0,0,0],"
           "\"planned_axes_deg\":[0,0,0,0],\"actual_deg\":[0,0,0,0],\"value\":0.1}\n";
    CHECK_THROWS_WITH(runCapture(spec, captureOptions(sim.portPath(), dir / "busy")),
                      Catch::Contains("parameter 'resume'"));
    CHECK_THROWS_WITH(runCapture(spec, captureOptions(dir / "no-such-port", dir / "x")),
                      Catch::Contains("no-such-port"));
    // Garbage mid-journal is an error; a truncated last line is not.
    fs::create_directories(dir / "j");
    std::ofstream(dir / "j" / "a.jsonl") << "{\"event\":\"phase2\",\"phi_star_index\":2}\n{\"event\":\"acq\",\"ke";
    const JournalState js = readJournal(dir / "j" / "a.jsonl");
    CHECK(js.phiStarIndex == 2);
    CHECK(js.phiStarRule == AzimuthRule::LogMean);  // no rule recorded: the paper's, as before
    CHECK(js.ignoredTail > 0);
    std::ofstream(dir / "j" / "r.jsonl")
        << "{\"event\":\"phase2\",\"phi_star_index\":3,\"phi_star_rule\":\"log-median\"}\n";
    CHECK(readJournal(dir / "j" / "r.jsonl").phiStarRule == AzimuthRule::LogMedian);
    std::ofstream(dir / "j" / "q.jsonl") << "{\"event\":\"phase2\",\"phi_star_index\":3,\"phi_star_rule\":\"mode\"}\n";
    CHECK_THROWS_WITH(readJournal(dir / "j" / "q.jsonl"), Catch::Contains("line 1") && Catch::Contains("'mode'"));
    std::ofstream(dir / "j" / "b.jsonl") << "{oops\n{\"event\":\"done\"}\n";
    CHECK_THROWS_WITH(readJournal(dir / "j" / "b.jsonl"), Catch::Contains("line 1"));
    sim.stop();
}

namespace {

// Runs anicoat-capture as a child process; kills it after `killAfterMs` (< 0: never). Returns
// the exit status, or -SIGKILL when killed.
int runChild(const std::vector<std::string>& args, int killAfterMs) {
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        std::vector<char*> argv;
        for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        const int devnull = ::open("/dev/null", O_WRONLY);
        ::dup2(devnull, 1);
        ::dup2(devnull, 2);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    const auto t0 = std::chrono::steady_clock::now();
    int status = 0;
    for (;;) {
        const pid_t r = ::waitpid(pid, &status, WNOHANG);
        if (r == pid) break;
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        if ((killAfterMs >= 0 && ms >= killAfterMs) || ms > 120000) {
            ::kill(pid, SIGKILL);
            ::waitpid(pid, &status, 0);
            return -SIGKILL;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

}  // namespace

TEST_CASE("killing the capture process at random points and resuming equals an uninterrupted run",
          "[device][capture][slow]") {
    Simulator sim(simOptions(21));
    sim.start();
    test::TempDir dir("kill");
    const InstrumentSpec spec = defaultInstrument();
    auto args = [&](const fs::path& out, bool resume) {
        std::vector<std::string> a{ANICOAT_CAPTURE_EXE,
                                   "run",
                                   "--port",
                                   sim.portPath(),
                                   "--out",
                                   out.string(),
                                   "--theta-h",
                                   "6:15",
                                   "--theta-d",
                                   "3:30",
                                   "--phi-h",
                                   "6:60",
                                   "--time-scale",
                                   "0.002",
                                   "--reply-timeout-ms",
                                   "60",
                                   "--no-progress"};
        if (resume) a.push_back("--resume");
        return a;
    };
    const auto t0 = std::chrono::steady_clock::now();
    REQUIRE(runChild(args(dir / "whole", false), -1) == 0);
    const double wholeMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

    std::mt19937_64 rng(99);
    int kills = 0, rc = -1;
    for (int round = 0; round < 30 && rc != 0; ++round) {
        const bool resume = fs::exists(dir / "cut" / kCaptureManifest);
        // Kill within the first quarter of a whole run's time for six rounds, then let it finish.
        const int after = round < 6 ? static_cast<int>(20 + rng() % static_cast<std::uint64_t>(0.25 * wholeMs)) : -1;
        rc = runChild(args(dir / "cut", resume), after);
        if (rc == -SIGKILL) ++kills;
    }
    INFO("uninterrupted run " << wholeMs << " ms, " << kills << " kills");
    REQUIRE(rc == 0);
    CHECK(kills >= 3);

    const JournalState a = readJournal(dir / "whole" / kJournalName);
    const JournalState b = readJournal(dir / "cut" / kJournalName);
    CHECK(a.entries.size() == 48);
    REQUIRE(b.entries.size() == 48);  // readJournal rejects duplicates; none missing
    std::set<std::string> keys;
    for (const auto& e : b.entries) keys.insert(e.key);
    CHECK(keys.size() == 48);
    const Coating ca = loadCoating(dir / "whole" / kCoatingSubdir);
    const Coating cb = loadCoating(dir / "cut" / kCoatingSubdir);
    CHECK(ca.anisotropic->values == cb.anisotropic->values);
    REQUIRE(ca.characteristic->images.size() == cb.characteristic->images.size());
    for (std::size_t k = 0; k < ca.characteristic->images.size(); ++k)
        CHECK(ca.characteristic->images[k] == cb.characteristic->images[k]);
    for (std::size_t k = 0; k < ca.anisotropic->actual.size(); ++k) {
        CHECK(ca.anisotropic->actual[k].theta_h == cb.anisotropic->actual[k].theta_h);
        CHECK(ca.anisotropic->actual[k].phi_h == cb.anisotropic->actual[k].phi_h);
    }
    // No stray temporary files: every frame on disk is journaled.
    std::size_t frames = 0;
    for (const auto& f : fs::directory_iterator(dir / "cut" / "frames")) {
        ++frames;
        CHECK(keys.count(f.path().stem().string()) == 1);
    }
    CHECK(frames == 48);
    sim.stop();
}

// --- hostile input and crash safety -------------------------------------------------------------

namespace {

pid_t spawnChild(const std::vector<std::string>& args, const std::string& log) {
    const pid_t pid = ::fork();
    if (pid == 0) {
        std::vector<char*> argv;
        for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(fd, 1);
        ::dup2(fd, 2);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    return pid;
}

int waitChild(pid_t pid) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

std::vector<std::string> captureArgs(const std::string& port, const fs::path& out, bool resume,
                                     const std::string& timeScale = "0.002") {
    std::vector<std::string> a{
        ANICOAT_CAPTURE_EXE, "run",  "--port",  port,   "--out",        out.string(), "--theta-h",          "6:15",
        "--theta-d",         "3:30", "--phi-h", "6:60", "--time-scale", timeScale,    "--reply-timeout-ms", "60",
        "--no-progress"};
    if (resume) a.push_back("--resume");
    return a;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::size_t journaledAcquisitions(const fs::path& dir) {
    try {
        return readJournal(dir / kJournalName).entries.size();
    } catch (const Error&) {
        return 0;
    }
}

void requireSameCoating(const fs::path& a, const fs::path& b) {
    const Coating ca = loadCoating(a);
    const Coating cb = loadCoating(b);
    CHECK(ca.anisotropic->values == cb.anisotropic->values);
    REQUIRE(ca.characteristic->images.size() == cb.characteristic->images.size());
    for (std::size_t k = 0; k < ca.characteristic->images.size(); ++k)
        CHECK(ca.characteristic->images[k] == cb.characteristic->images[k]);
}

}  // namespace

TEST_CASE("a second --resume on a running capture is refused and the folder stays resumable",
          "[device][capture][hostile]") {
    // The first run talks to an instrument 25 times slower than the others, so that it is still
    // going while the second and third start; that it is, is checked.
    SimOptions slow = simOptions(31);
    slow.timeScale = 25 * kTimeScale;
    Simulator sim(slow);
    sim.start();
    test::TempDir dir("lock");
    const pid_t first = spawnChild(captureArgs(sim.portPath(), dir / "cap", false, "0.05"), (dir / "a.log").string());
    const auto t0 = std::chrono::steady_clock::now();
    while (journaledAcquisitions(dir / "cap") < 3 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    REQUIRE(journaledAcquisitions(dir / "cap") >= 3);
    const int second = waitChild(spawnChild(captureArgs(sim.portPath(), dir / "cap", true), (dir / "b.log").string()));
    const std::string secondOut = slurp(dir / "b.log");
    INFO(secondOut);
    CHECK(second == 1);
    CHECK(secondOut.find("in use by another anicoat-capture run") != std::string::npos);
    // A second capture into another folder on the same port is refused by the port lock.
    const int third =
        waitChild(spawnChild(captureArgs(sim.portPath(), dir / "other", false), (dir / "c.log").string()));
    const std::string thirdOut = slurp(dir / "c.log");
    INFO(thirdOut);
    CHECK(third == 1);
    CHECK(thirdOut.find("serial port " + sim.portPath() + ": in use") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "other"));  // a failed start leaves nothing behind
    // Both refusals happened while the first run held its locks.
    int firstStatus = 0;
    REQUIRE(::waitpid(first, &firstStatus, WNOHANG) == 0);
    ::kill(first, SIGKILL);
    waitChild(first);
    sim.stop();
    // Still resumable: no acquisition journaled twice, the resume (on the same instrument at the
    // usual speed) completes.
    Simulator fast(simOptions(31));
    fast.start();
    const int resumed =
        waitChild(spawnChild(captureArgs(fast.portPath(), dir / "cap", true), (dir / "d.log").string()));
    INFO(slurp(dir / "d.log"));
    CHECK(resumed == 0);
    CHECK(readJournal(dir / "cap" / kJournalName).entries.size() == 48);
    fast.stop();
}

TEST_CASE("a journaled tile cut short with its header intact is re-acquired; the result equals an uninterrupted run",
          "[device][capture][hostile]") {
    Simulator sim(simOptions(41));
    sim.start();
    test::TempDir dir("trunc");
    const InstrumentSpec spec = defaultInstrument();
    runCapture(spec, captureOptions(sim.portPath(), dir / "whole"));
    runCapture(spec, captureOptions(sim.portPath(), dir / "cut"));
    const JournalState js = readJournal(dir / "cut" / kJournalName);
    REQUIRE(js.entries.size() == 48);
    // Cut two tiles (one per phase) to 60% of their size: the header stays readable.
    std::vector<std::string> cutKeys;
    for (const JournalEntry& e : {js.entries[3], js.entries.back()}) {
        const fs::path f = dir / "cut" / e.file;
        const auto size = fs::file_size(f);
        fs::resize_file(f, size * 6 / 10);
        CHECK_NOTHROW(readImageHeader(f));
        CHECK_THROWS(readImage(f));
        cutKeys.push_back(e.key);
    }
    CaptureOptions o = captureOptions(sim.portPath(), dir / "cut");
    o.resume = true;
    const CaptureSummary s = runCapture(spec, o);
    CHECK(s.acquiredNow == 2);
    CHECK(s.resumed == 46);
    const JournalState after = readJournal(dir / "cut" / kJournalName);
    CHECK(after.entries.size() == 48);
    requireSameCoating(dir / "whole" / kCoatingSubdir, dir / "cut" / kCoatingSubdir);
    // A later resume finds everything in order.
    const CaptureSummary again = runCapture(spec, o);
    CHECK(again.acquiredNow == 0);
    sim.stop();
}

TEST_CASE("capture paths: bad ports, a mistyped capture.json and a start that failed before acquiring",
          "[device][capture][hostile]") {
    Simulator sim(simOptions(51));
    sim.start();
    test::TempDir dir("paths");
    const InstrumentSpec spec = defaultInstrument();
    std::ofstream(dir / "plain-file") << "x";
    CHECK_THROWS_WITH(runCapture(spec, captureOptions((dir / "plain-file").string(), dir / "a")),
                      Catch::Contains("plain-file") && Catch::Contains("regular file, not a serial port"));
    CHECK_THROWS_WITH(runCapture(spec, captureOptions("/dev/null", dir / "a")),
                      Catch::Contains("/dev/null") && Catch::Contains("not a serial port"));
    CHECK_THROWS_WITH(runCapture(spec, captureOptions((dir / "nothing").string(), dir / "a")),
                      Catch::Contains("nothing") && Catch::Contains("not found"));
    CHECK_FALSE(fs::exists(dir / "a"));  // failed before the first acquisition: nothing left behind

    // An instrument that answers ID and then hangs: the failed start leaves nothing that blocks
    // a fresh run.
    {
        SimOptions so = simOptions(52);
        so.faults.stallAtRequest = 2;
        so.faults.stallMs = 3000.0;
        Simulator idOnly(so);
        idOnly.start();
        CaptureOptions o2 = captureOptions(idOnly.portPath(), dir / "c");
        o2.client.maxTries = 2;  // give up within the stall
        CHECK_THROWS_AS(runCapture(spec, o2), DeviceError);
        CHECK_FALSE(fs::exists(dir / "c"));
        idOnly.stop();
    }
    fs::create_directories(dir / "d");
    {
        SimOptions so = simOptions(53);
        so.faults.stallAtRequest = 2;
        so.faults.stallMs = 3000.0;
        Simulator idOnly(so);
        idOnly.start();
        CaptureOptions o2 = captureOptions(idOnly.portPath(), dir / "d");
        o2.client.maxTries = 2;  // give up within the stall
        CHECK_THROWS_AS(runCapture(spec, o2), DeviceError);
        CHECK(fs::is_empty(dir / "d"));  // an existing folder is kept, but emptied of the start's files
        idOnly.stop();
    }

    // A start that died before its first acquisition (capture.json, no journal) does not block.
    fs::create_directories(dir / "b");
    std::ofstream(dir / "b" / kCaptureManifest) << "{\"format\": 1}";
    const CaptureSummary s = runCapture(spec, captureOptions(sim.portPath(), dir / "b"));
    CHECK(s.acquiredNow == 48);

    // A mistyped grid value in capture.json names the file and the field.
    std::string m = slurp(dir / "b" / kCaptureManifest);
    const auto at = m.find("\"phi_d_deg\": 90.0");
    REQUIRE(at != std::string::npos);
    m.replace(at, 17, "\"phi_d_deg\": \"90\"");
    std::ofstream(dir / "b" / kCaptureManifest) << m;
    CaptureOptions o = captureOptions(sim.portPath(), dir / "b");
    o.resume = true;
    CHECK_THROWS_WITH(runCapture(spec, o), Catch::Contains("capture.json") && Catch::Contains("grid.phi_d_deg") &&
                                               Catch::Contains("is string"));
    // And a capture.json nested 100,000 levels deep is refused before parsing.
    std::ofstream(dir / "b" / kCaptureManifest) << std::string(100000, '[') << std::string(100000, ']');
    CHECK_THROWS_WITH(runCapture(spec, o), Catch::Contains("capture.json") && Catch::Contains("nests deeper"));
    sim.stop();
}

TEST_CASE("anicoat-capture plan: a dense grid plans in bounded memory, an oversized one is refused in one line",
          "[device][hostile]") {
    test::TempDir dir("plan");
    const test::LimitedRun ok =
        test::runLimited({ANICOAT_CAPTURE_EXE, "plan", "--phi-h", "720:0.5", "--out", (dir / "plan.csv").string()},
                         (dir / "a.log").string(), 60.0);
    std::printf("plan --phi-h 720:0.5: exit %d, %.2f s, peak %.0f MB\n", ok.status, ok.wallS, ok.peakRssMb);
    INFO(ok.output.substr(0, 2000));
    CHECK(ok.status == 0);
    CHECK(ok.wallS < 30.0);
    CHECK(ok.peakRssMb < test::kHostilePeakRssMb);
    CHECK(fs::exists(dir / "plan.csv"));
    for (const auto& f : fs::directory_iterator(dir.path()))
        CHECK(f.path().filename().string().find(".tmp-") == std::string::npos);
    for (const std::string& axis : {std::string("3600:0.1"), std::string("900000:0.0001")}) {
        const test::LimitedRun bad =
            test::runLimited({ANICOAT_CAPTURE_EXE, "plan", "--phi-h", axis}, (dir / "b.log").string(), 30.0);
        std::printf("plan --phi-h %s: exit %d, %.2f s, peak %.0f MB\n", axis.c_str(), bad.status, bad.wallS,
                    bad.peakRssMb);
        INFO(bad.output);
        CHECK(bad.status == 1);
        CHECK(test::outputLines(bad.output).size() == 1);
        CHECK(bad.output.find("--phi-h") != std::string::npos);
        CHECK(bad.peakRssMb < test::kHostilePeakRssMb);
    }
    const test::LimitedRun typo =
        test::runLimited({ANICOAT_CAPTURE_EXE, "plan", "--theta-h", "18:5x"}, (dir / "c.log").string(), 30.0);
    CHECK(typo.status == 1);
    CHECK(typo.output.find("--theta-h") != std::string::npos);
}
