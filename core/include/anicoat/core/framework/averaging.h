// Spatial and spectral averaging (Filip et al. 2021, Sec. 6, step 2): each texture image of a
// coating is reduced to one BRDF value, the Rec.709 luminance Y of its mean RGB. These vectors
// feed the composition, the shift table, the baselines and the validation.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "anicoat/core/dataset/coating.h"

namespace anicoat {

// B_C(θh, θd): mean luminance of every characteristic image, AngularGrid::charIndex layout.
// Throws FormatError when the coating has no characteristic slice or the slice disagrees with
// the grid.
std::vector<double> characteristicBrdf(const Coating& coating);

// Mean RGB of every characteristic image, charIndex layout.
std::vector<std::array<double, 3>> characteristicBrdfRgb(const Coating& coating);

// B_A(θh, φh): the anisotropic slice (already luminance only), AngularGrid::anisoIndex layout.
// Throws FormatError when the slice is missing or disagrees with the grid.
std::vector<double> anisotropicBrdf(const Coating& coating);

// Reference BRDF of a full set: mean luminance of every image, AngularGrid::fullIndex layout.
// Throws FormatError when the coating has no full set or it disagrees with the grid.
std::vector<double> fullBrdf(const Coating& coating);
std::vector<double> fullBrdf(const AngularGrid& grid, const FullSet& full);

// Mean RGB of every image of a full set, fullIndex layout.
std::vector<std::array<double, 3>> fullBrdfRgb(const Coating& coating);

// Index along φh of the characteristic slice's azimuth; FormatError when the slice is missing
// or its azimuth is not a grid value.
std::size_t characteristicPhiIndex(const Coating& coating);

// Throws ValueError naming `what` and the first offending index when `values` has not
// `expected` entries or holds a NaN, infinite or negative value.
void checkBrdfValues(const std::vector<double>& values, std::size_t expected, const std::string& what);

}  // namespace anicoat
