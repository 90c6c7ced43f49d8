// Fitting of the parametric anisotropy model: recovery of known parameters from noisy
// model-generated slices, option and input validation, the best-lobe report.
#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <random>
#include <nlohmann/json.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "anicoat/fit/fit_model.h"
#include "support/temp_dir.h"
#include "support/model_draws.h"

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
    int paramsWithin2Sigma = 0;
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
        for (std::size_t i = 0; i < kAnisoParamCount; ++i) {
            const bool ok = errorInSigmas(truth, r, i) <= 2.0;
            count.paramsWithin2Sigma += ok;
            all2 = all2 && ok;
        }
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
    std::printf("%-9s sym=%d: %d/%d recovered (%d with all params within 2 sigma, %d at the noise floor; "
                "%d/%d single params within 2 sigma), worst cost/true cost %.6f, slowest fit %.1f ms\n",
                lobeTypeName(lobe), int(symmetric), count.recovered, draws, count.within2Sigma, count.atNoiseFloor,
                count.paramsWithin2Sigma, draws * int(kAnisoParamCount), count.worstCostRatio, count.maxMs);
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

TEST_CASE("the best-lobe helper picks the lobe the data were made with", "[fit]") {
    const AngularGrid grid = AngularGrid::paperDefault();
    std::mt19937_64 rng(31);
    for (LobeType lobe : {LobeType::Gaussian, LobeType::Cauchy}) {
        AnisoModelParams truth = test::drawParams(rng, lobe);
        const std::vector<double> slice = test::noisySlice(truth, grid, 0.02, rng);
        FitOptions o;
        o.rhoRef = truth.rhoRef;
        const BestLobeReport rep = fitBestLobe(grid, slice, o);
        REQUIRE(rep.fits.size() == 3);
        for (const auto& f : rep.fits)
            std::printf("data %-9s lobe %-9s RMSE remapped %.5f\n", lobeTypeName(lobe), lobeTypeName(f.lobe),
                        f.result.summary.rmseRemapped);
        CHECK(rep.fits[rep.best].lobe == lobe);
        CHECK(rep.fits[rep.best].result.summary.rmseRemapped < 0.025);  // 2% noise: RMSE ≈ 0.02
    }
}

TEST_CASE("the fit summary is complete and the fitted slice matches the data", "[fit]") {
    const AngularGrid grid = AngularGrid::paperDefault();
    std::mt19937_64 rng(77);
    const AnisoModelParams truth = test::drawParams(rng);
    const std::vector<double> slice = test::noisySlice(truth, grid, 0.02, rng);
    FitOptions o;  // ρ_ref fitted, as the CLI does by default
    const FitResult r = fitAnisotropicSlice(grid, slice, o);
    // The fitted reference is near the truth (the noisy slice minimum 0.0204 is not), and a
    // fixed one is kept as given.
    CHECK(std::abs(r.params.rhoRef - truth.rhoRef) <= 3.0 * r.rhoRefStandardError);
    CHECK(r.rhoRefStandardError > 0.0);
    FitOptions fixed;
    fixed.rhoRef = defaultRhoRef(slice);
    const FitResult rf = fitAnisotropicSlice(grid, slice, fixed);
    CHECK(rf.params.rhoRef == defaultRhoRef(slice));
    CHECK(rf.rhoRefStandardError == 0.0);
    CHECK(r.summary.cost <= rf.summary.cost);
    CHECK(r.summary.starts == 8);
    CHECK(r.startCosts.size() == 8);
    CHECK(r.summary.iterations > 0);
    CHECK(r.summary.timeMs > 0.0);
    CHECK(r.summary.rmseRemapped == Approx(std::sqrt(2.0 * r.summary.cost / double(slice.size()))));
    CHECK(r.summary.cost == Approx(sliceCost(r.params, grid, slice)).epsilon(1e-9));
    for (double c : r.startCosts) CHECK(r.summary.cost <= c * (1.0 + 1e-12));
    // Linear RMSE relative to the slice's mean brightness: a few percent.
    double mean = 0;
    for (double v : slice) mean += v / double(slice.size());
    std::printf("fitted rho_ref %.5g +- %.2g (truth 0.02, slice minimum %.5g): RMSE remapped %.4f, linear %.4g 1/sr (mean %.4g)\n",
                r.params.rhoRef, r.rhoRefStandardError, defaultRhoRef(slice), r.summary.rmseRemapped,
                r.summary.rmseLinear, mean);
    CHECK(r.summary.rmseLinear < 0.1 * mean);
    CHECK_NOTHROW(r.params.validate());
    // The fit figure renders (heat maps and profiles) at its fixed layout.
    const Image fig = renderFitFigure(grid, slice, r.params, &r.summary, "draw 77");
    CHECK(fig.width() > 1200);
    CHECK(fig.height() > 600);
}

