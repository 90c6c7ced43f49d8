// Bounded mutation fuzzing of the line protocol's parser: valid lines, bit flips, splices,
// truncations and random bytes; nothing may throw or crash, and damaged lines must not parse as
// a different valid message.
#include <catch2/catch.hpp>

#include <chrono>
#include <random>

#include "device/fuzz_protocol.h"

using namespace anicoat::device;

TEST_CASE("protocol parser survives bounded mutation fuzzing", "[device][fuzz]") {
    std::mt19937_64 rng(20261213);
    const std::vector<std::string> seeds = {
        encodeLine({17, "MOVE", {"45.0000", "-90.1250", "30.0000", "12.5000"}}),
        encodeLine({65535, "OK", {"1", "16", "16", "3", "12", "2"}}),
        encodeLine({0, "EVT", {"RESET", "boot=2"}}),
        encodeLine({3, "ERR", {"LIMIT", "light_elevation"}}),
        encodeLine({9, "READ", {"12", "0"}}),
        encodeLine({9, "OK", {"12", "0", base64Encode(reinterpret_cast<const std::uint8_t*>("abcdefgh"), 8)}}),
    };
    const auto t0 = std::chrono::steady_clock::now();
    std::size_t iterations = 0, sink = 0, damagedButValid = 0;
    std::uniform_int_distribution<int> op(0, 5), byte(0, 255);
    // At least 10000 inputs however loaded the machine; then up to 3 s or 300000 inputs, whichever
    // comes first: bounded for CI.
    constexpr std::size_t kMinIterations = 10000, kMaxIterations = 300000;
    const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
    while (iterations < kMinIterations || (iterations < kMaxIterations && elapsed() < 3.0)) {
        std::string s = seeds[iterations % seeds.size()];
        const int n = 1 + static_cast<int>(rng() % 4);
        for (int k = 0; k < n && !s.empty(); ++k) {
            const std::size_t pos = rng() % s.size();
            switch (op(rng)) {
                case 0: s[pos] = static_cast<char>(s[pos] ^ (1 << (rng() % 8))); break;
                case 1: s.insert(pos, 1, static_cast<char>(byte(rng))); break;
                case 2: s.erase(pos, 1 + rng() % 8); break;
                case 3: {
                    const std::string& other = seeds[rng() % seeds.size()];
                    s += other.substr(rng() % other.size());
                    break;
                }
                case 4: s.resize(pos); break;
                default: s.insert(pos, std::string(rng() % 6000, static_cast<char>('A' + rng() % 26))); break;
            }
        }
        if (iterations % 7 == 0) {
            s.resize(rng() % 64);
            for (char& c : s) c = static_cast<char>(byte(rng));
        }
        sink += anicoat::test::fuzzProtocolOnce(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
        // One flipped bit of a valid line: the CRC must catch it.
        std::string one = seeds[rng() % seeds.size()];
        one.pop_back();
        const std::size_t p = rng() % one.size();
        one[p] = static_cast<char>(one[p] ^ (1 << (rng() % 8)));
        if (parseLine(one).status == ParseStatus::Ok) ++damagedButValid;
        ++iterations;
    }
    INFO("iterations " << iterations);
    CHECK(damagedButValid == 0);
    CHECK(sink > 0);
}
