// A minimal parallel loop over indices on all hardware threads (2 on the reference machine).
#pragma once

#include <cstddef>
#include <functional>

namespace anicoat {

// Number of worker threads parallelFor uses: $ANICOAT_THREADS if set, else the hardware count.
unsigned workerCount();

// Calls fn(i) for every i in [0, n), spread over workerCount() threads in contiguous chunks of
// `grain` indices. The first exception thrown by fn is rethrown after all threads have joined.
void parallelFor(std::size_t n, const std::function<void(std::size_t)>& fn, std::size_t grain = 1);

}  // namespace anicoat
