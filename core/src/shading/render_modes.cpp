#include "anicoat/core/shading/render_modes.h"

#include <string>

#include "anicoat/core/framework/averaging.h"
#include "anicoat/core/framework/shift_table.h"
#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/shading/table_builder.h"
#include "anicoat/core/util/error.h"

namespace anicoat {

RenderTable modeTable(const Coating& coating, RenderMode mode, const AnisoModelParams* params, bool colourTrue) {
    const AngularGrid& g = coating.grid;
    if (mode != RenderMode::Reference && !coating.characteristic)
        throw ValueError(std::string("mode ") + renderModeName(mode) + " needs the coating's characteristic slice");
    // No default: a new RenderMode is a -Wswitch warning here until it has its table.
    switch (mode) {
        case RenderMode::Reference:
            if (!coating.full) throw ValueError("mode reference needs the coating's full set");
            return referenceTable(g);
        case RenderMode::Isotropic: return isotropicTable(g);
        case RenderMode::Weighting:
        case RenderMode::Shift:
        case RenderMode::Parametric: {
            // table_builder.h, the builder of the viewer's live edits: B = composeBrdf(B_C, B_A)
            // with B_A the coating's own slice or the model's (Sec. 6 step 3, Sec. 7).
            const TableBuilder builder(coating);
            AnisotropySlice slice;
            if (mode == RenderMode::Parametric) {
                if (!params) throw ValueError("mode parametric needs model params (parameter 'params')");
                slice = builder.modelSlice(*params);
            } else {
                if (!coating.anisotropic)
                    throw ValueError(std::string("mode ") + renderModeName(mode) +
                                     " needs the coating's anisotropic slice");
                slice = builder.ownSlice(coating);
            }
            if (mode == RenderMode::Weighting) return builder.weightingTable(slice);
            if (!colourTrue) return builder.shiftRenderTable(slice);
            ShiftTable shift = builder.shiftTable(slice);
            colourTrueGains(shift, characteristicBrdfRgb(coating));
            return shiftRenderTable(g, shift.source, shift.scale, shift.channelGain);
        }
    }
    throw ValueError("unknown render mode");
}

std::vector<RenderMode> availableModes(const Coating& coating) {
    std::vector<RenderMode> modes;
    if (coating.full) modes.push_back(RenderMode::Reference);
    if (coating.characteristic) {
        modes.push_back(RenderMode::Isotropic);
        if (coating.anisotropic) {
            modes.push_back(RenderMode::Weighting);
            modes.push_back(RenderMode::Shift);
        }
    }
    return modes;
}

}  // namespace anicoat
