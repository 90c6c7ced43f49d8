#include "anicoat/device/simulator.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <random>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "anicoat/device/kinematics.h"
#include "anicoat/device/protocol.h"

namespace anicoat::device {

namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

void SimFaults::validate() const {
    for (double p : {dropReply, corruptReply, corruptRequest})
        if (!(p >= 0.0 && p < 1.0)) throw ValueError("simulator: fault probabilities must be in [0, 1)");
    if (stallMs < 0.0) throw ValueError("simulator: stall duration must not be negative");
    if (!(unreachableShortfallDeg > 0.0)) throw ValueError("simulator: unreachable shortfall must be positive");
}

void SimOptions::validate() const {
    spec.validate();
    faults.validate();
    if (faults.unreachableAxis >= spec.axisCount())
        throw ValueError("simulator: fault axis " + std::to_string(faults.unreachableAxis) +
                         " is outside the instrument's " + std::to_string(spec.axisCount()) + " axes");
    if (!(timeScale > 0.0 && timeScale <= 100.0)) throw ValueError("simulator: time scale must be in (0, 100]");
    if (width < 1 || height < 1 || width > 4096 || height > 4096)
        throw ValueError("simulator: tile size must be 1..4096");
    if (!(repeatabilityDeg >= 0.0)) throw ValueError("simulator: repeatability must not be negative");
    if (!(readNoiseDn >= 0.0) || !(electronsPerDn > 0.0)) throw ValueError("simulator: bad noise parameters");
}

namespace {

std::uint64_t splitmix(std::uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

std::uint64_t hashString(const std::string& s, std::uint64_t seed) {
    std::uint64_t h = 1469598103934665603ull ^ splitmix(seed);
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    return splitmix(h);
}

// Chunks of 384 samples: 768 bytes, 1024 base64 characters, well under the 4096-byte line limit.
constexpr std::size_t kChunkSamples = 384;

struct StoredFrame {
    int width = 0, height = 0, channels = 3, bits = 12;
    std::vector<std::uint16_t> samples;
};

// Replies to request m: OK with its arguments, ERR with a code and an optional text.
Message okReply(const Message& m, std::vector<std::string> args = {}) { return Message{m.seq, "OK", std::move(args)}; }

Message errReply(const Message& m, const std::string& code, const std::string& text = "") {
    std::vector<std::string> a{code};
    if (!text.empty()) a.push_back(text);
    return Message{m.seq, "ERR", a};
}

}  // namespace

struct Simulator::State {
    SimOptions opt;
    SceneRenderer scene;
    int master = -1, slave = -1;
    std::string path;
    LineAssembler lines;

    std::uint64_t boot = 1;
    bool homed = false, homing = false, light = false;
    AxisPositions from{}, to{};
    Clock::time_point moveStart{};
    double moveDurationS = 0.0;  // model seconds including settle

    std::map<std::uint64_t, StoredFrame> frames;
    std::uint64_t nextFrame = 1;

    std::string lastRequest, lastReply;
    std::mt19937_64 faultRng;
    std::string unreachableTarget;
    Clock::time_point stallUntil{};

    mutable std::mutex mutex;  // guards counters
    SimCounters counters;
    std::map<std::string, Image> renderCache;

    double elapsedModelS() const {
        return std::chrono::duration<double>(Clock::now() - moveStart).count() / opt.timeScale;
    }
    bool moving() const { return elapsedModelS() < moveDurationS; }
    AxisPositions current() const {
        const double t = elapsedModelS();
        AxisPositions p(from.size());
        for (std::size_t k = 0; k < p.size(); ++k) p[k] = axisPositionAt(opt.spec.axes[k], from[k], to[k], t);
        return p;
    }
    void startMove(const AxisPositions& target) {
        from = current();
        to = target;
        moveStart = Clock::now();
        moveDurationS = moveTimeS(opt.spec, from, to);
    }

