// Fitting of the parametric anisotropy model: recovery of known parameters from noisy
// model-generated slices, option and input validation, the best-lobe report.
#include <catch2/catch.hpp>

#include <cstdio>
#include <random>

#include "anicoat/core/angles.h"
#include "anicoat/core/error.h"
#include "anicoat/fit/fit_model.h"
#include "fit/model_draws.h"

using namespace anicoat;
using namespace anicoat::fit;

namespace {

// Parameter error in units of its standard error; azimuths compared modulo the lobe's period.
double errorInSigmas(const AnisoModelParams& truth, const FitResult& r, std::size_t i) {
    const AnisoParamBlock t = toBlock(truth), f = toBlock(r.params);
    double d = f[i] - t[i];
    if (i == kMuPhi1 || i == kMuPhi2) d = truth.symmetric ? std::remainder(d, kPi) : azimuthDifference(f[i], t[i]);
    const double se = r.standardErrors[i];
    return se > 0 ? std::abs(d) / se : (d == 0 ? 0.0 : std::numeric_limits<double>::infinity());
}

struct RecoveryCount {
    int within2Sigma = 0;
    int atNoiseFloor = 0;
    int recovered = 0;
    double worstCostRatio = 0.0;
    double maxMs = 0.0;
};

RecoveryCount recoverDraws(int draws, LobeType lobe, bool symmetric, std::uint64_t seed) {
    const AngularGrid grid = AngularGrid::paperDefault();
    std::mt19937_64 rng(seed);
    RecoveryCount count;
    for (int d = 0; d < draws; ++d) {
        const AnisoModelParams truth = test::drawParams(rng, lobe, symmetric);
        const std::vector<double> slice = test::noisySlice(truth, grid, 0.02, rng);
        FitOptions o;
        o.lobe = lobe;
        o.symmetric = symmetric;
        o.rhoRef = truth.rhoRef;  // the model is defined relative to ρ_ref: compare like with like
        o.seed = std::uint64_t(d) + 1;
        const FitResult r = fitAnisotropicSlice(grid, slice, o);
        // The noise floor: the true parameters' own cost on the noisy data. A fit at or below it
        // has found a minimum at least as good as the truth.
        const double trueCost = sliceCost(truth, grid, slice);
        const double ratio = r.summary.cost / trueCost;
        bool all2 = true;
        for (std::size_t i = 0; i < kAnisoParamCount; ++i) all2 = all2 && errorInSigmas(truth, r, i) <= 2.0;
        const bool floor = ratio <= 1.0 + 1e-9;
        count.within2Sigma += all2;
        count.atNoiseFloor += floor;
        count.recovered += (all2 || floor);
        count.worstCostRatio = std::max(count.worstCostRatio, ratio);
        count.maxMs = std::max(count.maxMs, r.summary.timeMs);
        if (!(all2 || floor)) {
            std::printf("draw %d not recovered: cost %.5g vs truth %.5g\n", d, r.summary.cost, trueCost);
        }
    }
    std::printf("%-9s sym=%d: %d/%d recovered (%d all params within 2 sigma, %d at the noise floor), "
                "worst cost/true cost %.6f, slowest fit %.1f ms\n",
                lobeTypeName(lobe), int(symmetric), count.recovered, draws, count.within2Sigma, count.atNoiseFloor,
                count.worstCostRatio, count.maxMs);
    return count;
}

}  // namespace

TEST_CASE("fit recovers 20 of 20 random model draws with 2% noise from the automatic first guess", "[fit]") {
    const RecoveryCount c = recoverDraws(20, LobeType::Gaussian, false, 2026);
    CHECK(c.recovered == 20);
}

TEST_CASE("fit recovers heavy-tailed and symmetric model draws", "[fit]") {
    CHECK(recoverDraws(5, LobeType::Cauchy, false, 7).recovered == 5);
    CHECK(recoverDraws(5, LobeType::StudentT, false, 8).recovered == 5);
    CHECK(recoverDraws(5, LobeType::Gaussian, true, 9).recovered == 5);
}
