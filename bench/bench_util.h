// Timing helpers shared by the benchmarks: the median of repeated runs, in milliseconds.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <functional>
#include <vector>

namespace anicoat::bench {

// Median wall time of `repeats` calls of fn, after one warm-up call, in milliseconds.
inline double medianMs(int repeats, const std::function<void()>& fn) {
    fn();
    std::vector<double> ms;
    for (int i = 0; i < repeats; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        fn();
        const auto t1 = std::chrono::steady_clock::now();
        ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    std::sort(ms.begin(), ms.end());
    return ms[ms.size() / 2];
}

// Times `fns` in rounds (one call of each per round, after one warm-up round) so that a change in
// machine load hits every function alike. Returns per function the median time in ms and the
// median over rounds of its time divided by that of fns[0] in the same round.
struct RoundResult {
    double medianMs = 0.0;
    double medianRatioToFirst = 1.0;
};
inline std::vector<RoundResult> roundsMs(int rounds, const std::vector<std::function<void()>>& fns) {
    for (const auto& f : fns) f();
    std::vector<std::vector<double>> ms(fns.size()), ratio(fns.size());
    for (int r = 0; r < rounds; ++r) {
        std::vector<double> t(fns.size());
        for (std::size_t i = 0; i < fns.size(); ++i) {
            const auto t0 = std::chrono::steady_clock::now();
            fns[i]();
            t[i] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
            ms[i].push_back(t[i]);
        }
        for (std::size_t i = 0; i < fns.size(); ++i) ratio[i].push_back(t[0] > 0.0 ? t[i] / t[0] : 0.0);
    }
    auto median = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
    };
    std::vector<RoundResult> out(fns.size());
    for (std::size_t i = 0; i < fns.size(); ++i) out[i] = {median(ms[i]), median(ratio[i])};
    return out;
}

// Prints one result line: name, time, floor and ratio (ms / floorMs unless one measured round
// by round, roundsMs, is given).
inline void report(const char* name, double ms, const char* floorName, double floorMs, double ratio = -1.0) {
    if (ratio < 0.0) ratio = floorMs > 0 ? ms / floorMs : 0.0;
    std::printf("%-44s %10.3f ms   floor %-28s %10.3f ms   ratio %6.2f\n", name, ms, floorName, floorMs, ratio);
}

}  // namespace anicoat::bench
