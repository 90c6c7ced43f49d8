// Speed of the anisotropy model fit (targets: a single converged LM start < 5 ms, the complete
// robust fit < 50 ms on the 2-core reference machine; the paper's MATLAB fit took about 5 s) and
// of the slice evaluation the viewer runs on every edit. Floor: one evaluation of the cost (the
// model on the paper's 18 × 24 grid and its residuals, plain double code) times the iteration
// count of the fit, measured in the same run.
#include <cstdio>
#include <random>
#include <vector>

#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/synth/synth.h"
#include "anicoat/fit/fit_model.h"
#include "bench_util.h"
#include "support/model_draws.h"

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
    // The four presets of the robustness comparison, 48 px tiles, seed 1 (the synthetic slices).
    std::vector<Coating> presets;
    SynthOptions so;
    so.sizePx = 48;
    for (const char* name : {"aligned-silver", "silver-fine", "interference-gonio", "pearl-red"})
        presets.push_back(synthesizeCoating(synthPreset(name), name, so));
    volatile double sink = 0;
    const int repeats = 21;

    // Floor: one cost evaluation.
    const double evalMs =
        bench::medianMs(repeats,
                        [&] {
                            for (int d = 0; d < kDraws; ++d)
                                sink = sink + fit::sliceCost(truths[std::size_t(d)], grid, slices[std::size_t(d)]);
                        }) /
        kDraws;

    // A single converged start: the data-driven guess, ρ_ref fitted (what every start of the
    // complete fit is).
    fit::FitOptions single;
    single.multiStart = 1;
    int itSingle = 0;
    for (int d = 0; d < kDraws; ++d)
        itSingle += fit::fitAnisotropicSlice(grid, slices[std::size_t(d)], single).summary.iterations;
    const double singleMs =
        bench::medianMs(repeats,
                        [&] {
                            for (int d = 0; d < kDraws; ++d)
                                sink =
                                    sink + fit::fitAnisotropicSlice(grid, slices[std::size_t(d)], single).summary.cost;
                        }) /
        kDraws;

    // The complete robust fit with the defaults of `anicoat fit` (ρ_ref fitted, 8 converged starts
    // plus the structured restarts), on the model draws and on the preset slices.
    const fit::FitOptions multi;
    int itMulti = 0, startsMulti = 0;
    for (int d = 0; d < kDraws; ++d) {
        const fit::FitResult r = fit::fitAnisotropicSlice(grid, slices[std::size_t(d)], multi);
        itMulti += r.totalIterations;
        startsMulti += r.summary.starts;
    }
    const double multiMs =
        bench::medianMs(9,
                        [&] {
                            for (int d = 0; d < kDraws; ++d)
                                sink =
                                    sink + fit::fitAnisotropicSlice(grid, slices[std::size_t(d)], multi).summary.cost;
                        }) /
        kDraws;
    // The same with the true ρ_ref fixed, as the older benchmark ran its 8-start fit.
    const double multiFixedMs =
        bench::medianMs(9,
                        [&] {
                            for (int d = 0; d < kDraws; ++d) {
                                fit::FitOptions o;
                                o.rhoRef = truths[std::size_t(d)].rhoRef;
                                sink = sink + fit::fitAnisotropicSlice(grid, slices[std::size_t(d)], o).summary.cost;
                            }
                        }) /
        kDraws;
    int itPresets = 0;
    for (const Coating& c : presets)
        itPresets += fit::fitAnisotropicSlice(c.grid, c.anisotropic->values, multi).totalIterations;
    const double presetMs =
        bench::medianMs(5,
                        [&] {
                            for (const Coating& c : presets)
                                sink =
                                    sink + fit::fitAnisotropicSlice(c.grid, c.anisotropic->values, multi).summary.cost;
                        }) /
        double(presets.size());

    const double bestMs =
        bench::medianMs(3, [&] { sink = sink + double(fit::fitBestLobe(grid, slices[0], multi).best); });

    const double sliceMs = bench::medianMs(201, [&] { sink = sink + evaluateSlice(truths[0], grid)[7]; });

    std::printf("paper grid %zu x %zu, %d model draws with 2%% noise and 4 preset slices (48 px), medians\n",
                grid.nTheta_h(), grid.nPhi_h(), kDraws);
    std::printf(
        "cost evaluation: %.4f ms; mean iterations: single start %.1f, complete fit (all %.1f starts) %.1f on "
        "the draws, %.1f on the presets\n",
        evalMs, double(itSingle) / kDraws, double(startsMulti) / kDraws, double(itMulti) / kDraws,
        double(itPresets) / double(presets.size()));
    bench::report("single converged start", singleMs, "cost eval x iterations", evalMs * itSingle / kDraws);
    bench::report("complete robust fit, model draws", multiMs, "cost eval x iterations", evalMs * itMulti / kDraws);
    bench::report("complete robust fit, draws, true rho_ref", multiFixedMs, "cost eval", evalMs);
    bench::report("complete robust fit, presets 48 px", presetMs, "cost eval x iterations",
                  evalMs * itPresets / double(presets.size()));
    bench::report("best lobe (3 complete fits)", bestMs, "cost eval", evalMs);
    bench::report("evaluateSlice (viewer, per edit)", sliceMs, "cost eval", evalMs);
    return sink == 12345.678 ? 1 : 0;
}