TEST_CASE("fit options and inputs are validated", "[fit]") {
    const AngularGrid grid = AngularGrid::paperDefault();
    std::vector<double> slice(grid.nTheta_h() * grid.nPhi_h(), 1.0);
    FitOptions o;
    o.multiStart = 0;
    CHECK_THROWS_WITH(fitAnisotropicSlice(grid, slice, o), Catch::Matchers::Contains("multiStart"));
    o = FitOptions{};
    o.nu = 0.2;
    CHECK_THROWS_WITH(fitAnisotropicSlice(grid, slice, o), Catch::Matchers::Contains("nu"));
    o = FitOptions{};
    o.rhoRef = -1.0;
    CHECK_THROWS_AS(fitAnisotropicSlice(grid, slice, o), ValueError);
    o = FitOptions{};
    std::vector<double> shortSlice(10, 1.0);
    CHECK_THROWS_WITH(fitAnisotropicSlice(grid, shortSlice, o), Catch::Matchers::Contains("values"));
    slice[5] = std::nan("");
    CHECK_THROWS_WITH(fitAnisotropicSlice(grid, slice, o), Catch::Matchers::Contains("NaN"));
    slice[5] = 1.0;
    // A flat slice is a legitimate (isotropic, featureless) input: the fit must not fail on it.
    const FitResult flat = fitAnisotropicSlice(grid, slice, o);
    CHECK(flat.summary.rmseRemapped < 1e-3);
}

TEST_CASE("a fitted model survives its params file: same slice after save and load", "[fit]") {
    const AngularGrid grid = AngularGrid::paperDefault();
    std::mt19937_64 rng(5);
    const AnisoModelParams truth = test::drawParams(rng, LobeType::StudentT, true);
    FitOptions o;
    o.lobe = LobeType::StudentT;
    o.symmetric = true;
    const FitResult r = fitAnisotropicSlice(grid, test::noisySlice(truth, grid, 0.02, rng), o);
    test::TempDir dir("fitparams");
    saveParams(dir / "p.json", r.params, &r.summary);
    const AnisoModelParams back = loadParams(dir / "p.json");
    CHECK(back.lobe == LobeType::StudentT);
    CHECK(back.symmetric);
    const std::vector<double> a = evaluateSlice(r.params, grid), b = evaluateSlice(back, grid);
    for (std::size_t k = 0; k < a.size(); ++k) CHECK(b[k] == Approx(a[k]).epsilon(1e-12));
    std::ifstream in(dir / "p.json");
    FitSummary s;
    REQUIRE(fitSummaryFromJson(nlohmann::json::parse(in), s));
    CHECK(s.iterations == r.summary.iterations);
    CHECK(s.rmseRemapped == Approx(r.summary.rmseRemapped));
}

