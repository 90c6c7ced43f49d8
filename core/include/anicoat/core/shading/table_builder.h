// The one table builder of the table-driven modes: from a coating's B_C and φ* (cached) and an
// anisotropic slice (its own, the parametric model's, or another coating's) to the shift and
// weighting tables. modeTable (render_modes.h) builds every mode's table through it, and the
// viewer's live edits (EditPipeline) are this class, so an edit costs one slice evaluation, one
// composition and one table build (Filip et al. 2021, Sec. 6 steps 3-4 and Sec. 7).
#pragma once

#include <cstddef>
#include <vector>

#include "anicoat/core/dataset/coating.h"
#include "anicoat/core/framework/shift_table.h"
#include "anicoat/core/geometry/grid.h"
#include "anicoat/core/shading/render_table.h"

namespace anicoat {

struct AnisoModelParams;

// An anisotropic slice B_A on the coating's grid (anisoIndex layout) and the φh index of the
// characteristic images within it (φ*).
struct AnisotropySlice {
    std::vector<double> values;
    std::size_t phiStarIndex = 0;
};

class TableBuilder {
public:
    TableBuilder() = default;
    // Caches B_C and φ* of the coating. Throws FormatError when it has no characteristic slice
    // or its azimuth is not on the grid.
    explicit TableBuilder(const Coating& coating);

    bool ready() const { return !m_bc.empty(); }
    const AngularGrid& grid() const { return m_grid; }
    std::size_t phiStarIndex() const { return m_phiStar; }

    // The coating's own slice (FormatError when it has none).
    AnisotropySlice ownSlice(const Coating& coating) const;
    // The model's slice (Eq. 1, linear; Sec. 7). ValueError when the params are invalid.
    AnisotropySlice modelSlice(const AnisoModelParams& params) const;
    // Another coating's anisotropy moved onto `target` (transferAnisotropy, Sec. 8.4): the
    // characteristic images stay, their azimuth label moves to the target azimuth nearest the
    // source's φ*, so the source's orientation is kept.
    static AnisotropySlice transferredSlice(const Coating& source, const Coating& target);

    // Shift table from B_C and B = composeBrdf(B_C, slice) (Sec. 6 steps 3-4, Figs. 11, 13).
    ShiftTable shiftTable(const AnisotropySlice& slice) const;
    // The weighting baseline's per-cell scale B/B_C (fullIndex layout; 0 where B_C = 0), with B
    // composed from the same slice (Fig. 12 right).
    std::vector<float> weightingScale(const AnisotropySlice& slice) const;
    // The render tables of the shift and weighting modes from a slice (shiftRenderTable,
    // characteristicScaledTable of the two above).
    RenderTable shiftRenderTable(const AnisotropySlice& slice) const;
    RenderTable weightingTable(const AnisotropySlice& slice) const;
    // B = composeBrdf(B_C, slice) (fullIndex layout): the mean BRDF the tables reproduce.
    std::vector<double> composed(const AnisotropySlice& slice) const { return compose(slice); }

private:
    std::vector<double> compose(const AnisotropySlice& slice) const;

    AngularGrid m_grid;
    std::vector<double> m_bc;
    std::size_t m_phiStar = 0;
};

}  // namespace anicoat
