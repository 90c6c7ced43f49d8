// BRDF composition from the two capture slices (Filip et al. 2021, Sec. 6, step 3, Fig. 11):
// the characteristic slice B_C(θh, θd) replicated over φh and weighted row-wise by the
// anisotropic slice B_A(θh, φh) relative to its characteristic column φ*.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "anicoat/core/geometry/grid.h"

namespace anicoat {

// Denominator guard: B_A(θh, φ*) is raised to at least kCompositionRelativeFloor × max(B_A)
// (and kCompositionAbsoluteFloor), so an exactly black φ* cell cannot divide by zero. The floor
// is near-absolute (10⁻⁹ of the slice maximum): the synthetic presets' slices span 1.2·10³ and
// a fitted, edited model (`edit --scale-intensity 3` on aligned-gold) reaches 10⁴ and more, so a
// relative floor that claims to sit "below any diffuse floor" does not exist. Rows it raises are
// reported (guardedCompositionRows, ReconstructSummary::guardedRows, a warning line in
// `anicoat reconstruct`).
inline constexpr double kCompositionRelativeFloor = 1e-9;
inline constexpr double kCompositionAbsoluteFloor = 1e-12;

// 1.5: the refractive index of a clear coat binder (and the synthetic coatings' default).
inline constexpr double kDefaultBinderIndex = 1.5;

enum class CompositionRule {
    // Filip et al. 2021, Fig. 11: B = B_C(θh, θd) · B_A(θh, φh) / B_A(θh, φ*). Assumes the
    // azimuthal ratio measured at θd = 0 holds unchanged at every θd.
    Paper,
    // The azimuthal ratio looked up where the flakes see the same direction: effect pigments sit
    // under a clear binder, so the half vector a flake must align with is the internal one
    // (both directions refracted, Snell). A target (θh, θd, φh) whose internal half vector has
    // elevation θ' takes the ratio of the θd = 0 row whose internal elevation is θ'
    // (θh' = asin(n · sin θ'), linear between rows). With φd fixed at 90° the internal half
    // vector keeps the azimuth φh. At θd = 0 θh' = θh, so B = B_A there as with the paper's rule;
    // at φ* the ratio is 1 and B = B_C exactly.
    Internal,
};

struct CompositionOptions {
    CompositionRule rule = CompositionRule::Paper;
    // Internal only: refractive index of the binder (1 = no binder: the external half vector).
    double binderIndex = kDefaultBinderIndex;
    // Internal only: subtract an azimuth-independent floor before taking the ratio,
    // B = F₀ + (B_C − F₀) · (A(φh) − F₀) / (A(φ*) − F₀), F₀ the smallest value of B_A and of the
    // θd = 0 column of B_C (a Lambert floor under the lobe; the paper's rule scales the floor with
    // the lobe, which is what fails on a GGX + Lambert BRDF at large θd).
    bool separateFloor = true;
    void validate() const;  // ValueError unless binderIndex is finite and in [1, 3]
};

// B(θh, θd, φh) = B_C(θh, θd) · B_A(θh, φh) / B_A(θh, φ*), AngularGrid::fullIndex layout.
// At φh = φ* the result is B_C exactly; at θd = 0 it is B_A wherever B_C(θh, 0) = B_A(θh, φ*).
// `bc` is charIndex layout, `ba` anisoIndex layout. Throws ValueError when the sizes disagree
// with the grid, φ* is out of range, a value is NaN, infinite or negative, or B_A is all zero.
std::vector<double> composeBrdf(const AngularGrid& grid, const std::vector<double>& bc, const std::vector<double>& ba,
                                std::size_t phiStarIndex);

// The same by the chosen rule; CompositionRule::Paper gives exactly the four-argument result.
std::vector<double> composeBrdf(const AngularGrid& grid, const std::vector<double>& bc, const std::vector<double>& ba,
                                std::size_t phiStarIndex, const CompositionOptions& options);

// Number of θh rows whose B_A(θh, φ*) was raised by the guard.
std::size_t guardedCompositionRows(const AngularGrid& grid, const std::vector<double>& ba, std::size_t phiStarIndex);
// Per θh row: whether the guard raised B_A(θh, φ*).
std::vector<bool> guardedCompositionRowMask(const AngularGrid& grid, const std::vector<double>& ba,
                                            std::size_t phiStarIndex);

// "paper" | "internal"; ValueError naming the accepted words otherwise.
CompositionRule parseCompositionRule(const std::string& word);
const char* compositionName(CompositionRule rule);

}  // namespace anicoat
