// The host side of the line protocol: requests with sequence numbers, checksummed replies,
// retransmission with exponential backoff, motion waits and position verification.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "anicoat/core/util/error.h"
#include "anicoat/device/instrument.h"
#include "anicoat/device/protocol.h"
#include "anicoat/device/serial_transport.h"

namespace anicoat::device {

// The instrument answered ERR <code>: the request reached it and was refused.
class InstrumentRefusal : public DeviceError {
public:
    InstrumentRefusal(const std::string& what, std::string code) : DeviceError(what), m_code(std::move(code)) {}
    const std::string& code() const { return m_code; }

private:
    std::string m_code;
};

struct ClientOptions {
    std::chrono::milliseconds replyTimeout{300};  // per try, on top of the request's own duration
    int maxTries = 8;
    std::chrono::milliseconds backoffStart{20};
    std::chrono::milliseconds backoffMax{1000};
    // The instrument's time scale (1 for hardware; the simulator's --time-scale): scales the
    // waits computed from the motion model and the exposure times.
    double timeScale = 1.0;
    void validate() const;
};

struct ClientStats {
    std::size_t requests = 0, retransmissions = 0, timeouts = 0, corruptLines = 0, staleReplies = 0;
    std::size_t resetsSeen = 0, refusals = 0;
};

struct PositionReport {
    AxisPositions axes{};
    bool moving = false;
    bool homed = false;
};

struct StatusReport {
    std::uint64_t boot = 0;
    bool homed = false;
    bool light = false;
    std::string state;
};

struct Frame {
    int width = 0, height = 0, channels = 0, bits = 0;
    double exposureMs = 0.0;
    std::vector<std::uint16_t> samples;  // row-major, interleaved channels, raw DN
};

class InstrumentClient {
public:
    InstrumentClient(std::unique_ptr<LineTransport> transport, InstrumentSpec spec, ClientOptions options = {});

    // One request and its OK reply's arguments; throws InstrumentRefusal on ERR and DeviceError
    // when no valid reply came after maxTries.
    std::vector<std::string> request(const std::string& word, const std::vector<std::string>& args = {},
                                     std::chrono::milliseconds extraWait = std::chrono::milliseconds(0));

    std::string identify();
    StatusReport status();
    PositionReport position();
    // Homes all axes and waits until done.
    void home();
    // Commands a move, waits until the axes stop and returns the read-back positions.
    AxisPositions moveAndWait(const AxisPositions& target);
    // True when every axis is within the instrument's position tolerance of `target`.
    bool withinTolerance(const AxisPositions& readBack, const AxisPositions& target) const;
    void light(bool on);
    Frame expose(double exposureMs);

    const ClientStats& stats() const { return m_stats; }
    const std::string& portName() const { return m_transport->portName(); }
    const InstrumentSpec& spec() const { return m_spec; }

private:
    void waitIdle(double expectedS);
    std::unique_ptr<LineTransport> m_transport;
    InstrumentSpec m_spec;
    ClientOptions m_options;
    ClientStats m_stats;
    std::uint32_t m_seq = 0;
};

// Degrees with 4 decimals, as MOVE and POS carry them.
std::string formatDeg(double rad);

}  // namespace anicoat::device
