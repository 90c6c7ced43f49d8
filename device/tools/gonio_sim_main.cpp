// anicoat-gonio-sim: a simulated instrument (any kinematics) on a pseudo-terminal. Prints the port path
// on the first line of stdout and serves until SIGINT or SIGTERM.
#include <csignal>
#include <cstdio>
#include <iostream>

#include "anicoat/device/simulator.h"
#include "cli_common.h"

namespace {
std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
    using namespace anicoat::device;
    CLI::App app{
        "anicoat-gonio-sim: a simulated instrument (by default the four-axis gonioreflectometer) on a "
        "pseudo-terminal"};
    std::string instrument;
    SimOptions o;
    int tile = 16;
    app.add_option("--instrument", instrument,
                   "instrument JSON (default: the built-in device/instruments/default.json)");
    app.add_option("--time-scale", o.timeScale, "real seconds per instrument second (0.01 = 100x faster)")
        ->capture_default_str();
    app.add_option("--tile", tile, "camera tile size in pixels (square)")->capture_default_str();
    app.add_option("--preset", o.preset, "synthetic coating preset the camera sees (anicoat synth presets)")
        ->capture_default_str();
    app.add_option("--seed", o.seed, "seed of the coating, noise and repeatability")->capture_default_str();
    app.add_option("--repeatability-deg", o.repeatabilityDeg, "positioning scatter about the target, degrees")
        ->capture_default_str();
    app.add_option("--drop", o.faults.dropReply, "probability that a reply is dropped")->capture_default_str();
    app.add_option("--corrupt", o.faults.corruptReply, "probability that a reply line is corrupted")
        ->capture_default_str();
    app.add_option("--corrupt-requests", o.faults.corruptRequest, "probability that a request arrives damaged")
        ->capture_default_str();
    app.add_option("--stall-at", o.faults.stallAtRequest, "the controller hangs at this request number (1-based)");
    app.add_option("--stall-ms", o.faults.stallMs, "length of the hang, milliseconds")->capture_default_str();
    app.add_option("--reset-at", o.faults.resetAtRequest, "the controller reboots at this request number (1-based)");
    app.add_option("--unreachable-move", o.faults.unreachableMove,
                   "this MOVE (1-based) and later moves to its target stop short");
    app.add_option("--fault-seed", o.faults.seed, "seed of the fault injection")->capture_default_str();
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    try {
        o.spec = tools::instrumentFrom(instrument);
        o.width = o.height = tile;
        Simulator sim(o);
        std::signal(SIGINT, onSignal);
        std::signal(SIGTERM, onSignal);
        std::cout << sim.portPath() << std::endl;
        std::cerr << "anicoat-gonio-sim: " << o.spec.name << " on " << sim.portPath() << " (time scale " << o.timeScale
                  << ")\n";
        sim.serve(g_stop);
        const SimCounters c = sim.counters();
        std::cerr << "anicoat-gonio-sim: " << c.requests << " requests, " << c.moves << " moves, " << c.exposures
                  << " exposures, " << c.dropped << " dropped, " << c.corruptedReplies << " corrupted replies, "
                  << c.resets << " resets\n";
    } catch (const anicoat::Error& e) {
        std::cerr << "anicoat-gonio-sim: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
