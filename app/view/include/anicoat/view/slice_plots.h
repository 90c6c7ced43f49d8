// The data behind the viewer's live plots (after Filip et al. 2021, Fig. 15): the anisotropic
// slice over θh × φh in the remapped domain (NJR15) as measured, as the model gives it and their
// residual, and azimuthal profiles at a few θh. Window-free, so it is tested and benchmarked
// headless; viewer_app.cpp only draws it.
#pragma once

#include <cstddef>
#include <vector>

#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/geometry/grid.h"

namespace anicoat {

struct SlicePlots {
    std::size_t rows = 0, cols = 0;        // θh, φh (AngularGrid::anisoIndex layout)
    std::vector<double> measured;          // remap(slice, ρ_ref of the params); empty without a slice
    std::vector<double> model;             // the model, remapped
    std::vector<double> residual;          // model − measured; empty without a slice
    double lo = 0.0, hi = 1.0;             // common colour range of measured and model
    double residualMax = 0.0;              // the residual's range is ±residualMax
    double rmse = 0.0;                     // of the residual (remapped units)
    std::vector<std::size_t> profileRows;  // θh rows of the azimuthal profiles
};

// Keeps the plots of the current params: update() recomputes what the params changed (the
// measured side only when ρ_ref or the slice changed). `measured` may be null (no slice).
class SlicePlotCache {
public:
    // True when anything was recomputed.
    bool update(const AngularGrid& grid, const std::vector<double>* measured, const AnisoModelParams& params);
    const SlicePlots& plots() const { return m_plots; }
    void clear() { m_valid = false; }

private:
    SlicePlots m_plots;
    bool m_valid = false;
    AnisoModelParams m_params;
    const std::vector<double>* m_measured = nullptr;
    std::size_t m_measuredSize = 0;
};

// Indices of up to `count` rows spread over [0, rows) from the specular row on (the paper's
// profiles at a few θh).
std::vector<std::size_t> profileRowsOf(std::size_t rows, std::size_t count = 4);

}  // namespace anicoat
