#include "anicoat/device/capture.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>
#include <nlohmann/json.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/framework/characteristic.h"
#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/dataset/grid_json.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/util/json_limits.h"
#include "anicoat/device/hdr.h"
#include "anicoat/device/kinematics.h"
#include "file_util.h"

namespace anicoat::device {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

void CaptureOptions::validate() const {
    if (outDir.empty()) throw ValueError("capture: no output folder (parameter 'outDir')");
    if (port.empty()) throw ValueError("capture: no serial port (parameter 'port')");
    if (maxAttempts < 1 || maxMoveTries < 1) throw ValueError("capture: attempts must be at least 1");
    grid.validate();
    client.validate();
}

namespace {

json degArray(const AxisPositions& a) {
    json out = json::array();
    for (double v : a) out.push_back(radToDeg(v));
    return out;
}
json hdJson(const HalfDiff& h) {
    return json{radToDeg(h.theta_h), radToDeg(h.phi_h), radToDeg(h.theta_d), radToDeg(h.phi_d)};
}

// A number read from a capture file; the error names the file and the field.
double numberFrom(const json& v, const std::string& where, const std::string& name) {
    if (!v.is_number() || !std::isfinite(v.get<double>()))
        throw FormatError(where + ": " + jsonTypeMessage(name, "a finite number", v));
    return v.get<double>();
}

// Positions of every axis; how many the instrument has is checked against its spec on resume.
AxisPositions axesFrom(const json& j, const std::string& where, const char* field) {
    if (!j.is_array() || j.empty() || j.size() > kMaxAxes)
        throw FormatError(where + ": '" + field + "' must list 1 to " + std::to_string(kMaxAxes) + " axis positions");
    AxisPositions a(j.size());
    for (std::size_t k = 0; k < j.size(); ++k) a[k] = degToRad(numberFrom(j[k], where, "axis " + std::to_string(k)));
    return a;
}

}  // namespace

JournalState readJournal(const fs::path& file) {
    JournalState st;
    std::ifstream in(file, std::ios::binary);
    if (!in) return st;
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::size_t pos = 0, lineNo = 0;
    std::map<std::string, std::size_t> seen;
    while (pos < text.size()) {
        const std::size_t nl = text.find('\n', pos);
        ++lineNo;
        if (nl == std::string::npos) {
            // No newline: the writer died in the middle of this line.
            st.ignoredTail = text.size() - pos;
            break;
        }
        const std::string line = text.substr(pos, nl - pos);
        pos = nl + 1;
        if (line.empty()) continue;
        json j;
        try {
            j = parseJsonBounded(line, "line");
        } catch (const FormatError&) {
            throw FormatError("capture journal " + file.string() + ": line " + std::to_string(lineNo) + " is damaged");
        }
        if (!j.is_object())
            throw FormatError("capture journal " + file.string() + ": line " + std::to_string(lineNo) + " is damaged");
        const std::string ev = j.value("event", std::string());
        const std::string where = "capture journal " + file.string() + " line " + std::to_string(lineNo);
        try {
            if (ev == "acq") {
                JournalEntry e;
                e.key = j.at("key").get<std::string>();
                e.phase = j.at("phase").get<int>();
                e.file = j.at("file").get<std::string>();
                e.axes = axesFrom(j.at("axes_deg"), where, "axes_deg");
                e.planned = axesFrom(j.at("planned_axes_deg"), where, "planned_axes_deg");
                if (e.planned.size() != e.axes.size())
                    throw FormatError(where + ": 'planned_axes_deg' and 'axes_deg' list different numbers of axes");
                const auto& a = j.at("actual_deg");
                e.actual = {degToRad(a.at(0).get<double>()), degToRad(a.at(1).get<double>()),
                            degToRad(a.at(2).get<double>()), degToRad(a.at(3).get<double>())};
                e.value = numberFrom(j.at("value"), where, "value");
                auto it = seen.find(e.key);
                if (it != seen.end()) throw FormatError(where + ": acquisition " + e.key + " is journaled twice");
                seen[e.key] = st.entries.size();
                st.entries.push_back(e);
            } else if (ev == "phase2") {
                st.phiStarIndex = j.at("phi_star_index").get<long>();
                if (j.contains("phi_star_rule")) {
                    try {
                        st.phiStarRule = parseAzimuthRule(j.at("phi_star_rule").get<std::string>());
                    } catch (const ValueError& e) {
                        throw FormatError(where + ": " + e.what());
                    }
                }
            } else if (ev == "done") {
                st.done = true;
            }
        } catch (const json::exception& e) {
            throw FormatError(where + ": " + e.what());
        }
    }
    return st;
}

namespace {

class Runner {
public:
    Runner(const InstrumentSpec& spec, const CaptureOptions& o) : m_spec(spec), m_o(o) {}
    ~Runner() {
        if (m_lockFd >= 0) ::close(m_lockFd);
    }
    Runner(const Runner&) = delete;
    Runner& operator=(const Runner&) = delete;

