// BRDF composition from the two capture slices (Filip et al. 2021, Sec. 6, step 3, Fig. 11):
// the characteristic slice B_C(θh, θd) replicated over φh and weighted row-wise by the
// anisotropic slice B_A(θh, φh) relative to its characteristic column φ*.
#pragma once

#include <cstddef>
#include <vector>

#include "anicoat/core/grid.h"

namespace anicoat {

// Denominator guard: B_A(θh, φ*) is raised to at least kCompositionRelativeFloor × max(B_A)
// (and kCompositionAbsoluteFloor), so a black φ* cell cannot blow a whole row up. 1e-4 of the
// slice maximum is below the diffuse floor of every coating we handle (the specular peak is at
// most ~10^3 × the floor), so real data never reach the guard.
inline constexpr double kCompositionRelativeFloor = 1e-4;
inline constexpr double kCompositionAbsoluteFloor = 1e-12;

// B(θh, θd, φh) = B_C(θh, θd) · B_A(θh, φh) / B_A(θh, φ*), AngularGrid::fullIndex layout.
// At φh = φ* the result is B_C exactly; at θd = 0 it is B_A wherever B_C(θh, 0) = B_A(θh, φ*).
// `bc` is charIndex layout, `ba` anisoIndex layout. Throws ValueError when the sizes disagree
// with the grid, φ* is out of range, a value is NaN, infinite or negative, or B_A is all zero.
std::vector<double> composeBrdf(const AngularGrid& grid, const std::vector<double>& bc,
                                const std::vector<double>& ba, std::size_t phiStarIndex);

// Number of θh rows whose B_A(θh, φ*) was raised by the guard (0 on any real data).
std::size_t guardedCompositionRows(const AngularGrid& grid, const std::vector<double>& ba, std::size_t phiStarIndex);

}  // namespace anicoat