    void bump(std::uint64_t SimCounters::*field) {
        std::lock_guard<std::mutex> g(mutex);
        ++(counters.*field);
    }

    void writeRaw(const std::string& line) {
        std::size_t done = 0;
        while (done < line.size()) {
            const ssize_t n = ::write(master, line.data() + done, line.size() - done);
            if (n < 0) {
                if (errno == EINTR) continue;
                if (errno == EAGAIN) {
                    pollfd p{master, POLLOUT, 0};
                    if (::poll(&p, 1, 200) <= 0) return;  // nobody reads: the line is lost, as on a wire
                    continue;
                }
                return;
            }
            done += static_cast<std::size_t>(n);
        }
    }

    void sendWithFaults(const std::string& line) {
        std::uniform_real_distribution<double> u(0.0, 1.0);
        if (u(faultRng) < opt.faults.dropReply) {
            bump(&SimCounters::dropped);
            return;
        }
        if (u(faultRng) < opt.faults.corruptReply && line.size() > 1) {
            std::string bad = line;
            const std::size_t pos = std::uniform_int_distribution<std::size_t>(0, bad.size() - 2)(faultRng);
            bad[pos] = static_cast<char>(bad[pos] ^ (1 << std::uniform_int_distribution<int>(0, 6)(faultRng)));
            if (bad[pos] == '\n') bad[pos] = '#';
            bump(&SimCounters::corruptedReplies);
            writeRaw(bad);
            return;
        }
        writeRaw(line);
    }

    void reset() {
        const AxisPositions here = current();
        from = to = here;
        moveDurationS = 0.0;
        ++boot;
        homed = homing = light = false;
        frames.clear();
        lastRequest.clear();
        lastReply.clear();
        bump(&SimCounters::resets);
        writeRaw(encodeLine({0, "EVT", {"RESET", "boot=" + std::to_string(boot)}}));
    }

    AxisPositions jitter(const AxisPositions& target, const std::string& key) const {
        AxisPositions p = target;
        std::mt19937_64 rng(hashString(key, opt.seed));
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        for (std::size_t k = 0; k < p.size(); ++k)
            p[k] =
                std::clamp(p[k] + degToRad(opt.repeatabilityDeg) * u(rng), opt.spec.axes[k].min, opt.spec.axes[k].max);
        return p;
    }

    static std::string posKey(const AxisPositions& p) {
        std::string s;
        for (double v : p) {
            char b[32];
            std::snprintf(b, sizeof b, "%.4f ", radToDeg(v));
            s += b;
        }
        return s;
    }

    const Image& render(const AxisPositions& p) {
        const std::string key = posKey(p);
        auto it = renderCache.find(key);
        if (it != renderCache.end()) return it->second;
        if (renderCache.size() > 64) renderCache.clear();
        const DirectionPair d = forwardKinematics(opt.spec, p);
        Image img = scene(d.wi, d.wo);
        ANICOAT_CHECK(img.width() == opt.width && img.height() == opt.height && img.channels() == 3,
                      "simulator scene returned a tile of the wrong size");
        return renderCache.emplace(key, std::move(img)).first->second;
    }

    // One request's reply; a word the instrument does not know is ERR UNKNOWN.
    Message execute(const Message& m) {
        const std::string& w = m.word;
        if (w == "ID") return okReply(m, {"anicoat-gonio-sim", "1.0", "serial=SIM" + std::to_string(opt.seed)});
        if (w == "STATUS") return status(m);
        if (w == "POS") return position(m);
        if (w == "HOME") return homeAxes(m);
        if (w == "MOVE") return moveAxes(m);
        if (w == "LIGHT") return switchLight(m);
        if (w == "EXPOSE") return expose(m);
        if (w == "READ") return readChunk(m);
        return errReply(m, "UNKNOWN", w.substr(0, 16));
    }

    const char* motionState() const { return moving() ? (homing ? "HOMING" : "MOVING") : "IDLE"; }