TEST_CASE("fit reaches the noise floor on 20 of 20 model draws without the true rho_ref, and repeats exactly",
          "[fit]") {
    // The path of `anicoat slice` (evaluateSlice of the true params) + 2% noise + `anicoat fit`
    // with its defaults: ρ_ref is fitted, the fit is not told the true 0.02.
    const AngularGrid grid = AngularGrid::paperDefault();
    std::mt19937_64 rng(2026);
    constexpr int kDraws = 20;
    int atFloor = 0, allWithin = 0;
    std::array<int, kAnisoParamCount + 1> within{};  // per parameter, ρ_ref last
    double worst = 0.0, worstRef = 0.0;
    for (int d = 0; d < kDraws; ++d) {
        const AnisoModelParams truth = test::drawParams(rng);
        const std::vector<double> slice = test::noisySlice(truth, grid, 0.02, rng);
        const FitResult r = fitAnisotropicSlice(grid, slice, FitOptions{});
        const double floorCost = sliceCost(truth, grid, slice);
        const double ratio = r.summary.cost / floorCost;
        worst = std::max(worst, ratio);
        atFloor += ratio <= 1.05;
        bool all = true;
        for (std::size_t i = 0; i < kAnisoParamCount; ++i) {
            const bool ok = errorInSigmas(truth, r, i) <= 2.0;
            within[i] += ok;
            all = all && ok;
        }
        const double refSigmas = std::abs(r.params.rhoRef - truth.rhoRef) / r.rhoRefStandardError;
        worstRef = std::max(worstRef, refSigmas);
        within[kAnisoParamCount] += refSigmas <= 2.0;
        allWithin += all && refSigmas <= 2.0;
        if (ratio > 1.05)
            std::printf("draw %d: cost %.5g, %.3fx the noise floor %.5g\n", d, r.summary.cost, ratio, floorCost);
        if (d < 3) {  // run to run: bit-identical parameters and cost
            const FitResult again = fitAnisotropicSlice(grid, slice, FitOptions{});
            CHECK(toBlock(again.params) == toBlock(r.params));
            CHECK(again.params.rhoRef == r.params.rhoRef);
            CHECK(again.summary.cost == r.summary.cost);
        }
    }
    std::printf("without the true rho_ref: %d/%d at <= 1.05x the noise floor (worst %.4f); %d/%d draws with all 12 "
                "parameters within 2 SE; per parameter:",
                atFloor, kDraws, worst, allWithin, kDraws);
    for (std::size_t i = 0; i <= kAnisoParamCount; ++i)
        std::printf(" %s %d", i < kAnisoParamCount ? kAnisoBounds[i].name : "rhoRef", within[i]);
    std::printf("; worst rho_ref error %.2f SE\n", worstRef);
    CHECK(atFloor == kDraws);
    // Coverage of the 2-SE intervals. With exact standard errors each parameter is within 2 SE
    // with probability 0.95, so "≥ 18 of 20" fails for a given parameter with probability 0.075
    // and for at least one of the 12 with probability 0.61: not a usable pass criterion. Checked
    // instead: the pooled coverage over all 240 estimates at least 90% (expected 95%; 216 or fewer
    // has probability 0.0007 with exact errors), and no parameter below 16 of 20 (probability
    // 0.016 per parameter). Measured 2026-12-15: pooled 220/240; 10 of 12 parameters at ≥ 18/20,
    // μθ2 and w at 17/20.
    int pooled = 0;
    for (std::size_t i = 0; i <= kAnisoParamCount; ++i) {
        INFO((i < kAnisoParamCount ? kAnisoBounds[i].name : "rhoRef"));
        CHECK(within[i] >= 16);
        pooled += within[i];
    }
    std::printf("pooled coverage of the 2-SE intervals: %d/%d\n", pooled, kDraws * int(kAnisoParamCount + 1));
    CHECK(pooled >= 216);
}

TEST_CASE("the analytic Jacobian of the fit matches automatic differentiation", "[fit]") {
    const AngularGrid grid = AngularGrid::paperDefault();
    std::mt19937_64 rng(12);
    for (LobeType lobe : {LobeType::Gaussian, LobeType::Cauchy, LobeType::StudentT})
        for (bool symmetric : {false, true}) {
            AnisoModelParams p = test::drawParams(rng, lobe, symmetric);
            const std::vector<double> slice = test::noisySlice(p, grid, 0.02, rng);
            FitOptions o;
            o.lobe = lobe;
            o.symmetric = symmetric;
            p.sigmaPhi1 = degToRad(1e5);  // a flat lobe (κ near 0) included
            INFO(lobeTypeName(lobe) << " symmetric " << symmetric);
            CHECK(jacobianMismatch(grid, slice, o, p) < 1e-12);
        }
}
