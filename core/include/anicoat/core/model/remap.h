// The intensity remapping of Nielsen, Jensen, Ramamoorthi 2015 in which the parametric
// anisotropy model lives, on the anisotropic slice (θd = 0), and its reference ρ_ref.
#pragma once

#include <cmath>
#include <vector>

namespace anicoat {

// ε and the cosine clamp of the remapping, Nielsen, Jensen, Ramamoorthi 2015, Sec. 4.
inline constexpr double kRemapEpsilon = 1e-3;
inline constexpr double kRemapCosMin = 0.01;

// The cosine factor cosθi·cosθo of the remapping; on the anisotropic slice (θd = 0) both
// directions are at θh from the normal, so it is cos²θh, clamped to [0.01, 1] as in NJR15.
inline double remapCosFactor(double theta_h) {
    const double c = std::cos(theta_h) * std::cos(theta_h);
    return std::fmin(1.0, std::fmax(kRemapCosMin, c));
}

// ρ̃ = ln((ρ·c + ε) / (ρ_ref·c + ε)), Nielsen et al. 2015, Eq. (3), with c = remapCosFactor(θh).
double remap(double rho, double theta_h, double rhoRef);
// Exact inverse of remap: ρ = ((ρ_ref·c + ε)·exp(ρ̃) − ε) / c (may be negative for ρ̃ < ln(ε/(ρ_ref·c+ε))).
double unremap(double v, double theta_h, double rhoRef);

// The slice's smallest value: the starting value of the fitted remap reference, and the older
// fixed choice (`anicoat fit --rho-ref min`). Every term of Eq. (1) is ≥ 0, so the model's linear
// BRDF never drops below ρ_ref, and ρ_ref = min keeps every remapped value ≥ 0. As a fixed
// reference it inherits the noise of that one cell (its remapped offset ln(ρ_ref·c + ε) varies
// with θh through c = cos²θh, which Eq. (1) cannot absorb), hence the fit fits ρ_ref by default.
// (NJR15's median is a per-direction reference BRDF, a different construction; a median over
// the slice's cells would put half of them below zero, out of the model's reach.)
double defaultRhoRef(const std::vector<double>& slice);

}  // namespace anicoat