    CaptureSummary run() {
        lockFolder();
        try {
            return runLocked();
        } catch (...) {
            // A fresh capture that fails before its first acquisition leaves nothing behind that
            // would block a fresh run (a killed one is recognised by its journal instead).
            if (!m_o.resume && m_acquiredNow == 0) removeUnstartedCapture();
            throw;
        }
    }

private:
    // One run per capture folder: a second run (or --resume) on the same folder is refused
    // while the first holds the lock; the kernel drops the lock when the process dies.
    void lockFolder() {
        std::error_code ec;
        if (!fs::is_directory(m_o.outDir, ec)) {
            if (m_o.resume)
                throw IoError("capture folder " + m_o.outDir.string() + ": no " + kCaptureManifest + " to resume from");
            fs::create_directories(m_o.outDir, ec);
            if (ec) throw IoError("cannot create capture folder " + m_o.outDir.string() + ": " + ec.message());
            m_createdDir = true;
        }
        m_lockFd = ::open(m_o.outDir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
        if (m_lockFd < 0)
            throw IoError("capture folder " + m_o.outDir.string() + ": cannot open: " + std::strerror(errno));
        if (::flock(m_lockFd, LOCK_EX | LOCK_NB) != 0) {
            const int err = errno;
            ::close(m_lockFd);
            m_lockFd = -1;
            if (err == EWOULDBLOCK)
                throw IoError("capture folder " + m_o.outDir.string() +
                              " is in use by another anicoat-capture run (locked); wait for it to end, then resume it "
                              "(parameter 'resume')");
            throw IoError("capture folder " + m_o.outDir.string() + ": cannot lock: " + std::strerror(err));
        }
    }

    // True when the folder holds a capture that acquired something (a journal with an entry).
    bool hasAcquisitions() const {
        try {
            return !readJournal(journalPath()).entries.empty();
        } catch (const Error&) {
            return true;  // a damaged journal is not ours to discard
        }
    }

    void removeUnstartedCapture() {
        if (hasAcquisitions()) return;
        std::error_code ec;
        for (const char* f : {kCaptureManifest, kJournalName, "plan-phase1.csv", "plan-phase2.csv"})
            fs::remove(m_o.outDir / f, ec);
        fs::remove(m_o.outDir / "frames", ec);         // only when empty
        if (m_createdDir) fs::remove(m_o.outDir, ec);  // only when empty
    }

    CaptureSummary runLocked() {
        // Connect first, so that a wrong port leaves no half-started capture folder behind.
        m_client = std::make_unique<InstrumentClient>(openSerialTransport(m_o.port, m_spec.baud), m_spec, m_o.client);
        m_client->identify();
        prepareFolder();
        const StatusReport st = m_client->status();
        if (!st.homed) m_client->home();
        m_start = Clock::now();

        const PhasePlan p1 = planAnisotropicPhase(m_spec, m_grid, m_spec.home(), m_o.plan);
        requireComplete(p1);
        writePlanCsv(m_o.outDir / "plan-phase1.csv", {&p1});
        m_total = p1.acquisitions.size() + m_grid.nTheta_h() * (m_grid.nTheta_d() - 1);
        for (const Acquisition& a : p1.acquisitions) acquireOnce(a);

        // φ* from the phase-1 data (Filip et al. 2021, Sec. 6, step 1).
        std::vector<double> aniso(m_grid.nTheta_h() * m_grid.nPhi_h(), 0.0);
        for (const Acquisition& a : p1.acquisitions)
            for (const SliceCell& c : a.cells) aniso[m_grid.anisoIndex(c.ih, c.j)] = m_done.at(a.key()).value;
        // A resumed capture whose phase 2 has begun keeps the rule that chose its φ*.
        const AzimuthRule rule = m_journal.phiStarIndex >= 0 ? m_journal.phiStarRule : m_o.azimuthRule;
        const std::size_t phiStar = characteristicAzimuthIndex(m_grid, aniso, rule);
        if (m_journal.phiStarIndex >= 0 && static_cast<std::size_t>(m_journal.phiStarIndex) != phiStar)
            throw FormatError("capture folder " + m_o.outDir.string() + ": the journal records phi* index " +
                              std::to_string(m_journal.phiStarIndex) + " but its phase-1 data give " +
                              std::to_string(phiStar) + " (rule " + azimuthRuleName(rule) + ")");
        if (m_journal.phiStarIndex < 0) {
            detail::appendLineDurable(journalPath(), json{{"event", "phase2"},
                                                          {"phi_star_index", phiStar},
                                                          {"phi_star_deg", radToDeg(m_grid.phi_h[phiStar])},
                                                          {"phi_star_rule", azimuthRuleName(rule)}}
                                                         .dump());
            m_journal.phiStarIndex = static_cast<long>(phiStar);
            m_journal.phiStarRule = rule;
        }
        const PhasePlan p2 = planCharacteristicPhase(m_spec, m_grid, phiStar, p1, m_o.plan);
        requireComplete(p2);
        writePlanCsv(m_o.outDir / "plan-phase2.csv", {&p2});
        m_total = p1.acquisitions.size() + p2.acquisitions.size();
        for (const Acquisition& a : p2.acquisitions) acquireOnce(a);

        CaptureSummary s;
        s.coatingDir = m_o.outDir / kCoatingSubdir;
        saveCoating(assemble(p1, p2, phiStar), s.coatingDir);
        if (!m_journal.done) detail::appendLineDurable(journalPath(), json{{"event", "done"}}.dump());
        s.acquiredNow = m_acquiredNow;
        s.resumed = m_resumed;
        s.total = m_total;
        s.acquisitionRetries = m_retries;
        s.phiStarIndex = phiStar;
        s.phiStarDeg = radToDeg(m_grid.phi_h[phiStar]);
        s.link = m_client->stats();
        return s;
    }

    fs::path journalPath() const { return m_o.outDir / kJournalName; }

    void prepareFolder() {
        const fs::path manifest = m_o.outDir / kCaptureManifest;
        std::error_code ec;
        if (m_o.resume) {
            if (!fs::is_regular_file(manifest, ec))
                throw IoError("capture folder " + m_o.outDir.string() + ": no " + kCaptureManifest + " to resume from");
            const json j = readJsonFile(manifest);  // depth- and size-bounded
            if (!j.is_object() || !j.contains("grid"))
                throw FormatError(manifest.string() + ": field 'grid' is missing");
            try {
                m_grid = gridFromJson(j["grid"], "grid");
                m_grid.validate();
            } catch (const Error& e) {
                throw FormatError(manifest.string() + ": " + e.what());
            }
            m_name = j.contains("name") && j["name"].is_string() ? j["name"].get<std::string>() : m_o.name;
            if (j.contains("instrument") && j["instrument"] != m_spec.source.json())
                throw ValueError("capture folder " + m_o.outDir.string() +
                                 " was started with a different instrument description");
            // Cut a truncated last journal line so that appends start on a fresh line.
            m_journal = readJournal(journalPath());
            if (m_journal.ignoredTail > 0) {
                const auto size = fs::file_size(journalPath());
                fs::resize_file(journalPath(), size - m_journal.ignoredTail);
            }
            // Every journaled tile is read in full: a tile cut short by a power cut can keep an
            // intact header. An unreadable one is dropped from the journal and acquired again.
            for (const JournalEntry& e : m_journal.entries)
                if (e.axes.size() != m_spec.axisCount())
                    throw FormatError("capture journal " + journalPath().string() + ": acquisition " + e.key +
                                      " records " + std::to_string(e.axes.size()) + " axis positions, instrument '" +
                                      m_spec.name + "' has " + std::to_string(m_spec.axisCount()) + " axes");
            std::set<std::string> bad;
            for (const JournalEntry& e : m_journal.entries) {
                if (!tileIsReadable(m_o.outDir / e.file)) {
                    bad.insert(e.key);
                    continue;
                }
                m_done[e.key] = e;
            }
            if (!bad.empty()) dropFromJournal(bad);
            m_resumed = m_done.size();
            removeDebris();
        } else {
            // A folder whose journal records no acquisition was never started (or failed before
            // its first acquisition): a fresh run takes it over.
            if (hasAcquisitions())
                throw ValueError("capture folder " + m_o.outDir.string() +
                                 " already holds a capture; resume it to continue (parameter 'resume')");
            fs::remove(journalPath(), ec);
            fs::create_directories(m_o.outDir / "frames", ec);
            if (ec) throw IoError("cannot create " + (m_o.outDir / "frames").string() + ": " + ec.message());
            m_grid = m_o.grid;
            m_name = m_o.name;
            json j{{"format", 1}, {"name", m_name}, {"grid", gridToJson(m_grid)}, {"instrument", m_spec.source.json()}};
            detail::writeFileAtomic(manifest, j.dump(2) + "\n");
        }
        fs::create_directories(m_o.outDir / "frames", ec);
    }

    static bool tileIsReadable(const fs::path& f) {
        try {
            const Image img = readImage(f, ImageExpectation{0, 0, ImageFormat::Exr});
            if (img.channels() != 3) return false;
            for (float v : img.values())
                if (!std::isfinite(v)) return false;
            return true;
        } catch (const Error&) {
            return false;
        }
    }

    // Rewrites the journal without the acquisitions in `keys` (atomically: a kill leaves the old
    // or the new journal, both consistent) and removes their tiles.
    void dropFromJournal(const std::set<std::string>& keys) {
        const std::string text = readFileBounded(journalPath());
        std::string kept;
        std::size_t pos = 0;
        while (pos < text.size()) {
            std::size_t nl = text.find('\n', pos);
            if (nl == std::string::npos) break;  // a truncated tail was already cut
            const std::string line = text.substr(pos, nl - pos);
            pos = nl + 1;
            bool drop = false;
            try {
                const json j = parseJsonBounded(line, "line");
                drop = j.is_object() && j.value("event", std::string()) == "acq" && j.contains("key") &&
                       j["key"].is_string() && keys.count(j["key"].get<std::string>());
            } catch (const Error&) {}
            if (!drop) kept += line + "\n";
        }
        detail::writeFileAtomic(journalPath(), kept);
        m_journal = readJournal(journalPath());
        for (const std::string& k : keys) {
            std::error_code ec;
            fs::remove(m_o.outDir / "frames" / (k + ".exr"), ec);
        }
    }

    // A killed run can leave a tile that was written but not journaled, a temporary file of an
    // interrupted write, or a half-saved coating folder; none of them counts, so remove them.
    void removeDebris() {
        std::set<std::string> keep;
        for (const auto& [key, e] : m_done) keep.insert(fs::path(e.file).filename().string());
        std::error_code ec;
        for (const auto& f : fs::directory_iterator(m_o.outDir / "frames", ec))
            if (!keep.count(f.path().filename().string())) fs::remove(f.path(), ec);
        for (const auto& f : fs::directory_iterator(m_o.outDir, ec)) {
            const std::string n = f.path().filename().string();
            // (".coating.old-*" is left to saveCoating, which moves it back if coating/ is missing.)
            if (n.rfind("." + std::string(kCoatingSubdir) + ".saving-", 0) == 0 || n.find(".tmp-") != std::string::npos)
                fs::remove_all(f.path(), ec);
        }
    }

    void requireComplete(const PhasePlan& p) const {
        if (p.unreachable.empty()) return;
        const auto& u = p.unreachable.front();
        throw ValueError("capture plan: " + std::string(sliceName(u.cell.slice)) + " cell (" +
                         std::to_string(u.cell.ih) + ", " + std::to_string(u.cell.j) +
                         ") is unreachable on instrument '" + m_spec.name + "': " + u.why + " (" +
                         std::to_string(p.unreachable.size()) + " cells in all)");
    }

    void report(const Acquisition& a) {
        if (!m_o.onProgress) return;
        CaptureProgress pr;
        pr.done = m_done.size();
        pr.total = std::max(m_total, pr.done);
        pr.phase = a.phase;
        pr.key = a.key();
        pr.elapsedS = std::chrono::duration<double>(Clock::now() - m_start).count();
        if (m_acquiredNow > 0) pr.etaS = pr.elapsedS / double(m_acquiredNow) * double(pr.total - pr.done);
        m_o.onProgress(pr);
    }

    std::string describe(const Acquisition& a) const {
        const auto& n = a.geometry.nominal;
        char b[160];
        std::snprintf(b, sizeof b, "acquisition %s (theta_h %.1f, phi_h %.1f, theta_d %.1f deg)", a.key().c_str(),
                      radToDeg(n.theta_h), radToDeg(n.phi_h), radToDeg(n.theta_d));
        return b;
    }

    AxisPositions moveVerified(const Acquisition& a) {
        const AxisPositions& target = a.geometry.axes;
        AxisPositions got;
        for (int t = 1; t <= m_o.maxMoveTries; ++t) {
            got = m_client->moveAndWait(target);
            if (m_client->withinTolerance(got, target)) return got;
        }
        std::size_t worst = 0;
        for (std::size_t k = 1; k < got.size(); ++k)
            if (std::abs(got[k] - target[k]) > std::abs(got[worst] - target[worst])) worst = k;
        char b[200];
        std::snprintf(b, sizeof b, ": %s stopped at %.3f deg instead of %.3f deg after %d moves (tolerance %.3f deg)",
                      m_spec.axes[worst].name.c_str(), radToDeg(got[worst]), radToDeg(target[worst]), m_o.maxMoveTries,
                      radToDeg(m_spec.positionTolerance));
        throw PositionError("instrument on " + m_o.port + ": " + describe(a) + b);
    }

    void acquireOnce(const Acquisition& a) {
        if (m_done.count(a.key())) return;
        std::string lastError;
        for (int attempt = 1; attempt <= m_o.maxAttempts; ++attempt) {
            if (attempt > 1) {
                ++m_retries;
                // Backoff between acquisition attempts: 50 ms, 100 ms, ... scaled like the instrument.
                std::this_thread::sleep_for(std::chrono::milliseconds(50 << std::min(attempt - 2, 5)));
            }
            const std::size_t resetsBefore = m_client->stats().resetsSeen;
            try {
                const StatusReport st = m_client->status();
                if (!st.homed) m_client->home();
                const AxisPositions readBack = moveVerified(a);
                m_client->light(true);
                std::vector<Frame> frames;
                for (double ms : a.bracketMs) frames.push_back(m_client->expose(ms));
                // The geometry must still hold after the exposures: a controller reset in between
                // loses the homing (and possibly the position).
                const PositionReport after = m_client->position();
                if (!after.homed || after.moving || !m_client->withinTolerance(after.axes, readBack) ||
                    m_client->stats().resetsSeen != resetsBefore) {
                    lastError = "position lost during the exposures";
                    continue;
                }
                finish(a, readBack, frames);
                return;
            } catch (const PositionError&) {
                throw;
            } catch (const InstrumentRefusal& e) {
                lastError = e.what();  // NOTHOMED, NOFRAME, BUSY after a reset or stall: start over
            } catch (const DeviceError& e) {
                lastError = e.what();
                if (attempt == m_o.maxAttempts) break;
            }
        }
        throw DeviceError(describe(a) + " failed after " + std::to_string(m_o.maxAttempts) + " attempts: " + lastError +
                          " (the journal is consistent; fix the instrument and resume it (parameter 'resume'))");
    }

    void finish(const Acquisition& a, const AxisPositions& readBack, const std::vector<Frame>& frames) {
        const DirectionPair dirs = forwardKinematics(m_spec, readBack);
        const HalfDiff actual = actualAngles(dirs, a.geometry.nominal);
        const HdrResult hdr = mergeBracket(frames, m_spec.camera, dirs.wi.z);
        const std::string file = "frames/" + a.key() + ".exr";
        writeExr(m_o.outDir / file, hdr.brdf, PixelStorage::Float);
        detail::syncDirectory(m_o.outDir / "frames");
        JournalEntry e;
        e.key = a.key();
        e.phase = a.phase;
        e.file = file;
        e.axes = readBack;
        e.planned = a.geometry.axes;
        e.actual = actual;
        // The unclipped mean: clipping each black pixel's noise at 0 would bias dark values upwards.
        e.value = std::max(0.0, hdr.meanLuminance());
        json j{{"event", "acq"},
               {"key", e.key},
               {"phase", e.phase},
               {"file", file},
               {"planned_axes_deg", degArray(e.planned)},
               {"axes_deg", degArray(readBack)},
               {"verified", true},
               {"nominal_deg", hdJson(a.geometry.nominal)},
               {"actual_deg", hdJson(actual)},
               {"wi", {dirs.wi.x, dirs.wi.y, dirs.wi.z}},
               {"wo", {dirs.wo.x, dirs.wo.y, dirs.wo.z}},
               {"bracket_ms", a.bracketMs},
               {"clipped_samples", hdr.clippedSamples},
               {"value", e.value}};
        detail::appendLineDurable(journalPath(), j.dump());
        m_done[e.key] = e;
        ++m_acquiredNow;
        report(a);
    }

    Coating assemble(const PhasePlan& p1, const PhasePlan& p2, std::size_t phiStar) {
        Coating c;
        c.name = m_name;
        c.grid = m_grid;
        c.pixelPitchUm = m_spec.camera.pixelPitchUm;
        AnisotropicSlice an;
        an.values.assign(m_grid.nTheta_h() * m_grid.nPhi_h(), 0.0);
        an.actual.assign(an.values.size(), HalfDiff{});
        CharacteristicSlice ch;
        ch.phi_h = m_grid.phi_h[phiStar];
        ch.images.resize(m_grid.nTheta_h() * m_grid.nTheta_d());
        ch.actual.assign(ch.images.size(), HalfDiff{});
        std::map<std::string, Image> cache;
        auto image = [&](const std::string& key) -> const Image& {
            auto it = cache.find(key);
            if (it == cache.end()) it = cache.emplace(key, readImage(m_o.outDir / m_done.at(key).file)).first;
            return it->second;
        };
        auto place = [&](const SliceCell& cell, const std::string& key) {
            const JournalEntry& e = m_done.at(key);
            if (cell.slice == Slice::Anisotropic) {
                an.values[m_grid.anisoIndex(cell.ih, cell.j)] = e.value;
                an.actual[m_grid.anisoIndex(cell.ih, cell.j)] = e.actual;
            } else {
                ch.images[m_grid.charIndex(cell.ih, cell.j)] = image(key);
                ch.actual[m_grid.charIndex(cell.ih, cell.j)] = e.actual;
            }
        };
        for (const PhasePlan* p : {&p1, &p2}) {
            for (const Acquisition& a : p->acquisitions)
                for (const SliceCell& cell : a.cells) place(cell, a.key());
            for (const auto& [cell, key] : p->reused) place(cell, key);
        }
        const Image& first = ch.images.front();
        c.tileWidthPx = first.width();
        c.tileHeightPx = first.height();
        c.anisotropic = std::move(an);
        c.characteristic = std::move(ch);
        c.provenance = {{"source", "anicoat-capture"},
                        {"instrument", m_spec.name},
                        {"phi_star_deg", radToDeg(m_grid.phi_h[phiStar])},
                        {"phi_star_rule", azimuthRuleName(m_journal.phiStarRule)},
                        {"acquisitions", p1.acquisitions.size() + p2.acquisitions.size()},
                        {"min_light_camera_deg", radToDeg(m_spec.minLightCamera)},
                        {"note",
                         "theta_d = 0 is realised at half the minimum light-camera angle; 'actual' angles record "
                         "the verified geometry of every value and image"}};
        return c;
    }

    const InstrumentSpec& m_spec;
    const CaptureOptions& m_o;
    AngularGrid m_grid;
    std::string m_name;
    JournalState m_journal;
    std::map<std::string, JournalEntry> m_done;
    std::unique_ptr<InstrumentClient> m_client;
    Clock::time_point m_start;
    std::size_t m_total = 0, m_acquiredNow = 0, m_resumed = 0, m_retries = 0;
    int m_lockFd = -1;
    bool m_createdDir = false;
};

}  // namespace

CaptureSummary runCapture(const InstrumentSpec& spec, const CaptureOptions& options) {
    options.validate();
    Runner r(spec, options);
    return r.run();
}

}  // namespace anicoat::device
