#include <catch2/catch.hpp>

#include <chrono>
#include <memory>
#include <optional>

#include "anicoat/core/util/error.h"
#include "anicoat/device/instrument.h"
#include "anicoat/device/instrument_client.h"
#include "anicoat/device/protocol.h"
#include "anicoat/device/serial_transport.h"

using namespace anicoat::device;

TEST_CASE("CRC-16/CCITT-FALSE matches its reference check value", "[device][protocol]") {
    // The catalogue check value of CRC-16/CCITT-FALSE over "123456789" is 0x29B1
    // (Williams, "A painless guide to CRC error detection algorithms", parameter sets).
    CHECK(crc16("123456789") == 0x29B1);
    CHECK(crc16("") == 0xFFFF);
}

TEST_CASE("protocol lines round-trip and damaged lines are rejected", "[device][protocol]") {
    const Message m{42, "MOVE", {"45.0000", "-90.1250", "30.0000", "12.5000"}};
    const std::string line = encodeLine(m);
    REQUIRE(line.back() == '\n');
    const ParseResult r = parseLine(std::string_view(line).substr(0, line.size() - 1));
    REQUIRE(r.status == ParseStatus::Ok);
    CHECK(r.message == m);
    // A trailing CR (a terminal program) is tolerated.
    CHECK(parseLine(line.substr(0, line.size() - 1) + "\r").status == ParseStatus::Ok);

    // Every single-bit error anywhere in the line is caught.
    const std::string body = line.substr(0, line.size() - 1);
    std::size_t accepted = 0;
    for (std::size_t i = 0; i < body.size(); ++i)
        for (int b = 0; b < 8; ++b) {
            std::string bad = body;
            bad[i] = static_cast<char>(bad[i] ^ (1 << b));
            if (parseLine(bad).status == ParseStatus::Ok) ++accepted;
        }
    CHECK(accepted == 0);

    CHECK(parseLine("").status == ParseStatus::Empty);
    CHECK(parseLine("1 ID").status == ParseStatus::NoChecksum);
    CHECK(parseLine("1 ID*ZZZZ").status == ParseStatus::NoChecksum);
    CHECK(parseLine(std::string(5000, 'A')).status == ParseStatus::TooLong);
    CHECK(parseLine(std::string("1 ID\x01*0000")).status == ParseStatus::BadCharacter);
    auto withCrc = [](const std::string& b) {
        return b + "*" + [&] {
            char h[8];
            std::snprintf(h, sizeof h, "%04X", crc16(b));
            return std::string(h);
        }();
    };
    CHECK(parseLine(withCrc("99999 ID")).status == ParseStatus::BadSequence);
    CHECK(parseLine(withCrc("x ID")).status == ParseStatus::BadSequence);
    CHECK(parseLine(withCrc("1 id")).status == ParseStatus::NoWord);
    CHECK(parseLine(withCrc("1 MOVE  3")).status == ParseStatus::BadArgument);
    CHECK(parseLine(withCrc("1 ID")).status == ParseStatus::Ok);
    CHECK_THROWS_AS(encodeLine({1, "MOVE", {"a b"}}), anicoat::InvariantError);
}

TEST_CASE("line assembler splits streams and drops overlong lines", "[device][protocol]") {
    LineAssembler a;
    const std::string two = encodeLine({1, "ID", {}}) + encodeLine({2, "POS", {}});
    a.feed(two.data(), 5);
    CHECK_FALSE(a.next().has_value());
    a.feed(two.data() + 5, two.size() - 5);
    CHECK(parseLine(*a.next()).message.word == "ID");
    CHECK(parseLine(*a.next()).message.word == "POS");
    CHECK_FALSE(a.next().has_value());
    const std::string big(kMaxLineLength + 100, 'Z');
    a.feed(big.data(), big.size());
    a.feed("\n", 1);
    const std::string ok = encodeLine({3, "ID", {}});
    a.feed(ok.data(), ok.size());
    CHECK(parseLine(*a.next()).message.seq == 3);
    CHECK(a.droppedOverlong() == 1);
}

TEST_CASE("base64 round-trips and rejects bad input", "[device][protocol]") {
    std::vector<std::uint8_t> data;
    for (int n = 0; n < 20; ++n) {
        const std::string e = base64Encode(data.data(), data.size());
        std::vector<std::uint8_t> back;
        REQUIRE(base64Decode(e, back));
        CHECK(back == data);
        data.push_back(static_cast<std::uint8_t>(n * 37 + 11));
    }
    std::vector<std::uint8_t> out;
    CHECK(base64Encode(reinterpret_cast<const std::uint8_t*>("Man"), 3) == "TWFu");  // RFC 4648 example
    CHECK_FALSE(base64Decode("TWF", out));
    CHECK_FALSE(base64Decode("TW=u", out));
    CHECK_FALSE(base64Decode("T!Fu", out));
    CHECK_FALSE(base64Decode("=AAA", out));
}

