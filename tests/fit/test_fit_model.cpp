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
#include "support/test_lobe.h"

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
    std::printf(
        "%-9s sym=%d: %d/%d recovered (%d with all params within 2 sigma, %d at the noise floor; "
        "%d/%d single params within 2 sigma), worst cost/true cost %.6f, slowest fit %.1f ms\n",
        lobeTypeName(lobe), int(symmetric), count.recovered, draws, count.within2Sigma, count.atNoiseFloor,
        count.paramsWithin2Sigma, draws * int(kAnisoParamCount), count.worstCostRatio, count.maxMs);
    return count;
}

}  // namespace

TEST_CASE("fit recovers 20 of 20 random model draws with 2% noise from the automatic first guess", "[fit]") {
    const RecoveryCount c = recoverDraws(20, lobeType<GaussianLobe>(), false, 2026);
    CHECK(c.recovered == 20);
}

TEST_CASE("fit recovers heavy-tailed and symmetric model draws", "[fit]") {
    CHECK(recoverDraws(5, lobeType<CauchyLobe>(), false, 7).recovered == 5);
    CHECK(recoverDraws(5, lobeType<StudentTLobe>(), false, 8).recovered == 5);
    CHECK(recoverDraws(5, lobeType<GaussianLobe>(), true, 9).recovered == 5);
}

