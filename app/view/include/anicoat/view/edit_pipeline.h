// The work behind a live edit in the viewer: from model params (or a transferred anisotropic
// slice) to the tables the renderer's table-driven modes read. B_C, φ* and the grid are cached
// per coating, so an edit costs one slice evaluation, one composition and one table build
// (Filip et al. 2021, Sec. 6 steps 3-4 and Sec. 7).
#pragma once

#include <cstddef>
#include <vector>

#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/dataset/coating.h"
#include "anicoat/core/geometry/grid.h"
#include "anicoat/core/framework/shift_table.h"
#include "anicoat/core/shading/table_builder.h"

namespace anicoat {

// The pipeline is the shading's table builder (table_builder.h): the same code builds the
// tables of `anicoat render --mode` (modeTable) and of a live edit.
using EditPipeline = TableBuilder;

// Params a coating opens with: the defaults with ρ_ref from its anisotropic slice
// (defaultRhoRef) so that the remapped model lives in the slice's range.
AnisoModelParams initialParams(const Coating& coating);

}  // namespace anicoat