TEST_CASE("the example lines of docs/device-protocol.md are valid", "[device][protocol]") {
    for (const char* l : {"17 MOVE 45.0000 90.0000 45.0000 -90.0000*57E4", "17 OK 5433*341A", "18 POS*741B",
                          "18 OK 44.9969 90.0062 45.0041 -89.9952 IDLE 1*82A9"})
        CHECK(parseLine(l).status == ParseStatus::Ok);
}

#include "anicoat/device/serial_transport.h"
#include "anicoat/device/usb_discovery.h"

TEST_CASE("port discovery enumerates or says why not", "[device][ports]") {
    std::vector<SerialPortInfo> ports;
    REQUIRE_NOTHROW(ports = listSerialPorts());
    for (const auto& p : ports) {
        CHECK_FALSE(p.name.empty());
        CHECK((p.transport == "native" || p.transport == "usb" || p.transport == "bluetooth"));
    }
    const UsbScan usb = findUsbDevices(0x0403, 0x6001);
    CHECK((usb.available || !usb.note.empty()));
    if (usb.available) CHECK(usb.matches.size() <= usb.deviceCount);
    CHECK_THROWS_WITH(openSerialTransport("/dev/anicoat-no-such-port", 115200),
                      Catch::Contains("/dev/anicoat-no-such-port"));
}

namespace {

// An instrument that answers EXPOSE with a chosen reply and every READ with `samplesPerRead`
// 16-bit samples: enough to check the client's bounds on what a reply announces.
class ScriptedTransport final : public anicoat::device::LineTransport {
public:
    ScriptedTransport(std::vector<std::string> exposeReply, std::size_t samplesPerRead)
        : m_expose(std::move(exposeReply)), m_samples(samplesPerRead) {}
    void writeLine(const std::string& line) override {
        using namespace anicoat::device;
        const ParseResult r = parseLine(std::string_view(line).substr(0, line.size() - 1));
        if (r.status != ParseStatus::Ok) return;
        ++reads;
        std::vector<std::string> args;
        if (r.message.word == "EXPOSE") args = m_expose;
        else if (r.message.word == "READ") {
            const std::vector<std::uint8_t> bytes(2 * m_samples, 1);
            args = {r.message.args[0], r.message.args[1], base64Encode(bytes.data(), bytes.size())};
        }
        std::string reply = encodeLine({r.message.seq, "OK", args.empty() ? std::vector<std::string>{"1"} : args});
        reply.pop_back();
        m_pending.push_back(reply);
    }
    std::optional<std::string> readLine(std::chrono::milliseconds) override {
        if (m_pending.empty()) return std::nullopt;
        std::string l = m_pending.front();
        m_pending.erase(m_pending.begin());
        return l;
    }
    void discardInput() override { m_pending.clear(); }
    const std::string& portName() const override { return m_name; }
    std::size_t reads = 0;

private:
    std::vector<std::string> m_expose;
    std::size_t m_samples;
    std::vector<std::string> m_pending;
    std::string m_name = "scripted";
};

}  // namespace

TEST_CASE("EXPOSE replies are bounded: chunk counts against width x height x channels, samples as announced",
          "[device][protocol][hostile]") {
    using namespace anicoat::device;
    const auto t0 = std::chrono::steady_clock::now();
    {
        auto t = std::make_unique<ScriptedTransport>(
            std::vector<std::string>{"7", "4", "4", "1", "12", "18446744073709551615"}, 1);
        InstrumentClient c(std::move(t), defaultInstrument());
        CHECK_THROWS_WITH(c.expose(1.0), Catch::Contains("scripted") && Catch::Contains("18446744073709551615 chunks"));
    }
    {
        // 2 chunks announced for 16 samples, each READ delivering 9: more than announced.
        auto t = std::make_unique<ScriptedTransport>(std::vector<std::string>{"7", "4", "4", "1", "12", "2"}, 9);
        InstrumentClient c(std::move(t), defaultInstrument());
        CHECK_THROWS_WITH(c.expose(1.0), Catch::Contains("more than the 16 samples"));
    }
    {
        auto t = std::make_unique<ScriptedTransport>(std::vector<std::string>{"7", "4", "4", "1", "12", "2"}, 8);
        InstrumentClient c(std::move(t), defaultInstrument());
        CHECK(c.expose(1.0).samples.size() == 16);
    }
    CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5));
}