    Message status(const Message& m) const {
        return okReply(m, {"boot=" + std::to_string(boot), std::string("state=") + motionState(),
                           std::string("homed=") + (homed ? "1" : "0"), std::string("light=") + (light ? "1" : "0"),
                           "frames=" + std::to_string(frames.size())});
    }

    Message position(const Message& m) const {
        const AxisPositions p = current();
        std::vector<std::string> a;
        for (double v : p) {
            char b[32];
            std::snprintf(b, sizeof b, "%.4f", radToDeg(v));
            a.push_back(b);
        }
        a.push_back(motionState());
        a.push_back(homed ? "1" : "0");
        return okReply(m, a);
    }

    Message homeAxes(const Message& m) {
        if (!m.args.empty()) return errReply(m, "ARG", "HOME_takes_no_arguments");
        if (moving()) return errReply(m, "BUSY");
        startMove(opt.spec.home());
        homing = true;
        homed = true;
        return okReply(m);
    }

    // MOVE: checks the target, then starts a move to it with the repeatability's jitter (and the
    // unreachable-target fault's shortfall); the reply is the move's duration in ms.
    Message moveAxes(const Message& m) {
        const std::size_t n = opt.spec.axisCount();
        if (m.args.size() != n) return errReply(m, "ARG", "MOVE_needs_" + std::to_string(n) + "_positions");
        if (!homed) return errReply(m, "NOTHOMED");
        if (moving()) return errReply(m, "BUSY");
        AxisPositions target(n);
        std::string key;
        for (std::size_t k = 0; k < n; ++k) {
            const AxisSpec& axis = opt.spec.axes[k];
            double d = 0;
            if (!parseDouble(m.args[k], d)) return errReply(m, "ARG", "bad_number_for_" + axis.name);
            target[k] = degToRad(d);
            if (target[k] < axis.min - 1e-9 || target[k] > axis.max + 1e-9) return errReply(m, "LIMIT", axis.name);
            key += m.args[k] + " ";
        }
        bump(&SimCounters::moves);
        std::uint64_t moveNo;
        {
            std::lock_guard<std::mutex> g(mutex);
            moveNo = counters.moves;
        }
        if (opt.faults.unreachableMove > 0 && static_cast<long>(moveNo) == opt.faults.unreachableMove)
            unreachableTarget = key;
        AxisPositions realised = jitter(target, key);
        if (!unreachableTarget.empty() && key == unreachableTarget) {
            const std::size_t k = opt.faults.unreachableAxis;
            const AxisSpec& axis = opt.spec.axes[k];
            const double shortfall = degToRad(opt.faults.unreachableShortfallDeg);
            realised[k] = realised[k] - shortfall >= axis.min ? realised[k] - shortfall : realised[k] + shortfall;
        }
        homing = false;
        startMove(realised);
        char b[32];
        std::snprintf(b, sizeof b, "%.0f", moveDurationS * 1e3);
        return okReply(m, {b});
    }

    Message switchLight(const Message& m) {
        if (m.args.size() != 1 || (m.args[0] != "ON" && m.args[0] != "OFF"))
            return errReply(m, "ARG", "LIGHT_ON_or_OFF");
        light = m.args[0] == "ON";
        return okReply(m);
    }

    // EXPOSE: waits out the exposure and readout, stores the frame and replies with its id, size
    // and chunk count.
    Message expose(const Message& m) {
        double ms = 0;
        if (m.args.size() != 1 || !parseDouble(m.args[0], ms) || !(ms > 0.0 && ms <= 1e5))
            return errReply(m, "ARG", "exposure_ms");
        if (!homed) return errReply(m, "NOTHOMED");
        if (moving()) return errReply(m, "BUSY");
        bump(&SimCounters::exposures);
        std::this_thread::sleep_for(
            std::chrono::duration<double>((ms + opt.spec.camera.readoutMs) * 1e-3 * opt.timeScale));
        StoredFrame f = frameAt(current(), ms, m.args[0]);
        const std::uint64_t id = nextFrame++;
        const std::size_t chunks = (f.samples.size() + kChunkSamples - 1) / kChunkSamples;
        frames[id] = std::move(f);
        while (frames.size() > 16) frames.erase(frames.begin());
        return okReply(m, {std::to_string(id), std::to_string(opt.width), std::to_string(opt.height), "3",
                           std::to_string(opt.spec.camera.bits), std::to_string(chunks)});
    }

