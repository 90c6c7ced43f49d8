// The render table of each mode for a coating (the render-mode policy): the one place that goes
// through the framework (composition, shift table) and the model.
#pragma once

#include <vector>

#include "anicoat/core/dataset/coating.h"
#include "anicoat/core/framework/render_mode.h"
#include "anicoat/core/shading/render_table.h"

namespace anicoat {

// The table of a mode for a coating, through the framework (composition.h, shift_table.h):
// weighting s = B/B_C(iT) with B composed from B_C and B_A (0 where B_C is 0); shift from
// buildShiftTable(B_C, B); parametric the same with B_A evaluated from `params` (aniso_model.h).
// Throws ValueError / FormatError when the coating lacks a slice the mode needs, or
// parametric is asked without params.
struct AnisoModelParams;
RenderTable modeTable(const Coating& coating, RenderMode mode, const AnisoModelParams* params = nullptr);
// Modes a coating can render without params: reference needs the full set; iso, weight and
// shift need the characteristic slice (weight and shift also the anisotropic slice).
std::vector<RenderMode> availableModes(const Coating& coating);

}  // namespace anicoat
