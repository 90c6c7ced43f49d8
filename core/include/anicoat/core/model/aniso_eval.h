// Evaluation of the parametric anisotropy model, Filip et al. 2021, Eq. (1), in the remapped
// domain: templated on the scalar for the fit's automatic derivatives, and as slices on a grid.
#pragma once

#include <cmath>
#include <vector>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/geometry/grid.h"
#include "anicoat/core/model/aniso_params.h"
#include "anicoat/core/model/lobe.h"

namespace anicoat {

// Wrapped azimuth difference φ − μ in (−P/2, P/2] with period P = 2π, or π for the symmetric
// variant (a lobe at μ and its mirror at μ + π). The number of periods to subtract is a
// piecewise constant, so it is found on the value alone.
template <class T>
T wrappedAzimuthDelta(double phi, const T& mu, bool symmetric) {
    const double period = symmetric ? kPi : 2.0 * kPi;
    const T d = phi - mu;
    return d - period * std::floor(scalarPart(d) / period + 0.5);
}

// Eq. (1) of Filip et al. 2021 in the remapped domain, on a block `q` laid out as AnisoParamIndex
// but with the azimuthal widths given as precisions κφ = 1/σφ² in the kSigmaPhi1/kSigmaPhi2 slots:
// a1·L(θh²/σθ1² + Δ(φh, μφ1)²·κφ1) + a2·L((θh − μθ2)²/σθ2² + Δ(φh, μφ2)²·κφ2) + c·exp(w·θh).
// This is the form the fit optimises: κφ → 0 is a lobe flat in φh, approached with a non-zero
// derivative. The angles have their own scalar type A (double in the fit): they are data, not
// unknowns, and keeping them plain halves the cost of the automatic derivatives.
template <class T, class A>
T evalAnisoModelPrecision(const T* q, LobeType lobe, bool symmetric, double nu, A theta_h, A phi_h) {
    using std::exp;
    const T u1 = theta_h / q[kSigmaTheta1];
    const T d1 = wrappedAzimuthDelta(double(phi_h), q[kMuPhi1], symmetric);
    const T u2 = (theta_h - q[kMuTheta2]) / q[kSigmaTheta2];
    const T d2 = wrappedAzimuthDelta(double(phi_h), q[kMuPhi2], symmetric);
    return q[kA1] * evalLobe(lobe, T(u1 * u1 + d1 * d1 * q[kSigmaPhi1]), nu) +
           q[kA2] * evalLobe(lobe, T(u2 * u2 + d2 * d2 * q[kSigmaPhi2]), nu) + q[kC] * exp(q[kW] * theta_h);
}

// Eq. (1) on a parameter block `p` laid out as AnisoParamIndex (widths σ):
// a1·L(θh/σθ1, Δ(φh, μφ1)/σφ1) + a2·L((θh − μθ2)/σθ2, Δ(φh, μφ2)/σφ2) + c·exp(w·θh).
template <class T, class A>
T evalAnisoModel(const T* p, LobeType lobe, bool symmetric, double nu, A theta_h, A phi_h) {
    const T q[kAnisoParamCount] = {
        p[kA1],       p[kSigmaTheta1], p[kMuPhi1], T(1.0) / (p[kSigmaPhi1] * p[kSigmaPhi1]), p[kA2],
        p[kMuTheta2], p[kSigmaTheta2], p[kMuPhi2], T(1.0) / (p[kSigmaPhi2] * p[kSigmaPhi2]), p[kC],
        p[kW]};
    return evalAnisoModelPrecision<T, A>(q, lobe, symmetric, nu, theta_h, phi_h);
}

// The same on the params struct (remapped domain).
double evalAnisoModel(const AnisoModelParams& p, double theta_h, double phi_h);

// The model as a linear BRDF slice (1/sr, clamped at 0) on the grid's θh × φh, laid out as
// AngularGrid::anisoIndex. Cheap: called on every edit in the viewer.
std::vector<double> evaluateSlice(const AnisoModelParams& p, const AngularGrid& grid);
// The remapped model on the grid (what the fit compares with remap(slice)).
std::vector<double> evaluateSliceRemapped(const AnisoModelParams& p, const AngularGrid& grid);

}  // namespace anicoat