    // The camera's frame at positions p for an exposure of `ms` (written `msText` in the request):
    // the scene's BRDF times cos(theta_i) in DN, with shot and read noise, clipped at full scale.
    StoredFrame frameAt(const AxisPositions& p, double ms, const std::string& msText) {
        StoredFrame f;
        f.width = opt.width;
        f.height = opt.height;
        f.bits = opt.spec.camera.bits;
        const double full = opt.spec.camera.fullScaleDn();
        f.samples.resize(static_cast<std::size_t>(f.width) * f.height * 3);
        const Image& brdf = render(p);
        const double cosTheta_i = std::max(0.0, forwardKinematics(opt.spec, p).wi.z);
        // Noise depends only on the position and exposure, so that a repeated acquisition
        // returns the same frame (what makes resumed and uninterrupted captures comparable).
        std::mt19937_64 rng(hashString(posKey(p) + "|" + msText, opt.seed));
        std::normal_distribution<double> n01(0.0, 1.0);
        for (std::size_t k = 0; k < f.samples.size(); ++k) {
            const double signal = light ? brdf.values()[k] * cosTheta_i * opt.spec.camera.dnPerRadianceMs * ms : 0.0;
            const double sd = std::sqrt(signal / opt.electronsPerDn + opt.readNoiseDn * opt.readNoiseDn);
            const double dn = opt.spec.camera.blackLevelDn + signal + sd * n01(rng);
            f.samples[k] = static_cast<std::uint16_t>(std::clamp(std::round(dn), 0.0, full));
        }
        return f;
    }

    // READ FRAME CHUNK: one chunk of a stored frame's samples, little-endian, in base64.
    Message readChunk(const Message& m) const {
        std::uint64_t id = 0, k = 0;
        if (m.args.size() != 2 || !parseUnsigned(m.args[0], id) || !parseUnsigned(m.args[1], k))
            return errReply(m, "ARG", "READ_frame_chunk");
        auto it = frames.find(id);
        if (it == frames.end()) return errReply(m, "NOFRAME");
        const auto& s = it->second.samples;
        const std::size_t begin = k * kChunkSamples;
        if (begin >= s.size()) return errReply(m, "ARG", "chunk_out_of_range");
        const std::size_t end = std::min(s.size(), begin + kChunkSamples);
        std::vector<std::uint8_t> bytes;
        for (std::size_t q = begin; q < end; ++q) {
            bytes.push_back(static_cast<std::uint8_t>(s[q] & 0xFF));
            bytes.push_back(static_cast<std::uint8_t>(s[q] >> 8));
        }
        return okReply(m, {m.args[0], m.args[1], base64Encode(bytes.data(), bytes.size())});
    }

