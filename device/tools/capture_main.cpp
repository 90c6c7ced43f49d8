// anicoat-capture: lists instrument ports, prints the two-phase acquisition plan, and runs (or
// resumes) a capture into a coating folder.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include <filesystem>
#include <new>
#include <nlohmann/json.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/atomic_file.h"
#include "anicoat/core/util/parameter_flags.h"
#include "anicoat/device/capture.h"
#include "anicoat/device/plan.h"
#include "anicoat/device/serial_transport.h"
#include "anicoat/device/usb_discovery.h"
#include "cli_common.h"

namespace {

using namespace anicoat;
using namespace anicoat::device;

std::string hex4(unsigned v) {
    char b[8];
    std::snprintf(b, sizeof b, "%04x", v);
    return b;
}

std::string hms(double s) {
    if (s < 0) return "--:--:--";
    const long t = std::lround(s);
    char b[32];
    std::snprintf(b, sizeof b, "%02ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
    return b;
}

void progressBar(const CaptureProgress& p, bool tty) {
    static double lastPrint = -1.0;
    const bool end = p.done >= p.total;
    if (!tty && !end && p.elapsedS - lastPrint < 2.0) return;  // a log line every 2 s when not on a terminal
    lastPrint = p.elapsedS;
    const int width = 30;
    const double f = p.total ? double(p.done) / double(p.total) : 0.0;
    const int filled = static_cast<int>(f * width);
    std::string bar(static_cast<std::size_t>(filled), '=');
    if (filled < width) bar += '>';
    bar.resize(width, ' ');
    std::fprintf(stderr, "%s[%s] %zu/%zu %3.0f%%  phase %d  %s  elapsed %s  ETA %s%s", tty ? "\r" : "", bar.c_str(),
                 p.done, p.total, 100.0 * f, p.phase, p.key.c_str(), hms(p.elapsedS).c_str(), hms(p.etaS).c_str(),
                 tty ? "" : "\n");
    std::fflush(stderr);
}

// `ports`: the serial ports with their USB ids and the USB devices with the instrument's ids.
void addPortsCommand(CLI::App& app, const std::string& instrument) {
    auto* ports = app.add_subcommand("ports", "list serial ports with USB ids and USB devices matching the instrument");
    ports->callback([&instrument] {
        const InstrumentSpec spec = tools::instrumentFrom(instrument);
        const auto list = listSerialPorts();
        std::cout << "serial ports (" << list.size() << "):\n";
        for (const auto& p : list) {
            std::cout << "  " << p.name << "  " << p.transport;
            if (p.hasUsbIds) {
                std::cout << "  usb " << hex4(p.vendorId) << ":" << hex4(p.productId);
                if (p.vendorId == spec.usbVendorId && p.productId == spec.usbProductId) std::cout << "  <- instrument";
            }
            if (!p.description.empty()) std::cout << "  " << p.description;
            std::cout << "\n";
        }
        const UsbScan usb = findUsbDevices(spec.usbVendorId, spec.usbProductId);
        if (!usb.available) {
            std::cout << "usb: not available (" << usb.note << ")\n";
        } else {
            std::cout << "usb: " << usb.deviceCount << " devices, " << usb.matches.size() << " match "
                      << hex4(spec.usbVendorId) << ":" << hex4(spec.usbProductId) << " (" << spec.name << ")\n";
            for (const auto& m : usb.matches) std::cout << "  bus " << m.bus << " address " << m.address << "\n";
        }
    });
}

struct PlanArgs {
    tools::GridOptions grid;
    double phiStarDeg = 0.0;
    std::string out;
    bool raster = false;
};

// `plan`: both phases' acquisitions, their counts and durations, optionally written to a file.
void addPlanCommand(CLI::App& app, const std::string& instrument) {
    auto a = std::make_shared<PlanArgs>();
    auto* plan = app.add_subcommand("plan", "print the two-phase plan, its merges and its estimated duration");
    a->grid.add(*plan);
    plan->add_option("--phi-star-deg", a->phiStarDeg,
                     "provisional characteristic azimuth for phase 2 (the capture computes it from phase 1)")
        ->capture_default_str();
    plan->add_option("--out", a->out, "write the plan to this .csv or .json file");
    plan->add_flag("--raster", a->raster, "keep the raster order instead of optimising the motion");
    plan->callback([a, &instrument] {
        const InstrumentSpec spec = tools::instrumentFrom(instrument);
        const AngularGrid grid = a->grid.grid();
        const long k = AngularGrid::findIndex(grid.phi_h, degToRad(a->phiStarDeg), 1e-6);
        if (k < 0)
            throw ValueError("--phi-star-deg " + std::to_string(a->phiStarDeg) +
                             " is not one of the grid's phi_h values");
        PlanOptions po;
        po.optimiseOrder = !a->raster;
        const PhasePlan p1 = planAnisotropicPhase(spec, grid, spec.home(), po);
        const PhasePlan p2 = planCharacteristicPhase(spec, grid, static_cast<std::size_t>(k), p1, po);
        std::cout << "instrument: " << spec.name << "\n";
        std::cout << "phase 1: anisotropic slice, " << p1.acquisitions.size() << " BRDF values (bracket of "
                  << spec.camera.valueBracketMs.size() << " exposures)\n";
        std::cout << "phase 2: characteristic slice at phi* = " << a->phiStarDeg << " deg (provisional), "
                  << p2.acquisitions.size() << " HDR images (bracket of " << spec.camera.imageBracketMs.size() << ")\n";
        std::cout << explainCounts(grid, p1, p2) << explainDurations(p1, p2);
        std::cout << "ordering took " << p1.planningMs + p2.planningMs << " ms\n";
        for (const PhasePlan* p : {&p1, &p2})
            for (const auto& u : p->unreachable)
                std::cout << "unreachable: " << sliceName(u.cell.slice) << " (" << u.cell.ih << ", " << u.cell.j
                          << "): " << u.why << "\n";
        if (!a->out.empty()) {
            if (a->out.size() > 5 && a->out.substr(a->out.size() - 5) == ".json") {
                writeFileAtomic(a->out, planToJson({&p1, &p2}).dump(1) + "\n");
            } else {
                writePlanCsv(a->out, {&p1, &p2});
            }
            std::cout << "plan written to " << a->out << "\n";
        }
    });
}

struct RunArgs {
    CaptureOptions co;
    tools::GridOptions grid;
    std::string outDir;
    long replyMs = 300;
    bool noProgress = false;
    std::string phiRule = azimuthRuleName(kDefaultAzimuthRule);
};

// `run`: a capture (or its resumption) through the serial port, with a progress bar and a summary.
void addRunCommand(CLI::App& app, const std::string& instrument) {
    auto a = std::make_shared<RunArgs>();
    auto* run = app.add_subcommand("run", "run or resume a capture into a folder (its coating/ is the dataset)");
    CaptureOptions& o = a->co;
    a->grid.add(*run);
    run->add_option("--phi-rule", a->phiRule,
                    "how phi* is chosen from the phase-1 data: log-median, or log-mean (the paper's rule); a resumed "
                    "capture keeps the rule its journal records")
        ->capture_default_str();
    run->add_option("--port", o.port, "serial port of the instrument (the simulator prints its path)")->required();
    run->add_option("--out", a->outDir, "capture folder")->required();
    run->add_flag("--resume", o.resume, "continue the capture in --out where it stopped");
    run->add_option("--name", o.name, "coating name")->capture_default_str();
    run->add_option("--time-scale", o.client.timeScale, "the instrument's time scale (the simulator's --time-scale)")
        ->capture_default_str();
    run->add_option("--reply-timeout-ms", a->replyMs, "wait for a reply before retransmitting, ms")
        ->capture_default_str();
    run->add_option("--tries", o.client.maxTries, "transmissions of one request before giving up")
        ->capture_default_str();
    run->add_flag("--no-progress", a->noProgress, "do not print the progress bar");
    run->callback([a, &instrument] {
        const InstrumentSpec spec = tools::instrumentFrom(instrument);
        CaptureOptions& co = a->co;
        co.outDir = a->outDir;
        co.grid = a->grid.grid();
        co.azimuthRule = parseAzimuthRule(a->phiRule);
        co.client.replyTimeout = std::chrono::milliseconds(a->replyMs);
        const bool tty = ::isatty(2);
        if (!a->noProgress) co.onProgress = [tty](const CaptureProgress& p) { progressBar(p, tty); };
        const CaptureSummary s = runCapture(spec, co);
        if (!a->noProgress && tty) std::fprintf(stderr, "\n");
        std::cout << "capture complete: " << s.total << " acquisitions (" << s.acquiredNow << " now, " << s.resumed
                  << " resumed), phi* = " << s.phiStarDeg << " deg\n";
        std::cout << "link: " << s.link.requests << " requests, " << s.link.retransmissions << " retransmissions, "
                  << s.link.timeouts << " timeouts, " << s.link.corruptLines << " damaged lines, " << s.link.resetsSeen
                  << " controller resets, " << s.acquisitionRetries << " acquisition retries\n";
        std::cout << "coating: " << s.coatingDir.string() << "\n";
    });
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"anicoat-capture: two-slice capture of an anisotropic effect coating on a gonioreflectometer"};
    app.require_subcommand(1);
    std::string instrument;
    app.add_option("--instrument", instrument,
                   "instrument JSON (default: the built-in device/instruments/default.json)");
    addPortsCommand(app, instrument);
    addPlanCommand(app, instrument);
    addRunCommand(app, instrument);

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const anicoat::Error& e) {
        if (::isatty(2)) std::fprintf(stderr, "\n");
        // The libraries name their parameters; the user typed flags.
        std::cerr << "anicoat-capture: "
                  << anicoat::renameParameters(e.what(),
                                               {{"outDir", "--out"}, {"port", "--port"}, {"resume", "--resume"}})
                  << "\n";
        return 1;
    } catch (const std::filesystem::filesystem_error& e) {
        std::cerr << "anicoat-capture: " << e.path1().string() << ": " << e.code().message() << "\n";
        return 1;
    } catch (const nlohmann::json::exception& e) {
        std::cerr << "anicoat-capture: a JSON value has the wrong type or is missing: " << e.what() << "\n";
        return 1;
    } catch (const std::bad_alloc&) {
        std::cerr << "anicoat-capture: out of memory: the input asks for more memory than this machine has\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "anicoat-capture: internal error: " << e.what() << "\n";
        return 2;
    }
    return 0;
}
