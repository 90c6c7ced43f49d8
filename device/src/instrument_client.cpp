#include "anicoat/device/instrument_client.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <thread>

#include "anicoat/core/geometry/angles.h"

namespace anicoat::device {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

void ClientOptions::validate() const {
    if (replyTimeout.count() <= 0) throw ValueError("client: reply timeout must be positive");
    if (maxTries < 1) throw ValueError("client: maxTries must be at least 1");
    if (!(timeScale > 0.0)) throw ValueError("client: time scale must be positive");
}

std::string formatDeg(double rad) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4f", radToDeg(rad));
    return b;
}

InstrumentClient::InstrumentClient(std::unique_ptr<LineTransport> transport, InstrumentSpec spec, ClientOptions options)
    : m_transport(std::move(transport)), m_spec(std::move(spec)), m_options(options) {
    m_options.validate();
    // Start at a different sequence number in every process, so that a request of a new client
    // never matches the instrument's cached last request of a killed one.
    const auto seed =
        static_cast<std::uint64_t>(Clock::now().time_since_epoch().count()) ^ (std::uint64_t(::getpid()) << 32);
    m_seq = static_cast<std::uint32_t>(seed % 60000) + 1;
    m_transport->discardInput();
}

std::vector<std::string> InstrumentClient::request(const std::string& word, const std::vector<std::string>& args,
                                                   milliseconds extraWait) {
    m_seq = m_seq >= 65535 ? 1 : m_seq + 1;
    Message m{m_seq, word, args};
    const std::string line = encodeLine(m);
    ++m_stats.requests;
    milliseconds backoff = m_options.backoffStart;
    for (int attempt = 1; attempt <= m_options.maxTries; ++attempt) {
        if (attempt > 1) ++m_stats.retransmissions;
        m_transport->writeLine(line);
        const auto deadline = Clock::now() + m_options.replyTimeout + extraWait;
        bool retransmitNow = false;
        while (!retransmitNow) {
            const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now());
            if (left.count() <= 0) {
                ++m_stats.timeouts;
                break;
            }
            const auto got = m_transport->readLine(left);
            if (!got) {
                ++m_stats.timeouts;
                break;
            }
            const ParseResult r = parseLine(*got);
            if (r.status == ParseStatus::Empty) continue;
            if (r.status != ParseStatus::Ok) {
                // A damaged line may have been our reply: ask again at once (the instrument
                // answers a repeated sequence number from its cache without acting twice).
                ++m_stats.corruptLines;
                retransmitNow = true;
                break;
            }
            const Message& rep = r.message;
            if (rep.seq == 0) {
                if (rep.word == "EVT" && !rep.args.empty() && rep.args[0] == "RESET") ++m_stats.resetsSeen;
                if (rep.word == "ERR" && !rep.args.empty() && rep.args[0] == "CRC") retransmitNow = true;
                continue;
            }
            if (rep.seq != m_seq) {
                ++m_stats.staleReplies;
                continue;
            }
            if (rep.word == "OK") return rep.args;
            if (rep.word == "ERR") {
                ++m_stats.refusals;
                const std::string code = rep.args.empty() ? "UNKNOWN" : rep.args[0];
                std::string text;
                for (std::size_t k = 1; k < rep.args.size(); ++k) text += (k > 1 ? " " : "") + rep.args[k];
                throw InstrumentRefusal("instrument on " + portName() + " refused '" + word + "': " + code +
                                            (text.empty() ? "" : " (" + text + ")"),
                                        code);
            }
            ++m_stats.corruptLines;  // a well-formed line with a word that is no reply
        }
        std::this_thread::sleep_for(backoff);
        backoff = std::min(backoff * 2, m_options.backoffMax);
    }
    throw DeviceError("instrument on " + portName() + ": no valid reply to '" + word + "' after " +
                      std::to_string(m_options.maxTries) + " tries (" + std::to_string(m_stats.timeouts) +
                      " timeouts, " + std::to_string(m_stats.corruptLines) + " damaged lines so far)");
}

std::string InstrumentClient::identify() {
    const auto a = request("ID");
    std::string s;
    for (const auto& x : a) s += (s.empty() ? "" : " ") + x;
    return s;
}

namespace {
bool keyValue(const std::string& arg, const char* key, std::string& value) {
    const std::string k = std::string(key) + "=";
    if (arg.rfind(k, 0) != 0) return false;
    value = arg.substr(k.size());
    return true;
}
}  // namespace

StatusReport InstrumentClient::status() {
    const auto a = request("STATUS");
    StatusReport s;
    for (const auto& x : a) {
        std::string v;
        std::uint64_t u = 0;
        if (keyValue(x, "boot", v) && parseUnsigned(v, u)) s.boot = u;
        if (keyValue(x, "homed", v)) s.homed = v == "1";
        if (keyValue(x, "light", v)) s.light = v == "1";
        if (keyValue(x, "state", v)) s.state = v;
    }
    return s;
}

PositionReport InstrumentClient::position() {
    const auto a = request("POS");
    const std::size_t n = m_spec.axisCount();  // the positions, then the state and the homed flag
    if (a.size() != n + 2)
        throw DeviceError("instrument on " + portName() + ": POS reply has " + std::to_string(a.size()) +
                          " fields, expected " + std::to_string(n + 2));
    PositionReport p;
    p.axes = AxisPositions(n);
    for (std::size_t k = 0; k < n; ++k) {
        double d = 0;
        if (!parseDouble(a[k], d))
            throw DeviceError("instrument on " + portName() + ": POS reply has a bad number '" + a[k] + "'");
        p.axes[k] = degToRad(d);
    }
    p.moving = a[n] != "IDLE";
    p.homed = a[n + 1] == "1";
    return p;
}

