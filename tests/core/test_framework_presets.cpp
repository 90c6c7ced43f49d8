// The framework on the synthetic presets at reduced size (32 × 32 px tiles, the paper's grid):
// exactness at φ*, isotropic pass-through, and shift against both baselines on the full
// reference (Filip et al. 2021, Sec. 8.1). Figures are printed so docs/framework.md can quote them.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <map>
#include <tuple>
#include <utility>
#include <string>

#include "anicoat/core/framework/averaging.h"
#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/framework/baselines.h"
#include "anicoat/core/dataset/compare.h"
#include "anicoat/core/framework/composition.h"
#include "anicoat/core/framework/lowfreq.h"
#include "anicoat/core/framework/reconstruct.h"
#include "anicoat/core/framework/shift_table.h"
#include "anicoat/core/synth/synth.h"

using namespace anicoat;

namespace {

// 32 px tiles keep the whole preset set to seconds; the grid stays the paper's so the shift
// searches over 18 θh values as in the real capture.
// The full reference set only where a test compares against it.
// `rule` chooses the φ* the characteristic slice is simulated at (the default log-median, or the
// paper's log-mean).
const Coating& presetCoating(const std::string& name, bool full, AzimuthRule rule = kDefaultAzimuthRule) {
    static std::map<std::tuple<std::string, bool, AzimuthRule>, Coating> cache;
    const auto key = std::make_tuple(name, full, rule);
    auto it = cache.find(key);
    if (it == cache.end()) {
        SynthOptions o;
        o.sizePx = 32;
        o.seed = 7;
        o.full = full;
        o.azimuthRule = rule;
        it = cache.emplace(key, synthesizeCoating(synthPreset(name), name, o)).first;
    }
    return it->second;
}

struct MethodResult {
    ComparisonReport report;
    ReconstructSummary summary;
};

MethodResult run(const Coating& c, ReconstructMethod m, ShiftSearch search = ShiftSearch::Nearest) {
    ReconstructOptions o;
    o.method = m;
    o.shift.search = search;
    MethodResult r;
    const Coating rec = reconstructCoating(c, o, &r.summary);
    r.report = compareSets(c.grid, *rec.full, *c.full);
    return r;
}

}  // namespace

TEST_CASE("presets: shifting reproduces the characteristic slice exactly at phi*", "[framework][presets][slow]") {
    for (const SynthPresetInfo& p : synthPresets()) {
        const Coating& c = presetCoating(p.name, false);
        const std::size_t ip = characteristicPhiIndex(c);
        const auto bc = characteristicBrdf(c);
        const auto b = composeBrdf(c.grid, bc, anisotropicBrdf(c), ip);
        const ShiftTable t = buildShiftTable(c.grid, bc, b);
        const FullSet f = materializeShift(*c.characteristic, t);
        std::size_t exact = 0;
        for (std::size_t ih = 0; ih < c.grid.nTheta_h(); ++ih)
            for (std::size_t id = 0; id < c.grid.nTheta_d(); ++id)
                exact += f.images[c.grid.fullIndex(ih, id, ip)] == c.characteristic->images[c.grid.charIndex(ih, id)];
        // Composition identities on real slices: B = B_C at φ*, B = B_A at θd = 0 (the slices
        // agree where they overlap, B_C(θh, 0) = B_A(θh, φ*), up to the half-float storage of
        // the images: 1e-3 relative).
        const auto ba = anisotropicBrdf(c);
        double worstPhiStar = 0.0, worstRetro = 0.0;
        for (std::size_t ih = 0; ih < c.grid.nTheta_h(); ++ih) {
            for (std::size_t id = 0; id < c.grid.nTheta_d(); ++id)
                worstPhiStar =
                    std::max(worstPhiStar, std::abs(b[c.grid.fullIndex(ih, id, ip)] - bc[c.grid.charIndex(ih, id)]));
            for (std::size_t k = 0; k < c.grid.nPhi_h(); ++k) {
                const double a = ba[c.grid.anisoIndex(ih, k)];
                worstRetro = std::max(worstRetro, std::abs(b[c.grid.fullIndex(ih, 0, k)] - a) / a);
            }
        }
        std::printf(
            "phi* %-28s exact images %zu of %zu, max |B - B_C| at phi* %.3g, max rel. |B - B_A| at "
            "theta_d 0 %.3g\n",
            p.name.c_str(), exact, c.grid.nTheta_h() * c.grid.nTheta_d(), worstPhiStar, worstRetro);
        INFO(p.name);
        CHECK(exact == c.grid.nTheta_h() * c.grid.nTheta_d());
        CHECK(worstPhiStar == 0.0);
        CHECK(worstRetro < 1e-3);
    }
}

