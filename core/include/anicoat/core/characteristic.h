// Choice of the characteristic azimuth φ* (Filip et al. 2021, Sec. 6, step 1): the column of the
// anisotropic slice closest to the mean of all columns. Shared by the synthetic coatings (which
// render the characteristic slice at φ*), the framework and the capture planner.
#pragma once

#include <cstddef>
#include <vector>

#include "anicoat/core/grid.h"

namespace anicoat {

// ε of the log distance: 1e-3 1/sr is far below the diffuse floor of any coating we handle and
// far above half-float noise, so log(ε + B) compresses the specular peak (often 10^3 × the
// floor) without amplifying noise in dark cells.
inline constexpr double kCharacteristicLogEpsilon = 1e-3;

// Distance of each column from the mean column: Σ_θh (log(ε + B(θh, φ)) − log(ε + mean_φ B(θh)))².
// The distance is taken on log(ε + value) so that the specular peak at small θh, orders of
// magnitude brighter than the rest, does not decide the choice alone.
std::vector<double> columnDistancesToMean(const std::vector<double>& values, std::size_t nRows, std::size_t nColumns,
                                          double epsilon = kCharacteristicLogEpsilon);

// Index along φh of the characteristic azimuth of an anisotropic slice laid out as
// AngularGrid::anisoIndex (θh rows, φh columns). Ties go to the lowest index.
std::size_t characteristicAzimuthIndex(const AngularGrid& grid, const std::vector<double>& anisotropic,
                                       double epsilon = kCharacteristicLogEpsilon);

// The same rule over whole θh × θd subspaces of reference data: `meanLuminance` is laid out as
// AngularGrid::fullIndex; returns the φh index whose subspace is closest to the mean subspace.
std::size_t characteristicSubspaceIndex(const AngularGrid& grid, const std::vector<double>& meanLuminance,
                                        double epsilon = kCharacteristicLogEpsilon);

}  // namespace anicoat