void InstrumentClient::waitIdle(double expectedS) {
    // Twice the model's time plus 2 s: a healthy axis is never that late; a stalled one is.
    const auto limit = std::chrono::duration<double>(2.0 * expectedS * m_options.timeScale + 2.0);
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(limit);
    const auto poll = milliseconds(std::clamp<long>(std::lround(expectedS * m_options.timeScale * 100.0), 2, 100));
    for (;;) {
        const PositionReport p = position();
        if (!p.moving) return;
        if (Clock::now() > deadline)
            throw DeviceError("instrument on " + portName() + ": axes still moving " + std::to_string(limit.count()) +
                              " s after the move started");
        std::this_thread::sleep_for(poll);
    }
}

namespace {
// The longest move the instrument can make: every axis across its whole range.
double longestMoveS(const InstrumentSpec& spec) {
    double expected = 0.0;
    for (const auto& a : spec.axes) expected = std::max(expected, axisTravelS(a, a.max - a.min) + a.settleS);
    return expected;
}
}  // namespace

void InstrumentClient::home() {
    // A move left running by an earlier, interrupted client must end first (else ERR BUSY).
    if (position().moving) waitIdle(longestMoveS(m_spec));
    request("HOME");
    waitIdle(longestMoveS(m_spec));
}

AxisPositions InstrumentClient::moveAndWait(const AxisPositions& target) {
    std::vector<std::string> args;
    for (double v : target) args.push_back(formatDeg(v));
    PositionReport before = position();
    if (before.moving) {
        waitIdle(longestMoveS(m_spec));
        before = position();
    }
    request("MOVE", args);
    waitIdle(moveTimeS(m_spec, before.axes, target));
    return position().axes;
}

bool InstrumentClient::withinTolerance(const AxisPositions& readBack, const AxisPositions& target) const {
    if (readBack.size() != target.size()) return false;
    for (std::size_t k = 0; k < target.size(); ++k)
        if (std::abs(readBack[k] - target[k]) > m_spec.positionTolerance) return false;
    return true;
}

void InstrumentClient::light(bool on) { request("LIGHT", {on ? "ON" : "OFF"}); }

Frame InstrumentClient::expose(double exposureMs) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4f", exposureMs);
    const auto wait = milliseconds(std::lround((exposureMs + m_spec.camera.readoutMs) * m_options.timeScale));
    const auto a = request("EXPOSE", {b}, wait);
    std::uint64_t id = 0, w = 0, h = 0, c = 0, bits = 0, chunks = 0;
    if (a.size() != 6 || !parseUnsigned(a[0], id) || !parseUnsigned(a[1], w) || !parseUnsigned(a[2], h) ||
        !parseUnsigned(a[3], c) || !parseUnsigned(a[4], bits) || !parseUnsigned(a[5], chunks) || w == 0 || h == 0 ||
        w > 8192 || h > 8192 || (c != 1 && c != 3) || bits < 8 || bits > 16 || chunks == 0)
        throw DeviceError("instrument on " + portName() + ": malformed EXPOSE reply");
    Frame f;
    f.width = static_cast<int>(w);
    f.height = static_cast<int>(h);
    f.channels = static_cast<int>(c);
    f.bits = static_cast<int>(bits);
    f.exposureMs = exposureMs;
    const std::size_t expected = w * h * c;
    // Every chunk carries at least one sample: a reply claiming more chunks than samples (up to
    // 2^64 - 1) would keep the capture reading forever.
    if (chunks > expected)
        throw DeviceError("instrument on " + portName() + ": EXPOSE reply announces " + a[5] + " chunks for " +
                          std::to_string(expected) + " samples (" + a[1] + " x " + a[2] + " x " + a[3] + ")");
    f.samples.reserve(expected);
    std::vector<std::uint8_t> bytes;
    for (std::uint64_t k = 0; k < chunks; ++k) {
        const auto r = request("READ", {a[0], std::to_string(k)});
        std::uint64_t rid = 0, rk = 0;
        if (r.size() != 3 || !parseUnsigned(r[0], rid) || !parseUnsigned(r[1], rk) || rid != id || rk != k ||
            !base64Decode(r[2], bytes) || bytes.size() % 2 != 0)
            throw DeviceError("instrument on " + portName() + ": malformed READ reply for frame " + a[0]);
        if (f.samples.size() + bytes.size() / 2 > expected)
            throw DeviceError("instrument on " + portName() + ": frame " + a[0] + " sends more than the " +
                              std::to_string(expected) + " samples its EXPOSE reply announced");
        for (std::size_t q = 0; q + 1 < bytes.size(); q += 2)
            f.samples.push_back(static_cast<std::uint16_t>(bytes[q] | (bytes[q + 1] << 8)));
    }
    if (f.samples.size() != expected)
        throw DeviceError("instrument on " + portName() + ": frame " + a[0] + " has " +
                          std::to_string(f.samples.size()) + " samples, expected " + std::to_string(expected));
    return f;
}

}  // namespace anicoat::device