    void handleLine(const std::string& raw) {
        const ParseResult r = parseLine(raw);
        if (r.status == ParseStatus::Empty) return;
        std::uniform_real_distribution<double> u(0.0, 1.0);
        const bool damaged = r.status == ParseStatus::Ok && u(faultRng) < opt.faults.corruptRequest;
        if (r.status != ParseStatus::Ok || damaged) {
            bump(damaged ? &SimCounters::corruptedRequests : &SimCounters::badLines);
            writeRaw(encodeLine({0, "ERR", {"CRC"}}));
            return;
        }
        std::uint64_t n;
        {
            std::lock_guard<std::mutex> g(mutex);
            n = ++counters.requests;
        }
        if (Clock::now() < stallUntil) return;  // hung controller: the request is lost
        if (opt.faults.stallAtRequest > 0 && static_cast<long>(n) == opt.faults.stallAtRequest) {
            bump(&SimCounters::stalls);
            stallUntil = Clock::now() + std::chrono::microseconds(static_cast<long>(opt.faults.stallMs * 1e3));
            return;
        }
        if (opt.faults.resetAtRequest > 0 && static_cast<long>(n) == opt.faults.resetAtRequest) {
            reset();
            return;
        }
        if (!lastReply.empty() && raw == lastRequest) {
            sendWithFaults(lastReply);  // a retransmission: answer again, do not act twice
            return;
        }
        const std::string reply = encodeLine(execute(r.message));
        lastRequest = raw;
        lastReply = reply;
        sendWithFaults(reply);
    }
};

Simulator::Simulator(SimOptions options) : m_state(std::make_unique<State>()) {
    options.validate();
    State& s = *m_state;
    s.opt = std::move(options);
    s.scene = s.opt.scene
                  ? s.opt.scene
                  : makeSynthScene(s.opt.preset, s.opt.width, s.opt.height, s.opt.spec.camera.pixelPitchUm, s.opt.seed);
    s.faultRng.seed(s.opt.faults.seed);
    s.from = s.to = s.opt.spec.home();
    s.master = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (s.master < 0) throw DeviceError(std::string("simulator: posix_openpt failed: ") + std::strerror(errno));
    char name[128];
    if (::grantpt(s.master) != 0 || ::unlockpt(s.master) != 0 || ::ptsname_r(s.master, name, sizeof name) != 0) {
        ::close(s.master);
        throw DeviceError(std::string("simulator: cannot set up the pseudo-terminal: ") + std::strerror(errno));
    }
    s.path = name;
    ::fcntl(s.master, F_SETFL, ::fcntl(s.master, F_GETFL) | O_NONBLOCK);
    ::fcntl(s.master, F_SETFD, FD_CLOEXEC);
    // Keep one slave descriptor open so that the line stays up between clients, and put the line
    // in raw mode before any client opens it.
    s.slave = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (s.slave < 0) {
        ::close(s.master);
        throw DeviceError("simulator: cannot open " + s.path + ": " + std::strerror(errno));
    }
    termios t{};
    ::tcgetattr(s.slave, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(s.slave, TCSANOW, &t);
}

Simulator::~Simulator() {
    stop();
    if (m_state->slave >= 0) ::close(m_state->slave);
    if (m_state->master >= 0) ::close(m_state->master);
}

const std::string& Simulator::portPath() const { return m_state->path; }

void Simulator::start() {
    if (m_thread.joinable()) return;
    m_stop = false;
    m_thread = std::thread([this] { serve(m_stop); });
}

void Simulator::stop() {
    m_stop = true;
    if (m_thread.joinable()) m_thread.join();
}

void Simulator::serve(const std::atomic<bool>& stop) {
    State& s = *m_state;
    char buf[4096];
    while (!stop.load()) {
        pollfd p{s.master, POLLIN, 0};
        const int pr = ::poll(&p, 1, 20);
        if (pr <= 0) continue;
        const ssize_t n = ::read(s.master, buf, sizeof buf);
        if (n <= 0) continue;
        s.lines.feed(buf, static_cast<std::size_t>(n));
        while (auto line = s.lines.next()) s.handleLine(*line);
    }
}

SimCounters Simulator::counters() const {
    std::lock_guard<std::mutex> g(m_state->mutex);
    return m_state->counters;
}

Image Simulator::groundTruth(const AxisPositions& axes) const {
    const DirectionPair d = forwardKinematics(m_state->opt.spec, axes);
    return groundTruthAt(d);
}

Image Simulator::groundTruthAt(const DirectionPair& dirs) const { return m_state->scene(dirs.wi, dirs.wo); }

}  // namespace anicoat::device
