// Deterministic input mutation for the bounded fuzz loops (GCC has no libFuzzer): bit flips,
// insertions, deletions, splices, bracket runs and number swaps on valid seed files.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace anicoat::test {

inline std::string mutate(std::string s, const std::vector<std::string>& seeds, std::mt19937_64& rng) {
    static const char* const kTokens[] = {"[",     "{",     "]",   "}",      ",",          "\"",
                                          "-1",    "1e308", "nan", "0.5abc", "3000000000", "null",
                                          "\"x\"", "\r",    "../", "/",      "\\u0000",    "99999"};
    const int n = 1 + static_cast<int>(rng() % 6);
    for (int k = 0; k < n; ++k) {
        if (s.empty()) s = "x";
        const std::size_t pos = rng() % s.size();
        switch (rng() % 7) {
            case 0: s[pos] = static_cast<char>(s[pos] ^ (1 << (rng() % 8))); break;
            case 1: s.insert(pos, 1, static_cast<char>(rng() & 0xff)); break;
            case 2: s.erase(pos, 1 + rng() % 16); break;
            case 3: {
                const std::string& o = seeds[rng() % seeds.size()];
                const std::size_t from = rng() % o.size();
                s.insert(pos, o.substr(from, 1 + rng() % 64));
                break;
            }
            case 4: s.insert(pos, std::string(1 + rng() % 200, (rng() & 1) ? '[' : '{')); break;
            case 5: s.insert(pos, kTokens[rng() % (sizeof kTokens / sizeof kTokens[0])]); break;
            default: s.resize(pos); break;
        }
    }
    return s;
}

struct FuzzStats {
    std::size_t runs = 0, rejected = 0, accepted = 0, foreign = 0;  // foreign: a non-anicoat exception
    std::string firstForeign;
};

// Runs `body` on mutated seeds for `seconds` (or `maxRuns`), counting how each input ended.
// `body` throws anicoat::Error for a rejected input; any other exception is "foreign".
template <class Body>
FuzzStats fuzzFor(const std::vector<std::string>& seeds, double seconds, std::size_t maxRuns, std::uint64_t seed,
                  const Body& body) {
    std::mt19937_64 rng(seed);
    FuzzStats st;
    const auto t0 = std::chrono::steady_clock::now();
    while (st.runs < maxRuns &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
        const std::string input = mutate(seeds[st.runs % seeds.size()], seeds, rng);
        ++st.runs;
        try {
            body(input);
            ++st.accepted;
        } catch (const anicoat::Error&) {
            ++st.rejected;
        } catch (const std::exception& e) {
            if (st.foreign++ == 0) st.firstForeign = e.what();
        }
    }
    return st;
}

}  // namespace anicoat::test
