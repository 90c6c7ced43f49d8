// The capture scheduler: runs the two-phase plan on the instrument, verifies every position
// before it triggers, merges brackets into HDR, writes each acquisition atomically and journals
// it, resumes an interrupted capture without repeating or losing acquisitions, and finally writes
// the coating in the dataset format (saveCoating).
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>

#include "anicoat/core/framework/characteristic.h"
#include "anicoat/core/geometry/grid.h"
#include "anicoat/device/instrument.h"
#include "anicoat/device/instrument_client.h"
#include "anicoat/device/plan.h"

namespace anicoat::device {

// A commanded position the axes never reached, after repeated moves: not retried further.
class PositionError : public DeviceError {
public:
    using DeviceError::DeviceError;
};

struct CaptureProgress {
    std::size_t done = 0;   // acquisitions finished, resumed ones included
    std::size_t total = 0;  // expected acquisitions (phase 2's exact count once φ* is known)
    int phase = 1;
    std::string key;        // the acquisition just finished
    double elapsedS = 0.0;  // of this run
    double etaS = -1.0;     // remaining, from this run's rate; -1 before the first one
};

struct CaptureOptions {
    std::filesystem::path outDir;
    std::string port;
    bool resume = false;
    AngularGrid grid = AngularGrid::paperDefault();  // a new capture's grid (a resumed one keeps its own)
    std::string name = "captured";
    ClientOptions client;
    PlanOptions plan;
    int maxAttempts = 5;   // per acquisition, for recoverable faults (reset, lost frame, ...)
    int maxMoveTries = 3;  // moves to one target before the position counts as unreachable
    // How φ* is chosen from the phase-1 data (characteristic.h; LogMean is the paper's rule). A
    // resumed capture keeps the rule its journal records (log-mean when it records none).
    AzimuthRule azimuthRule = kDefaultAzimuthRule;
    std::function<void(const CaptureProgress&)> onProgress;
    void validate() const;
};

struct CaptureSummary {
    std::size_t acquiredNow = 0;  // in this run
    std::size_t resumed = 0;      // found complete in the journal
    std::size_t total = 0;
    std::size_t acquisitionRetries = 0;
    std::size_t phiStarIndex = 0;
    double phiStarDeg = 0.0;
    ClientStats link;
    std::filesystem::path coatingDir;
};

// Capture folder layout (docs/capture.md): capture.json, journal.jsonl, plan-phase1.csv,
// plan-phase2.csv, frames/<key>.exr and, when finished, coating/ (the dataset).
inline constexpr const char* kCaptureManifest = "capture.json";
inline constexpr const char* kJournalName = "journal.jsonl";
inline constexpr const char* kCoatingSubdir = "coating";

CaptureSummary runCapture(const InstrumentSpec& spec, const CaptureOptions& options);

// One journal record of a finished acquisition, as read back.
struct JournalEntry {
    std::string key;
    int phase = 1;
    std::string file;
    AxisPositions axes{};     // read-back (verified) positions
    AxisPositions planned{};  // commanded positions
    HalfDiff actual;
    double value = 0.0;  // mean luminance of the HDR tile, 1/sr
};

// Reads the journal: finished acquisitions in order and the recorded φ* index (or -1). A
// truncated last line (a killed writer) is ignored; damage elsewhere throws FormatError.
struct JournalState {
    std::vector<JournalEntry> entries;
    long phiStarIndex = -1;
    // The rule that chose it ("phi_star_rule"; journals written before the rule was recorded
    // used the paper's log-mean rule).
    AzimuthRule phiStarRule = AzimuthRule::LogMean;
    bool done = false;
    std::size_t ignoredTail = 0;  // bytes of a truncated last line
};
JournalState readJournal(const std::filesystem::path& file);

}  // namespace anicoat::device
