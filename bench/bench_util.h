// Timing helpers shared by the benchmarks: the median of repeated runs, in milliseconds.
#pragma once

#include <algorithm>
#include <chrono>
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

// Prints one result line: name, time, floor and ratio.
inline void report(const char* name, double ms, const char* floorName, double floorMs) {
    std::printf("%-44s %10.3f ms   floor %-28s %10.3f ms   ratio %6.2f\n", name, ms, floorName, floorMs,
                floorMs > 0 ? ms / floorMs : 0.0);
}

}  // namespace anicoat::bench