TEST_CASE("presets: an isotropic coating passes through nearly unchanged", "[framework][presets][slow]") {
    for (const SynthPresetInfo& p : synthPresets()) {
        if (p.aligned) continue;
        const Coating& c = presetCoating(p.name, false);
        const AngularGrid& g = c.grid;
        const std::size_t ip = characteristicPhiIndex(c);
        const auto bc = characteristicBrdf(c);
        const auto ba = anisotropicBrdf(c);
        const auto b = composeBrdf(g, bc, ba, ip);
        // Rows θh where this tile is isotropic: max/min of B_A over φh at most 1.25 (the bound of
        // issue 3). A 32 px tile of coarse flakes holds so few flakes that single flakes make
        // some rows anisotropic; those rows are reported, not checked.
        std::vector<bool> isoRow(g.nTheta_h());
        std::size_t isoRows = 0;
        for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih) {
            double lo = 1e300, hi = 0.0;
            for (std::size_t k = 0; k < g.nPhi_h(); ++k) {
                lo = std::min(lo, ba[g.anisoIndex(ih, k)]);
                hi = std::max(hi, ba[g.anisoIndex(ih, k)]);
            }
            isoRow[ih] = hi <= 1.25 * lo;
            isoRows += isoRow[ih];
        }
        // The paper's rule and the own-image tolerance of 1.25.
        for (double tol : {1.0, 1.25}) {
            ShiftOptions o;
            o.ownGainTolerance = tol;
            const ShiftTable t = buildShiftTable(g, bc, b, o);
            const FullSet f = materializeShift(*c.characteristic, t);
            std::size_t cells = 0, same = 0;
            double maxDev = 0.0, relDiff = 0.0;
            for (std::size_t cell = 0; cell < t.size(); ++cell) {
                const std::size_t ih = cell / (g.nTheta_d() * g.nPhi_h());
                if (!isoRow[ih]) continue;
                ++cells;
                const bool own = t.source[cell] == ih;
                same += own;
                if (own) maxDev = std::max(maxDev, std::abs(double(t.scale[cell]) - 1.0));
                const double y = meanLuminance(f.images[cell]), y0 = bc[cell / g.nPhi_h()];
                relDiff += std::abs(y - y0) / y0;
            }
            const double shareOwn = cells ? double(same) / double(cells) : 0.0;
            relDiff = cells ? relDiff / double(cells) : 0.0;
            std::printf(
                "isotropic %-20s %2zu of %zu rows isotropic; tolerance %.2f: own image in %.3f of their cells "
                "(max |s-1| %.3f), rel. BRDF change %.4f\n",
                p.name.c_str(), isoRows, g.nTheta_h(), tol, shareOwn, maxDev, relDiff);
            INFO(p.name << " tolerance " << tol);
            CHECK(isoRows >= 1);
            CHECK(relDiff < 0.1);
            if (tol > 1.0) {
                CHECK(shareOwn > 0.9);
                CHECK(maxDev <= 0.25 + 1e-6);
            }
        }
    }
}

