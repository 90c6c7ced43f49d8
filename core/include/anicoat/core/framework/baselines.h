// The two reconstructions the shift method is compared with (Filip et al. 2021, Sec. 6 and
// 8.1): the isotropic baseline (one θh × θd subspace for every azimuth, Fig. 14b) and the
// anisotropic weighting of images (Fig. 12 right, the approach the paper rejects).
#pragma once

#include <cstddef>
#include <vector>

#include "anicoat/core/dataset/coating.h"

namespace anicoat {

// The characteristic slice replicated over φh. FormatError without a characteristic slice.
FullSet isotropicBaseline(const Coating& coating);

// For reference data (Fig. 14b): the φh index whose θh × θd subspace of the full set is closest
// to the mean subspace (characteristicSubspaceIndex), and that subspace replicated over φh.
// FormatError without a full set.
std::size_t referenceIsotropicIndex(const Coating& coating);
FullSet referenceIsotropicBaseline(const Coating& coating);

// The weighting baseline's scale of each cell, s = B(iT, θd, φh) / B_C(iT, θd) (fullIndex layout;
// 0 where B_C = 0), with `bc` the characteristic BRDF (charIndex layout) and `b` the composed one:
// the one definition that weightingBaseline and the render tables (TableBuilder) use.
std::vector<float> weightingScale(const AngularGrid& grid, const std::vector<double>& bc, const std::vector<double>& b);

// Anisotropic weighting of images: image (iT, θd, φh) = S_C(iT, θd) · B(iT, θd, φh) / B_C(iT, θd)
// with `b` the composed BRDF (fullIndex layout). A zero B_C cell gives a black image.
// Throws ValueError when `b` disagrees with the grid or holds NaN, infinite or negative values.
FullSet weightingBaseline(const Coating& coating, const std::vector<double>& b);

}  // namespace anicoat
