// Every synthetic preset's anisotropic slice fits (issue 5); the RMSE per preset and lobe type is
// printed here and recorded in docs/model.md.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>

#include "anicoat/core/synth/synth.h"
#include "anicoat/fit/fit_model.h"

using namespace anicoat;

namespace {

// Share of the remapped slice's variance the model explains.
double explainedVariance(const AngularGrid& grid, const std::vector<double>& slice, const fit::FitResult& r) {
    std::vector<double> v(slice.size());
    double mean = 0;
    for (std::size_t ih = 0; ih < grid.nTheta_h(); ++ih)
        for (std::size_t ip = 0; ip < grid.nPhi_h(); ++ip) {
            const std::size_t k = grid.anisoIndex(ih, ip);
            v[k] = remap(slice[k], grid.theta_h[ih], r.params.rhoRef);
            mean += v[k] / double(v.size());
        }
    double total = 0;
    for (double x : v) total += (x - mean) * (x - mean);
    return 1.0 - 2.0 * r.summary.cost / total;
}

}  // namespace

TEST_CASE("every synthetic preset's anisotropic slice fits with every lobe type", "[fit][presets]") {
    // 32 × 32 px tiles: the slice is the tile mean, so a small tile only adds sparkle noise.
    SynthOptions so;
    so.sizePx = 32;
    so.seed = 1;
    std::printf("%-28s %-9s %10s %10s %8s %6s %8s %9s %8s\n", "preset", "lobe", "RMSE_remap", "RMSE_lin", "R2", "iter",
                "ms", "cost", "phi@0");
    for (const SynthPresetInfo& info : synthPresets()) {
        const Coating c = synthesizeCoating(synthPreset(info.name), info.name, so);
        REQUIRE(c.anisotropic);
        const fit::BestLobeReport rep = fit::fitBestLobe(c.grid, c.anisotropic->values, fit::FitOptions{});
        for (const fit::LobeFit& f : rep.fits) {
            const double r2 = explainedVariance(c.grid, c.anisotropic->values, f.result);
            // How much the fitted model varies with φh at θh = 0, where every φh is the same
            // geometry (remapped units, max − min over 1° steps): Eq. (1)'s separable lobes can.
            const AnisoModelParams& fp = f.result.params;
            double lo0 = 1e300, hi0 = -1e300;
            for (int deg = 0; deg < 360; ++deg) {
                const double v = evalAnisoModel(fp, c.grid.theta_h[0], degToRad(deg));
                lo0 = std::min(lo0, v);
                hi0 = std::max(hi0, v);
            }
            const double phiVariation = hi0 - lo0;
            std::printf("%-28s %-9s %10.4f %10.4g %8.4f %6d %8.1f %9.4g %8.3g%s\n", info.name.c_str(),
                        lobeTypeName(f.lobe), f.result.summary.rmseRemapped, f.result.summary.rmseLinear, r2,
                        f.result.summary.iterations, f.result.summary.timeMs, f.result.summary.cost, phiVariation,
                        &f == &rep.fits[rep.best] ? "  best" : "");
            INFO(info.name << " " << lobeTypeName(f.lobe));
            CHECK(std::isfinite(f.result.summary.cost));
            CHECK_NOTHROW(f.result.params.validate());
            // Eq. (1) has 11 parameters for 432 cells. Most of the remapped variance is the decline
            // with θh, so the limits are high: on every preset the best lobe explains at least 98%
            // of it and every lobe at least 95% (measured minima 0.9875 and 0.9651, 2026-12-15).
            CHECK(r2 >= 0.95);
            if (&f == &rep.fits[rep.best]) CHECK(r2 >= 0.98);
        }
        // For an aligned preset the fitted azimuthal highlight sits near its alignment azimuth
        // (the peak column of the slice at mid θh); not checked for isotropic presets, where μφ2
        // describes noise.
        if (info.aligned) {
            const AnisoModelParams& p = rep.fits[rep.best].result.params;
            const AngularGrid& g = c.grid;
            const long ih = AngularGrid::findIndex(g.theta_h, degToRad(30.0));
            REQUIRE(ih >= 0);
            std::size_t jp = 0;
            for (std::size_t ip = 1; ip < g.nPhi_h(); ++ip)
                if (c.anisotropic->values[g.anisoIndex(std::size_t(ih), ip)] >
                    c.anisotropic->values[g.anisoIndex(std::size_t(ih), jp)])
                    jp = ip;
            CHECK(std::abs(radToDeg(azimuthDifference(p.muPhi2, g.phi_h[jp]))) <= 30.0);
        }
    }
}

TEST_CASE("anisotropy of an aligned preset transfers to an isotropic preset, from its slice and from its fit",
          "[fit][presets]") {
    SynthOptions so;
    so.sizePx = 32;
    const Coating source = synthesizeCoating(synthPreset("aligned-gold"), "aligned-gold", so);
    const Coating target = synthesizeCoating(synthPreset("silver-fine"), "silver-fine", so);
    const AngularGrid& g = target.grid;
    auto peakAt = [&](const std::vector<double>& v, double thetaDeg) {
        const long ih = AngularGrid::findIndex(g.theta_h, degToRad(thetaDeg));
        std::size_t jp = 0;
        for (std::size_t ip = 1; ip < g.nPhi_h(); ++ip)
            if (v[g.anisoIndex(std::size_t(ih), ip)] > v[g.anisoIndex(std::size_t(ih), jp)]) jp = ip;
        return radToDeg(g.phi_h[jp]);
    };
    const fit::FitResult fitted = fit::fitAnisotropicSlice(source.grid, source.anisotropic->values, fit::FitOptions{});
    const Coating fromSlice = transferAnisotropy(source.grid, *source.anisotropic, target, 1.0);
    const Coating fromParams = transferAnisotropy(fitted.params, target, 1.0);
    for (const Coating* out : {&fromSlice, &fromParams}) {
        for (double th : {20.0, 30.0, 40.0}) {
            INFO("theta_h " << th);
            const double want = peakAt(source.anisotropic->values, th);
            CHECK(std::abs(azimuthDifference(degToRad(peakAt(out->anisotropic->values, th)), degToRad(want))) <=
                  degToRad(15.0) + 1e-9);  // within one φh step of the source's peak
        }
        REQUIRE(out->characteristic->images.size() == target.characteristic->images.size());
        for (std::size_t i = 0; i < target.characteristic->images.size(); ++i)
            CHECK(out->characteristic->images[i] == target.characteristic->images[i]);
        // The isotropic target's own slice is flat in φh (max/min < 1.25 by the synth's contract);
        // the transferred one is not.
        const long ih = AngularGrid::findIndex(g.theta_h, degToRad(30.0));
        double lo = 1e300, hi = 0;
        for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip) {
            lo = std::min(lo, out->anisotropic->values[g.anisoIndex(std::size_t(ih), ip)]);
            hi = std::max(hi, out->anisotropic->values[g.anisoIndex(std::size_t(ih), ip)]);
        }
        CHECK(hi / lo > 2.0);
    }
}
