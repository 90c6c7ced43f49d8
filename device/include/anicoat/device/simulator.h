// A simulated instrument (of any kinematics; the four-axis gonioreflectometer by default) behind a
// pseudo-terminal: it speaks the line protocol, moves its axes with the instrument's motion model
// (time-scalable), reads positions back, and returns bracketed 12-bit exposures of a scene rendered at the true geometry, with noise, clipping and
// injectable faults.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "anicoat/core/geometry/halfdiff.h"
#include "anicoat/device/instrument.h"
#include "anicoat/device/sim_coating.h"

namespace anicoat::device {

struct SimFaults {
    double dropReply = 0.0;                // probability that a reply is never sent
    double corruptReply = 0.0;             // probability that one byte of a reply is altered
    double corruptRequest = 0.0;           // probability that a received request is damaged on the line
    long stallAtRequest = -1;              // the controller hangs at this request (1-based) ...
    double stallMs = 0.0;                  // ... for this long (real milliseconds), losing what arrives
    long resetAtRequest = -1;              // the controller reboots at this request: homing, frames lost
    long unreachableMove = -1;             // this MOVE (1-based) and every later MOVE to the same target
    double unreachableShortfallDeg = 1.5;  // ... stop this far short on this axis
    std::size_t unreachableAxis = 1;       // (1: the four-axis gonio's light azimuth)
    std::uint64_t seed = 7;
    void validate() const;
};

struct SimOptions {
    InstrumentSpec spec;
    double timeScale = 1.0;          // 0.01: motion and exposures run 100 times faster
    int width = 16, height = 16;     // camera tile in pixels
    std::uint64_t seed = 1;          // noise and positioning repeatability
    double repeatabilityDeg = 0.01;  // realised position scatter about the target
    double readNoiseDn = 2.0;        // read noise, DN rms
    double electronsPerDn = 4.0;     // shot noise: variance in DN = signal / electronsPerDn
    SimFaults faults;
    std::string preset = "aligned-gold";  // synthetic coating (core/synth.h) when `scene` is empty
    SceneRenderer scene;                  // overrides the preset
    void validate() const;
};

struct SimCounters {
    std::uint64_t requests = 0, dropped = 0, corruptedReplies = 0, corruptedRequests = 0, resets = 0, stalls = 0;
    std::uint64_t moves = 0, exposures = 0, badLines = 0;
};

class Simulator {
public:
    explicit Simulator(SimOptions options);
    ~Simulator();
    Simulator(const Simulator&) = delete;
    Simulator& operator=(const Simulator&) = delete;

    // The pseudo-terminal's slave path, e.g. /dev/pts/3: what a client opens.
    const std::string& portPath() const;

    // Serves requests on a background thread until stop() or destruction.
    void start();
    void stop();
    // Serves in the calling thread until `stop` becomes true.
    void serve(const std::atomic<bool>& stop);

    SimCounters counters() const;

    // The noiseless BRDF tile the camera would see at these axis positions (ground truth).
    Image groundTruth(const AxisPositions& axes) const;
    // The same for sample-frame directions (light wi, camera wo).
    Image groundTruthAt(const DirectionPair& dirs) const;

private:
    struct State;
    std::unique_ptr<State> m_state;
    std::thread m_thread;
    std::atomic<bool> m_stop{false};
};

}  // namespace anicoat::device
