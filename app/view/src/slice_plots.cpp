#include "anicoat/view/slice_plots.h"

#include <algorithm>
#include <cmath>

namespace anicoat {

std::vector<std::size_t> profileRowsOf(std::size_t rows, std::size_t count) {
    std::vector<std::size_t> r;
    if (rows == 0 || count == 0) return r;
    // Rows 0, ~1/6, ~1/3, ~1/2 of the θh range: the highlight lives at small θh (Fig. 15).
    for (std::size_t k = 0; k < count; ++k) {
        const std::size_t i = std::min(rows - 1, k * (rows - 1) / (2 * std::max<std::size_t>(count - 1, 1)));
        if (r.empty() || r.back() != i) r.push_back(i);
    }
    return r;
}

bool SlicePlotCache::update(const AngularGrid& grid, const std::vector<double>* measured,
                            const AnisoModelParams& params) {
    const std::size_t rows = grid.nTheta_h(), cols = grid.nPhi_h();
    const bool measuredChanged = !m_valid || measured != m_measured ||
                                 (measured && measured->size() != m_measuredSize) || params.rhoRef != m_params.rhoRef ||
                                 rows != m_plots.rows || cols != m_plots.cols;
    if (m_valid && !measuredChanged && params == m_params) return false;
    SlicePlots& p = m_plots;
    p.rows = rows;
    p.cols = cols;
    if (measuredChanged) {
        p.measured.clear();
        if (measured && measured->size() == rows * cols) {
            p.measured.resize(rows * cols);
            for (std::size_t ih = 0; ih < rows; ++ih)
                for (std::size_t ip = 0; ip < cols; ++ip) {
                    const std::size_t i = grid.anisoIndex(ih, ip);
                    p.measured[i] = remap((*measured)[i], grid.theta_h[ih], params.rhoRef);
                }
        }
        p.profileRows = profileRowsOf(rows);
    }
    p.model = evaluateSliceRemapped(params, grid);
    // One colour range for measured and model, so that the two maps compare by eye.
    const auto [mlo, mhi] = std::minmax_element(p.model.begin(), p.model.end());
    p.lo = p.model.empty() ? 0.0 : *mlo;
    p.hi = p.model.empty() ? 1.0 : *mhi;
    if (!p.measured.empty()) {
        const auto [lo, hi] = std::minmax_element(p.measured.begin(), p.measured.end());
        p.lo = std::min(p.lo, *lo);
        p.hi = std::max(p.hi, *hi);
    }
    if (!(p.hi > p.lo)) p.hi = p.lo + 1.0;
    p.residual.clear();
    p.residualMax = 0.0;
    p.rmse = 0.0;
    if (!p.measured.empty()) {
        p.residual.resize(p.model.size());
        double sum = 0.0;
        for (std::size_t i = 0; i < p.model.size(); ++i) {
            p.residual[i] = p.model[i] - p.measured[i];
            p.residualMax = std::max(p.residualMax, std::fabs(p.residual[i]));
            sum += p.residual[i] * p.residual[i];
        }
        p.rmse = std::sqrt(sum / std::max<std::size_t>(p.model.size(), 1));
    }
    m_params = params;
    m_measured = measured;
    m_measuredSize = measured ? measured->size() : 0;
    m_valid = true;
    return true;
}

}  // namespace anicoat
