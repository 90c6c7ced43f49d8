#include "anicoat/view/edit_pipeline.h"

#include "anicoat/core/framework/averaging.h"
#include "anicoat/core/framework/composition.h"
#include "anicoat/core/util/error.h"

namespace anicoat {

EditPipeline::EditPipeline(const Coating& coating)
    : m_grid(coating.grid), m_bc(characteristicBrdf(coating)), m_phiStar(characteristicPhiIndex(coating)) {}

AnisotropySlice EditPipeline::ownSlice(const Coating& coating) const {
    return {anisotropicBrdf(coating), m_phiStar};
}

AnisotropySlice EditPipeline::modelSlice(const AnisoModelParams& params) const {
    params.validate();
    return {evaluateSlice(params, m_grid), m_phiStar};
}

AnisotropySlice EditPipeline::transferredSlice(const Coating& source, const Coating& target) {
    if (!source.anisotropic)
        throw ValueError("anisotropy source '" + source.name + "' has no anisotropic slice");
    Coating moved = transferAnisotropy(source.grid, *source.anisotropic, target);
    return {std::move(moved.anisotropic->values), characteristicPhiIndex(moved)};
}

std::vector<double> EditPipeline::compose(const AnisotropySlice& slice) const {
    ANICOAT_CHECK(ready(), "EditPipeline used before a coating was set");
    // Filip et al. 2021, Sec. 6 step 3: B = B_C · B_A(θh, φh) / B_A(θh, φ*).
    return composeBrdf(m_grid, m_bc, slice.values, slice.phiStarIndex);
}

ShiftTable EditPipeline::shiftTable(const AnisotropySlice& slice) const {
    // Sec. 6 step 4, Fig. 13.
    return buildShiftTable(m_grid, m_bc, compose(slice));
}

std::vector<float> EditPipeline::weightingScale(const AnisotropySlice& slice) const {
    const std::vector<double> b = compose(slice);
    std::vector<float> scale(b.size(), 0.0f);
    const std::size_t nPhi = m_grid.nPhi_h();
    for (std::size_t i = 0; i < b.size(); ++i) {
        const double bc = m_bc[i / nPhi];  // fullIndex / nφh = charIndex
        scale[i] = bc > 0.0 ? static_cast<float>(b[i] / bc) : 0.0f;
    }
    return scale;
}

AnisoModelParams initialParams(const Coating& coating) {
    AnisoModelParams p;
    if (coating.anisotropic && !coating.anisotropic->values.empty())
        p.rhoRef = defaultRhoRef(coating.anisotropic->values);
    return p;
}

}  // namespace anicoat