TEST_CASE("presets: on aligned coatings shift against both baselines", "[framework][presets][slow]") {
    for (AzimuthRule rule : {AzimuthRule::LogMean, AzimuthRule::LogMedian})
        for (const SynthPresetInfo& p : synthPresets()) {
            if (!p.aligned) continue;
            const Coating& c = presetCoating(p.name, true, rule);
            const MethodResult shift = run(c, ReconstructMethod::Shift);
            const MethodResult below = run(c, ReconstructMethod::Shift, ShiftSearch::BelowOnly);
            const MethodResult weight = run(c, RenderMode::Weighting);
            const MethodResult iso = run(c, ReconstructMethod::Isotropic);
            const CompareOptions& co = shift.report.options;
            auto inBand = [&](double f) { return std::isfinite(f) && f >= co.fidelityLow && f <= co.fidelityHigh; };
            // Images where the weighting baseline's sparkle is too weak (the paper's failure case,
            // Fig. 12 right: dark off-specular images brightened without their sparkle) or too strong.
            std::size_t weak = 0, weakShiftIn = 0, weakShiftCloser = 0, strong = 0, strongShiftIn = 0,
                        strongShiftCloser = 0;
            for (std::size_t i = 0; i < shift.report.images.size(); ++i) {
                const double fw = weight.report.images[i].sparkleFidelity;
                const double fs = shift.report.images[i].sparkleFidelity;
                if (!std::isfinite(fw) || inBand(fw) || !std::isfinite(fs)) continue;
                const bool closer = std::abs(std::log(std::max(fs, 1e-12))) < std::abs(std::log(std::max(fw, 1e-12)));
                if (fw < co.fidelityLow) {
                    ++weak;
                    weakShiftIn += inBand(fs);
                    weakShiftCloser += closer;
                } else {
                    ++strong;
                    strongShiftIn += inBand(fs);
                    strongShiftCloser += closer;
                }
            }
            auto pct = [](std::size_t a, std::size_t b) { return b ? 100.0 * double(a) / double(b) : 0.0; };
            const auto& S = shift.report.overall;
            const auto& B = below.report.overall;
            const auto& W = weight.report.overall;
            const auto& I = iso.report.overall;
            std::printf(
                "%s phi* %3.0f deg, aligned %-27s rel. BRDF error shift %.4f below %.4f weight %.4f iso %.4f | RMSE "
                "shift %.4g below "
                "%.4g weight %.4g iso %.4g | fidelity in band shift %.0f%% below %.0f%% weight %.0f%% iso %.0f%%, "
                "typically off shift %.2fx below %.2fx weight %.2fx iso %.2fx | weight too weak in %zu images: "
                "shift in band %.0f%%, closer %.0f%%; weight too strong in %zu: shift in band %.0f%%, closer "
                "%.0f%% | capped %zu\n",
                azimuthRuleName(rule), radToDeg(c.characteristic->phi_h), p.name.c_str(), S.meanRelativeBrdfError,
                B.meanRelativeBrdfError, W.meanRelativeBrdfError, I.meanRelativeBrdfError, S.meanRmse, B.meanRmse,
                W.meanRmse, I.meanRmse, 100 * S.fractionFidelityInBand, 100 * B.fractionFidelityInBand,
                100 * W.fractionFidelityInBand, 100 * I.fractionFidelityInBand, S.typicalFidelityFactor,
                B.typicalFidelityFactor, W.typicalFidelityFactor, I.typicalFidelityFactor, weak, pct(weakShiftIn, weak),
                pct(weakShiftCloser, weak), strong, pct(strongShiftIn, strong), pct(strongShiftCloser, strong),
                shift.summary.cappedCells);
            INFO(p.name << ", " << azimuthRuleName(rule));
            // BRDF: the shift's images have the composed BRDF exactly (s·B_C(iS) = B) except in
            // capped cells, as the weighting's do, so the two tie; both beat the isotropic baseline.
            CHECK(S.meanRelativeBrdfError < I.meanRelativeBrdfError);
            CHECK(S.meanRelativeBrdfError <= W.meanRelativeBrdfError + 1e-6);
            // Pixels: shift has a lower RMSE than weighting; at the paper's φ* (a highlight flank)
            // also than the isotropic baseline. At the log-median φ* (a plateau azimuth, which most
            // azimuths resemble) the isotropic baseline's RMSE is 3–11 % lower than the shift's
            // (docs/framework.md, Results): pixel RMSE is dominated by glints no method predicts.
            CHECK(S.meanRmse < W.meanRmse);
            if (rule == AzimuthRule::LogMean) CHECK(S.meanRmse < I.meanRmse);
            // Sparkle where weighting brightens dark images without their sparkle: shift is closer.
            CHECK(weakShiftCloser * 2 > weak);
        }
}

TEST_CASE("presets: low-frequency removal takes the clouds out of a cloudy coating", "[framework][presets][lowfreq]") {
    // silver-cloudy has clouds (2 mm) and flow lines (1 mm); a 64 px tile (2.7 mm) holds them at
    // k ≤ 3 cycles per tile. Energies relative to each tile's level; silver-fine (no clouds) is
    // printed for comparison only: at this size the sparkle of sparse flakes, not the clouds,
    // dominates the low band of both.
    SynthOptions o;
    o.sizePx = 64;
    o.seed = 7;
    const Coating cloudy = synthesizeCoating(synthPreset("silver-cloudy"), "silver-cloudy", o);
    const Coating plain = synthesizeCoating(synthPreset("silver-fine"), "silver-fine", o);
    const int k = 3;
    double lowBefore = 0, lowAfter = 0, highBefore = 0, highAfter = 0, plainLow = 0, worstMean = 0;
    for (std::size_t i = 0; i < cloudy.characteristic->images.size(); ++i) {
        Image im = cloudy.characteristic->images[i];
        const double m = meanLuminance(im);
        const double norm = 1.0 / (m * m);
        lowBefore += norm * bandEnergy(im, 0.0, k);
        highBefore += norm * bandEnergy(im, 4.0 * k, 1e9);
        removeLowFrequencies(im, k);
        worstMean = std::max(worstMean, std::abs(meanLuminance(im) - m) / m);
        lowAfter += norm * bandEnergy(im, 0.0, k);
        highAfter += norm * bandEnergy(im, 4.0 * k, 1e9);
        const Image& q = plain.characteristic->images[i];
        plainLow += bandEnergy(q, 0.0, k) / (meanLuminance(q) * meanLuminance(q));
    }
    std::printf(
        "lowfreq silver-cloudy 64 px, K = %d: relative energy at k <= %d %.4g -> %.4g (silver-fine %.4g), "
        "at k > %d %.4g -> %.4g, worst mean change %.2g\n",
        k, k, lowBefore, lowAfter, plainLow, 4 * k, highBefore, highAfter, worstMean);
    CHECK(worstMean < 1e-4);
    CHECK(lowAfter < 0.2 * lowBefore);
    // The sparkle band loses some energy where the removal drives dark pixels below zero and
    // they are clamped (then the tile is rescaled to its mean); most of it must stay.
    CHECK(highAfter > 0.75 * highBefore);
}
