// Speed of the anisotropy model fit (issue targets: a single LM fit < 5 ms, the complete multi-start
// fit < 50 ms on the 2-core reference machine; the paper's MATLAB fit took about 5 s) and of the
// slice evaluation the viewer runs on every edit. Floor: one evaluation of the cost (the model on
// the paper's 18 × 24 grid and its residuals, plain double code) times the fit's iteration count,
// measured in the same run.
#include <cstdio>
#include <random>
#include <vector>

#include "anicoat/core/aniso_model.h"
#include "anicoat/fit/fit_model.h"
#include "bench_util.h"
#include "../tests/fit/model_draws.h"

using namespace anicoat;

int main() {
    const AngularGrid grid = AngularGrid::paperDefault();
    std::mt19937_64 rng(2026);
    constexpr int kDraws = 5;
    std::vector<AnisoModelParams> truths;
    std::vector<std::vector<double>> slices;
    for (int d = 0; d < kDraws; ++d) {
        truths.push_back(test::drawParams(rng));
        slices.push_back(test::noisySlice(truths.back(), grid, 0.02, rng));
    }
    volatile double sink = 0;
    const int repeats = 21;

    // Floor: one cost evaluation.
    const double evalMs = bench::medianMs(repeats, [&] {
        for (int d = 0; d < kDraws; ++d) sink = sink + fit::sliceCost(truths[std::size_t(d)], grid, slices[std::size_t(d)]);
    }) / kDraws;

    fit::FitOptions single;
    single.multiStart = 1;
    int itSingle = 0;
    for (int d = 0; d < kDraws; ++d) {
        fit::FitOptions o = single;
        o.rhoRef = truths[std::size_t(d)].rhoRef;
        itSingle += fit::fitAnisotropicSlice(grid, slices[std::size_t(d)], o).summary.iterations;
    }
    const double singleMs = bench::medianMs(repeats, [&] {
        for (int d = 0; d < kDraws; ++d) {
            fit::FitOptions o = single;
            o.rhoRef = truths[std::size_t(d)].rhoRef;
            sink = sink + fit::fitAnisotropicSlice(grid, slices[std::size_t(d)], o).summary.cost;
        }
    }) / kDraws;

    fit::FitOptions multi;  // defaults: 8 starts
    int itMulti = 0;  // LM iterations of all starts: the scouts plus the refinement
    for (int d = 0; d < kDraws; ++d) {
        fit::FitOptions o = multi;
        o.rhoRef = truths[std::size_t(d)].rhoRef;
        const fit::FitResult r = fit::fitAnisotropicSlice(grid, slices[std::size_t(d)], o);
        itMulti += r.totalIterations;
    }
    const double multiMs = bench::medianMs(9, [&] {
        for (int d = 0; d < kDraws; ++d) {
            fit::FitOptions o = multi;
            o.rhoRef = truths[std::size_t(d)].rhoRef;
            sink = sink + fit::fitAnisotropicSlice(grid, slices[std::size_t(d)], o).summary.cost;
        }
    }) / kDraws;

    const double bestMs = bench::medianMs(5, [&] {
        fit::FitOptions o = multi;
        o.rhoRef = truths[0].rhoRef;
        sink = sink + double(fit::fitBestLobe(grid, slices[0], o).best);
    });

    const double sliceMs = bench::medianMs(201, [&] { sink = sink + evaluateSlice(truths[0], grid)[7]; });

    std::printf("paper grid %zu x %zu, %d model draws with 2%% noise, medians\n", grid.nTheta_h(), grid.nPhi_h(), kDraws);
    std::printf("cost evaluation: %.4f ms; mean iterations: single fit %.1f, multi-start (all starts) %.1f\n", evalMs,
                double(itSingle) / kDraws, double(itMulti) / kDraws);
    bench::report("single LM fit (1 start)", singleMs, "cost eval x iterations", evalMs * itSingle / kDraws);
    bench::report("complete multi-start fit (8 starts)", multiMs, "cost eval x iterations", evalMs * itMulti / kDraws);
    bench::report("best lobe (3 lobes x 8 starts)", bestMs, "cost eval", evalMs);
    bench::report("evaluateSlice (viewer, per edit)", sliceMs, "cost eval", evalMs);
    return sink == 12345.678 ? 1 : 0;
}
