// Choice of the characteristic azimuth φ* from the anisotropic slice (Filip et al. 2021, Sec. 6,
// step 1: the column closest to the mean column; or the column closest to the median column).
// The one place φ* is chosen: the synthetic coatings (which render the characteristic slice at
// φ*), the import of full sets, the capture (from its phase-1 data) and the anisotropy transfer.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "anicoat/core/geometry/grid.h"

namespace anicoat {

// ε of the log distance: 1e-3 1/sr is far above half-float noise, so log(ε + B) compresses the
// specular peak (often 10^3 × the floor) without amplifying noise in dark cells. It is not below
// every diffuse floor: the aligned synthetic coatings' anisotropic slices fall below 1e-3 for
// θh ≥ 75°, where ε flattens the distance.
inline constexpr double kCharacteristicLogEpsilon = 1e-3;

// Distance of each column from the mean column: Σ_θh (log(ε + B(θh, φ)) − log(ε + mean_φ B(θh)))².
// The distance is taken on log(ε + value) so that the specular peak at small θh, orders of
// magnitude brighter than the rest, does not decide the choice alone.
std::vector<double> columnDistancesToMean(const std::vector<double>& values, std::size_t nRows, std::size_t nColumns,
                                          double epsilon = kCharacteristicLogEpsilon);

// Distance of each column from the median column on the same log scale:
// Σ_θh (log(ε + B(θh, φ)) − median_φ log(ε + B(θh, φ)))² (median of an even count: the mean of
// the two middle values).
std::vector<double> columnDistancesToMedian(const std::vector<double>& values, std::size_t nRows, std::size_t nColumns,
                                            double epsilon = kCharacteristicLogEpsilon);

// Which distance picks φ* from the anisotropic slice (the only thing phase 1 of a capture knows).
enum class AzimuthRule {
    // The paper's mean-column rule on log(ε + B) (columnDistancesToMean): on the aligned synthetic
    // coatings it picks an azimuth on the flank of the highlight, ranked 17th–19th of 24 by the
    // full-set error of the composition (docs/framework.md, φ* sensitivity).
    LogMean,
    // The column closest to the median column (columnDistancesToMedian). An aligned coating's
    // highlight covers a minority of the azimuths, so the mean column lies between highlight and
    // plateau (and the mean rule picks the highlight's flank), while the median column is the
    // plateau, where the composition error is near its minimum.
    LogMedian,
};

// The rule wherever φ* is chosen from an anisotropic slice and no rule is asked for (synth,
// import, capture, transfer): the median rule ranks 11th of 24 on average on the aligned presets
// against the paper's 18.5th, at 0.28× its full-set error (docs/framework.md, φ* sensitivity).
inline constexpr AzimuthRule kDefaultAzimuthRule = AzimuthRule::LogMedian;

std::vector<double> azimuthCandidateDistances(const AngularGrid& grid, const std::vector<double>& anisotropic,
                                              AzimuthRule rule);
// Index along φh of the characteristic azimuth of an anisotropic slice laid out as
// AngularGrid::anisoIndex (θh rows, φh columns), by `rule`. Ties go to the lowest index.
std::size_t characteristicAzimuthIndex(const AngularGrid& grid, const std::vector<double>& anisotropic,
                                       AzimuthRule rule = kDefaultAzimuthRule);
// "log-mean" | "log-median"; ValueError naming the accepted words otherwise.
AzimuthRule parseAzimuthRule(const std::string& word);
const char* azimuthRuleName(AzimuthRule rule);

// A text table of the φ* candidates: one line per φh with both rules' distances, the choice of
// each marked (for `anicoat info`).
std::string describeAzimuthCandidates(const AngularGrid& grid, const std::vector<double>& anisotropic);

// The paper's rule (AzimuthRule::LogMean) with another ε of the log distance.
std::size_t characteristicAzimuthIndex(const AngularGrid& grid, const std::vector<double>& anisotropic, double epsilon);

// The same rule over whole θh × θd subspaces of reference data: `meanLuminance` is laid out as
// AngularGrid::fullIndex; returns the φh index whose subspace is closest to the mean subspace.
std::size_t characteristicSubspaceIndex(const AngularGrid& grid, const std::vector<double>& meanLuminance,
                                        double epsilon = kCharacteristicLogEpsilon);

}  // namespace anicoat
