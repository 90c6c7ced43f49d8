// Random model parameters and noisy model-generated slices for the fit tests and the benchmark.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "anicoat/core/model/aniso_model.h"

namespace anicoat::test {

// Uniform in [lo, hi) from a 64-bit engine, independent of the standard library's distributions.
inline double uniform(std::mt19937_64& rng, double lo, double hi) {
    return lo + (hi - lo) * (double(rng() >> 11) * 0x1.0p-53);
}

// Standard normal by Box-Muller.
inline double normal(std::mt19937_64& rng) {
    const double u1 = std::max(1e-300, uniform(rng, 0.0, 1.0));
    const double u2 = uniform(rng, 0.0, 1.0);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

// A draw inside the documented bounds, from the part of them where every lobe shows on the
// paper's 5° × 15° grid: a lobe narrower than a cell or lower than the noise is not identifiable
// by any fit, and its parameters would be judged by the noise-floor criterion alone.
inline AnisoModelParams drawParams(std::mt19937_64& rng, LobeType lobe = lobeType<GaussianLobe>(),
                                   bool symmetric = false) {
    AnisoModelParams p;
    p.lobe = lobe;
    p.symmetric = symmetric;
    p.nu = 4.0;
    p.a1 = uniform(rng, 1.5, 5.0);
    p.sigmaTheta1 = degToRad(uniform(rng, 4.0, 12.0));
    p.muPhi1 = degToRad(uniform(rng, 0.0, 360.0));
    p.sigmaPhi1 = degToRad(uniform(rng, 30.0, 120.0));
    p.a2 = uniform(rng, 0.8, 3.0);
    p.muTheta2 = degToRad(uniform(rng, 20.0, 45.0));
    p.sigmaTheta2 = degToRad(uniform(rng, 6.0, 15.0));
    p.muPhi2 = degToRad(uniform(rng, 0.0, 360.0));
    p.sigmaPhi2 = degToRad(uniform(rng, 12.0, 40.0));
    p.c = uniform(rng, 1.0, 4.0);
    p.w = uniform(rng, -6.0, -2.0);
    p.rhoRef = 0.02;
    return p;
}

// The model's linear slice with multiplicative Gaussian noise of relative level `noise`.
inline std::vector<double> noisySlice(const AnisoModelParams& p, const AngularGrid& grid, double noise,
                                      std::mt19937_64& rng) {
    std::vector<double> s = evaluateSlice(p, grid);
    for (double& v : s) v = std::max(0.0, v * (1.0 + noise * normal(rng)));
    return s;
}

}  // namespace anicoat::test
