#include "anicoat/core/shading/render_modes.h"

#include <array>
#include <string>

#include "anicoat/core/framework/averaging.h"
#include "anicoat/core/framework/reconstruct.h"
#include "anicoat/core/framework/shift_table.h"
#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/shading/table_builder.h"
#include "anicoat/core/util/error.h"

namespace anicoat {

namespace {

RenderTable referenceModeTable(const Coating& coating, const ModeTableInputs&) { return referenceTable(coating.grid); }

RenderTable isotropicModeTable(const Coating& coating, const ModeTableInputs&) { return isotropicTable(coating.grid); }

// table_builder.h, the builder of the viewer's live edits: B = composeBrdf(B_C, B_A) with B_A the
// coating's own slice or the model's (Sec. 6 step 3, Sec. 7), then the shift table (step 4).
RenderTable shiftOf(const Coating& coating, const TableBuilder& builder, const AnisotropySlice& slice,
                    bool colourTrue) {
    if (!colourTrue) return builder.shiftRenderTable(slice);
    ShiftTable shift = builder.shiftTable(slice);
    colourTrueGains(shift, characteristicBrdfRgb(coating));
    return shiftRenderTable(coating.grid, shift.source, shift.scale, shift.channelGain);
}

RenderTable shiftModeTable(const Coating& coating, const ModeTableInputs& in) {
    const TableBuilder builder(coating);
    return shiftOf(coating, builder, builder.ownSlice(coating), in.colourTrue);
}

RenderTable weightingModeTable(const Coating& coating, const ModeTableInputs&) {
    const TableBuilder builder(coating);
    return builder.weightingTable(builder.ownSlice(coating));
}

RenderTable parametricModeTable(const Coating& coating, const ModeTableInputs& in) {
    const TableBuilder builder(coating);
    return shiftOf(coating, builder, builder.modelSlice(*in.params), in.colourTrue);
}

// The one list of the builtin modes (render_mode.h): a new builtin mode is one row here and its
// table builder above (and a RenderMode constant when code names it).
constexpr RenderModeNeeds kFullSet{.full = true};
constexpr RenderModeNeeds kCharacteristic{.characteristic = true};
constexpr RenderModeNeeds kBothSlices{.characteristic = true, .anisotropic = true};
constexpr RenderModeNeeds kModel{.characteristic = true, .model = true};
constexpr std::array<RenderModeSpec, 5> kBuiltinRenderModes{{
    {RenderMode::Reference, "reference", "", kFullSet, &referenceModeTable, nullptr},
    {RenderMode::Shift, "shift", "", kBothSlices, &shiftModeTable, &reconstructShift},
    {RenderMode::Isotropic, "iso", "isotropic", kCharacteristic, &isotropicModeTable, &reconstructIsotropic},
    {RenderMode::Weighting, "weight", "weighting", kBothSlices, &weightingModeTable, &reconstructWeighting},
    {RenderMode::Parametric, "parametric", "", kModel, &parametricModeTable, nullptr},
}};

// The RenderMode constants are the rows' positions (the registry's handles).
constexpr bool constantsAreRows() {
    for (std::size_t i = 0; i < kBuiltinRenderModes.size(); ++i)
        if (kBuiltinRenderModes[i].mode.id() != i) return false;
    return true;
}
static_assert(constantsAreRows());

}  // namespace

std::span<const RenderModeSpec> builtinRenderModes() { return kBuiltinRenderModes; }

RenderTable modeTable(const Coating& coating, RenderMode mode, const AnisoModelParams* params, bool colourTrue) {
    const RenderModeSpec& m = renderModeSpec(mode);
    const std::string name(m.name);
    if (m.needs.characteristic && !coating.characteristic)
        throw ValueError("mode " + name + " needs the coating's characteristic slice");
    if (m.needs.full && !coating.full) throw ValueError("mode " + name + " needs the coating's full set");
    if (m.needs.model && !params) throw ValueError("mode " + name + " needs model params (parameter 'params')");
    if (m.needs.anisotropic && !coating.anisotropic)
        throw ValueError("mode " + name + " needs the coating's anisotropic slice");
    return m.table(coating, {params, colourTrue});
}

std::vector<RenderMode> availableModes(const Coating& coating) {
    std::vector<RenderMode> modes;
    for (const RenderModeSpec& m : renderModes())
        if (!m.needs.model && (!m.needs.full || coating.full) && (!m.needs.characteristic || coating.characteristic) &&
            (!m.needs.anisotropic || coating.anisotropic))
            modes.push_back(m.mode);
    return modes;
}

}  // namespace anicoat
