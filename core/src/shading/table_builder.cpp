#include "anicoat/core/shading/table_builder.h"

#include "anicoat/core/framework/averaging.h"
#include "anicoat/core/framework/baselines.h"
#include "anicoat/core/framework/composition.h"
#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/util/error.h"

namespace anicoat {

TableBuilder::TableBuilder(const Coating& coating)
    : m_grid(coating.grid), m_bc(characteristicBrdf(coating)), m_phiStar(characteristicPhiIndex(coating)) {}

AnisotropySlice TableBuilder::ownSlice(const Coating& coating) const { return {anisotropicBrdf(coating), m_phiStar}; }

AnisotropySlice TableBuilder::modelSlice(const AnisoModelParams& params) const {
    params.validate();
    return {evaluateSlice(params, m_grid), m_phiStar};
}

AnisotropySlice TableBuilder::transferredSlice(const Coating& source, const Coating& target) {
    if (!source.anisotropic) throw ValueError("anisotropy source '" + source.name + "' has no anisotropic slice");
    Coating moved = transferAnisotropy(source.grid, *source.anisotropic, target);
    return {std::move(moved.anisotropic->values), characteristicPhiIndex(moved)};
}

std::vector<double> TableBuilder::compose(const AnisotropySlice& slice) const {
    ANICOAT_CHECK(ready(), "TableBuilder used before a coating was set");
    // Filip et al. 2021, Sec. 6 step 3: B = B_C · B_A(θh, φh) / B_A(θh, φ*).
    return composeBrdf(m_grid, m_bc, slice.values, slice.phiStarIndex);
}

ShiftTable TableBuilder::shiftTable(const AnisotropySlice& slice) const {
    // Sec. 6 step 4, Fig. 13.
    return buildShiftTable(m_grid, m_bc, compose(slice));
}

std::vector<float> TableBuilder::weightingScale(const AnisotropySlice& slice) const {
    return anicoat::weightingScale(m_grid, m_bc, compose(slice));
}

RenderTable TableBuilder::shiftRenderTable(const AnisotropySlice& slice) const {
    const ShiftTable s = shiftTable(slice);
    return anicoat::shiftRenderTable(m_grid, s.source, s.scale);
}

RenderTable TableBuilder::weightingTable(const AnisotropySlice& slice) const {
    return characteristicScaledTable(m_grid, weightingScale(slice));
}

}  // namespace anicoat