TEST_CASE("the best-lobe helper picks the lobe the data were made with", "[fit]") {
    const AngularGrid grid = AngularGrid::paperDefault();
    std::mt19937_64 rng(31);
    for (LobeType lobe : {lobeType<GaussianLobe>(), lobeType<CauchyLobe>()}) {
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
    std::printf(
        "fitted rho_ref %.5g +- %.2g (truth 0.02, slice minimum %.5g): RMSE remapped %.4f, linear %.4g 1/sr (mean "
        "%.4g)\n",
        r.params.rhoRef, r.rhoRefStandardError, defaultRhoRef(slice), r.summary.rmseRemapped, r.summary.rmseLinear,
        mean);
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
    const AnisoModelParams truth = test::drawParams(rng, lobeType<StudentTLobe>(), true);
    FitOptions o;
    o.lobe = lobeType<StudentTLobe>();
    o.symmetric = true;
    const FitResult r = fitAnisotropicSlice(grid, test::noisySlice(truth, grid, 0.02, rng), o);
    test::TempDir dir("fitparams");
    saveParams(dir / "p.json", r.params, &r.summary);
    const AnisoModelParams back = loadParams(dir / "p.json");
    CHECK(back.lobe == lobeType<StudentTLobe>());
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
    std::printf(
        "without the true rho_ref: %d/%d at <= 1.05x the noise floor (worst %.4f); %d/%d draws with all 12 "
        "parameters within 2 SE; per parameter:",
        atFloor, kDraws, worst, allWithin, kDraws);
    for (std::size_t i = 0; i <= kAnisoParamCount; ++i)
        std::printf(" %s %d", i < kAnisoParamCount ? kAnisoBounds[i].name : "rhoRef", within[i]);
    std::printf("; worst rho_ref error %.2f SE\n", worstRef);
    CHECK(atFloor == kDraws);
    // Every parameter within 2 standard errors of the truth in at least 18 of these 20 draws. The
    // draws are fixed, so this is a regression check on these 20, not a statistical test: with
    // exact standard errors a given parameter would fall to 17 or fewer with probability 0.075.
    // Whether the errors are calibrated is checked on 200 draws below. Measured 2026-12-18 (HC3
    // sandwich): a1 19, σθ1 19, μφ1 19, σφ1 19, a2 19, μθ2 18, σθ2 19, μφ2 19, σφ2 18, c 19, w 18,
    // ρ_ref 19.
    for (std::size_t i = 0; i <= kAnisoParamCount; ++i) {
        INFO((i < kAnisoParamCount ? kAnisoBounds[i].name : "rhoRef"));
        CHECK(within[i] >= 18);
    }
}

TEST_CASE("the fit's standard errors are calibrated: 2-SE intervals cover the truth 95% of the time on 200 draws",
          "[fit][slow]") {
    // The draws of the test above (the same generator and seed, its 20 first) and 180 more,
    // fitted as `anicoat fit` does. With exact standard errors and a linear model a 2-SE interval
    // holds the truth with probability 0.954. Checked: the coverage pooled over the 12 parameters
    // in [0.94, 0.97] (the plain HC1 sandwich gave 0.933 on these draws, the pooled s²(JᵀJ)⁺
    // 0.929), and no parameter below 0.90.
    const AngularGrid grid = AngularGrid::paperDefault();
    std::mt19937_64 rng(2026);
    constexpr int kDraws = 200;
    std::vector<AnisoModelParams> truths;
    std::vector<std::vector<double>> slices;
    for (int d = 0; d < kDraws; ++d) {  // drawn in order, as above
        truths.push_back(test::drawParams(rng));
        slices.push_back(test::noisySlice(truths.back(), grid, 0.02, rng));
    }
    std::array<int, kAnisoParamCount + 1> within{};
    for (int d = 0; d < kDraws; ++d) {
        const FitResult r = fitAnisotropicSlice(grid, slices[std::size_t(d)], FitOptions{});
        const AnisoModelParams& truth = truths[std::size_t(d)];
        for (std::size_t i = 0; i < kAnisoParamCount; ++i) within[i] += errorInSigmas(truth, r, i) <= 2.0;
        within[kAnisoParamCount] += std::abs(r.params.rhoRef - truth.rhoRef) <= 2.0 * r.rhoRefStandardError;
    }
    int pooled = 0;
    std::printf("coverage of the 2-SE intervals on %d draws:", kDraws);
    for (std::size_t i = 0; i <= kAnisoParamCount; ++i) {
        std::printf(" %s %.3f", i < kAnisoParamCount ? kAnisoBounds[i].name : "rhoRef", within[i] / double(kDraws));
        pooled += within[i];
    }
    const double pooledShare = pooled / double(kDraws * int(kAnisoParamCount + 1));
    std::printf("; pooled %.4f\n", pooledShare);
    CHECK(pooledShare >= 0.94);
    CHECK(pooledShare <= 0.97);
    for (std::size_t i = 0; i <= kAnisoParamCount; ++i) {
        INFO((i < kAnisoParamCount ? kAnisoBounds[i].name : "rhoRef"));
        CHECK(within[i] >= int(0.90 * kDraws));
    }
}

TEST_CASE("a lobe defined outside the library is fitted and picked by the best-lobe helper", "[fit][lobes]") {
    // The squared Cauchy lobe of tests/support/test_lobe.h: no edit of the library or the fit.
    const AngularGrid grid = AngularGrid::paperDefault();
    std::mt19937_64 rng(41);
    const LobeType lobe = lobeType<test::CauchySquaredLobe>();
    const AnisoModelParams truth = test::drawParams(rng, lobe);
    const std::vector<double> slice = test::noisySlice(truth, grid, 0.02, rng);
    FitOptions o;
    o.lobe = lobe;
    CHECK(jacobianMismatch(grid, slice, o, truth) < 1e-12);
    const FitResult r = fitAnisotropicSlice(grid, slice, o);
    CHECK(r.params.lobe == lobe);
    const double floorCost = sliceCost(truth, grid, slice);
    std::printf("cauchy-squared draw: cost %.5g, noise floor %.5g\n", r.summary.cost, floorCost);
    CHECK(r.summary.cost <= 1.05 * floorCost);
    const BestLobeReport rep = fitBestLobe(grid, slice, FitOptions{}, test::TestLobes::kTypes);
    REQUIRE(rep.fits.size() == test::TestLobes::kCount);
    for (const auto& f : rep.fits)
        std::printf("  lobe %-15s RMSE remapped %.5f\n", f.lobe.name(), f.result.summary.rmseRemapped);
    CHECK(rep.fits[rep.best].lobe == lobe);
}

TEST_CASE("the analytic Jacobian of the fit matches automatic differentiation", "[fit]") {
    const AngularGrid grid = AngularGrid::paperDefault();
    std::mt19937_64 rng(12);
    for (LobeType lobe : kLobes)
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
