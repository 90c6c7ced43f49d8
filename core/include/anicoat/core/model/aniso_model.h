// The parametric model of the anisotropic slice (Filip et al. 2021, Sec. 7, Eq. (1)): two lobes
// over (θh, φh) plus an exponential decline, in the intensity-remapped domain of Nielsen, Jensen,
// Ramamoorthi 2015. This header gathers its parts; include the one you need where that is enough.
// The fit itself lives in anicoat_fit (anicoat/fit/fit_model.h), the only Ceres user.
#pragma once

#include "anicoat/core/model/aniso_edit.h"    // setParam, scaleIntensity, scaleWidth, rotate
#include "anicoat/core/model/aniso_eval.h"    // Eq. (1), templated, and slices on a grid
#include "anicoat/core/model/aniso_params.h"  // the parameters, their block and bounds
#include "anicoat/core/model/fit_figure.h"    // renderFitFigure
#include "anicoat/core/model/lobe.h"          // the Lobe concept, LobeType, LobeList
#include "anicoat/core/model/lobes.h"         // the built-in lobes and kLobes
#include "anicoat/core/model/params_file.h"   // the params file and FitSummary
#include "anicoat/core/model/remap.h"         // NJR15 remapping and ρ_ref
#include "anicoat/core/model/transfer.h"      // anisotropy transfer
