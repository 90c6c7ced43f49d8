// Synthetic coatings: the two capture slices and the full 2160-image reference set at 150 × 150 px,
// against a floor measured in the same run: filling the same images (same count, size and
// parallelFor over both cores) with a trivial per-pixel function.
#include <cstdio>
#include <string>
#include <vector>

#include "anicoat/core/util/parallel.h"
#include "anicoat/core/synth/synth.h"
#include "bench_util.h"

using namespace anicoat;

namespace {

// Allocates `count` RGB images of size × size and writes a cheap function of the pixel index.
double fillFloorMs(std::size_t count, int size, int repeats) {
    return bench::medianMs(repeats, [&] {
        std::vector<Image> images(count);
        parallelFor(count, [&](std::size_t i) {
            Image im(size, size, 3);
            float* d = im.data();
            const std::size_t n = im.values().size();
            for (std::size_t k = 0; k < n; ++k) d[k] = float((k + i) & 255) * (1.0f / 256.0f);
            images[i] = std::move(im);
        });
    });
}

}  // namespace

int main() {
    const int size = 150;
    std::printf("synthetic coatings, %d x %d px, paper grid (18 x 5 x 24), %u worker threads\n", size, size,
                workerCount());
    const AngularGrid g = AngularGrid::paperDefault();
    const std::size_t nSlices = g.nTheta_h() * g.nTheta_d() + g.nTheta_h() * g.nPhi_h();  // 90 + 432
    const std::size_t nFull = g.nTheta_h() * g.nTheta_d() * g.nPhi_h();                   // 2160
    const double floorSlices = fillFloorMs(nSlices, size, 5);
    const double floorFull = fillFloorMs(nFull, size, 3);

    for (const char* preset : {"aligned-silver", "silver-fine"}) {
        const SynthParams p = synthPreset(preset);
        const double buildMs = bench::medianMs(3, [&] { FlakeCoatingModel m(p, size, size, 42.0, 1); });
        SynthOptions o;
        o.sizePx = size;
        const double slicesMs = bench::medianMs(3, [&] { synthesizeCoating(p, preset, o); });
        o.full = true;
        const double fullMs = bench::medianMs(1, [&] { synthesizeCoating(p, preset, o); });
        const std::string n = preset;
        bench::report((n + ": flake model (construct)").c_str(), buildMs, "fill 522 images", floorSlices);
        bench::report((n + ": two slices (522 images)").c_str(), slicesMs, "fill 522 images", floorSlices);
        bench::report((n + ": full set (2160 images)").c_str(), fullMs, "fill 2160 images", floorFull);
    }
    return 0;
}
