// The fit of the parametric anisotropy model at a glance (after Filip et al. 2021, Fig. 15).
#pragma once

#include <string>
#include <vector>

#include "anicoat/core/dataset/image.h"
#include "anicoat/core/geometry/grid.h"
#include "anicoat/core/model/aniso_params.h"
#include "anicoat/core/model/params_file.h"

namespace anicoat {

// Measured and fitted slices as heat maps over θh × φh in the remapped domain with their
// residual, and azimuthal profiles at a few θh (remapped and linear BRDF on a log axis) with the
// measured cells as dots and the model as lines. Display values for plot::savePng.
Image renderFitFigure(const AngularGrid& grid, const std::vector<double>& measured, const AnisoModelParams& fitted,
                      const FitSummary* summary, const std::string& title);

}  // namespace anicoat
