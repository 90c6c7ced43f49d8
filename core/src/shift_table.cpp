#include "anicoat/core/shift_table.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "anicoat/core/angles.h"
#include "anicoat/core/averaging.h"
#include "anicoat/core/error.h"
#include "anicoat/core/parallel.h"

namespace anicoat {

void ShiftOptions::validate() const {
    if (!std::isfinite(maxGain) || maxGain < 1.0)
        throw ValueError("shift option maxGain = " + std::to_string(maxGain) + " must be finite and at least 1");
    if (!std::isfinite(ownGainTolerance) || ownGainTolerance < 1.0)
        throw ValueError("shift option ownGainTolerance = " + std::to_string(ownGainTolerance) +
                         " must be finite and at least 1");
}

namespace {

// Better candidate for "closest at or above": lower value, then nearer iT, then lower index.
bool closerAbove(double v, std::size_t i, double bestV, std::size_t bestI, std::size_t iT) {
    if (v != bestV) return v < bestV;
    const std::size_t d = i > iT ? i - iT : iT - i, bestD = bestI > iT ? bestI - iT : iT - bestI;
    if (d != bestD) return d < bestD;
    return i < bestI;
}

// Better candidate for "brightest": higher value, then nearer iT, then lower index.
bool brighter(double v, std::size_t i, double bestV, std::size_t bestI, std::size_t iT) {
    if (v != bestV) return v > bestV;
    const std::size_t d = i > iT ? i - iT : iT - i, bestD = bestI > iT ? bestI - iT : iT - bestI;
    if (d != bestD) return d < bestD;
    return i < bestI;
}

}  // namespace

ShiftTable buildShiftTable(const AngularGrid& grid, const std::vector<double>& bc, const std::vector<double>& b,
                           const ShiftOptions& options) {
    options.validate();
    const std::size_t nh = grid.nTheta_h(), nd = grid.nTheta_d(), np = grid.nPhi_h();
    checkBrdfValues(bc, nh * nd, "characteristic BRDF B_C");
    checkBrdfValues(b, nh * nd * np, "composed BRDF B");
    if (nh > std::numeric_limits<std::uint16_t>::max())
        throw ValueError("shift table: " + std::to_string(nh) + " theta_h values do not fit a 16-bit source index");

    ShiftTable t;
    t.grid = grid;
    t.source.assign(b.size(), 0);
    t.scale.assign(b.size(), 0.0f);

    std::vector<double> column(nh);
    for (std::size_t id = 0; id < nd; ++id) {
        for (std::size_t ih = 0; ih < nh; ++ih) column[ih] = bc[grid.charIndex(ih, id)];
        const bool columnBlack = *std::max_element(column.begin(), column.end()) <= 0.0;
        for (std::size_t ip = 0; ip < np; ++ip)
            for (std::size_t iT = 0; iT < nh; ++iT) {
                const std::size_t cell = grid.fullIndex(iT, id, ip);
                const double target = b[cell];
                if (columnBlack && target > 0.0)
                    throw ValueError("shift table: the characteristic slice is black at theta_d = " +
                                     std::to_string(radToDeg(grid.theta_d[id])) + " deg but the target at theta_h = " +
                                     std::to_string(radToDeg(grid.theta_h[iT])) + ", phi_h = " +
                                     std::to_string(radToDeg(grid.phi_h[ip])) + " deg is " + std::to_string(target));
                // Filip et al. 2021, Fig. 13, line 7: the candidates are all θh indices (Nearest)
                // or those below iT (the pseudocode's literal i_S < i_T); row 0 keeps its own.
                const std::size_t end = options.search == ShiftSearch::Nearest ? nh : std::max<std::size_t>(iT, 1);
                bool found = false;
                std::size_t above = 0, bright = 0;
                for (std::size_t i = 0; i < end; ++i) {
                    const double v = column[i];
                    if (v >= target && (!found || closerAbove(v, i, column[above], above, iT))) {
                        above = i;
                        found = true;
                    }
                    if (i == 0 || brighter(v, i, column[bright], bright, iT)) bright = i;
                }
                const double own = column[iT];
                const bool keepOwn = target > own && own > 0.0 && target <= options.ownGainTolerance * own;
                if (keepOwn) {
                    above = iT;
                    found = true;
                }
                const std::size_t iS = found ? above : bright;
                const double src = column[iS];
                double s;
                if (src > 0.0) {
                    s = target / src;  // Fig. 13, line 8
                } else {
                    s = target > 0.0 ? std::numeric_limits<double>::infinity() : 1.0;  // black source, black target
                }
                if (!found) {
                    ++t.cappedCells;
                    if (s > options.maxGain) {
                        s = options.maxGain;
                        ++t.gainLimitedCells;
                    }
                }
                t.source[cell] = static_cast<std::uint16_t>(iS);
                t.scale[cell] = static_cast<float>(s);
            }
    }
    return t;
}

void materializeShiftInto(const CharacteristicSlice& slice, const ShiftTable& table, FullSet& out) {
    const AngularGrid& g = table.grid;
    const std::size_t expected = g.nTheta_h() * g.nTheta_d();
    if (slice.images.size() != expected)
        throw FormatError("shift: characteristic slice holds " + std::to_string(slice.images.size()) +
                          " images, the shift table's grid needs " + std::to_string(expected));
    if (table.source.size() != expected * g.nPhi_h() || table.scale.size() != table.source.size())
        throw FormatError("shift: table holds " + std::to_string(table.source.size()) + " cells, its grid needs " +
                          std::to_string(expected * g.nPhi_h()));
    for (const Image& im : slice.images)
        if (!im.sameShape(slice.images.front()) || im.empty())
            throw FormatError("shift: characteristic images differ in size or are empty");

    out.images.resize(table.size());
    const std::size_t np = g.nPhi_h();
    parallelFor(table.size(), [&](std::size_t cell) {
        // fullIndex = (ih · nθd + id) · nφh + ip, so the source's charIndex(iS, id) needs id.
        const std::size_t id = (cell / np) % g.nTheta_d();
        const std::size_t iS = table.source[cell];
        ANICOAT_CHECK(iS < g.nTheta_h(), "shift table source index out of range");
        const Image& src = slice.images[g.charIndex(iS, id)];
        const float s = table.scale[cell];
        Image& dst = out.images[cell];
        if (dst.sameShape(src)) {
            const float* in = src.data();
            float* o = dst.data();
            const std::size_t n = src.values().size();
            for (std::size_t k = 0; k < n; ++k) o[k] = s * in[k];  // Fig. 13, line 9
            return;
        }
        // Copy-construct, then scale in place: no zero fill of the new image, and the second
        // pass runs on a tile that is still in cache (270 KiB at 150 × 150 RGB).
        dst = src;
        if (s != 1.0f) {
            float* o = dst.data();
            const std::size_t n = dst.values().size();
            for (std::size_t k = 0; k < n; ++k) o[k] *= s;  // Fig. 13, line 9
        }
    }, 8);
}

FullSet materializeShift(const CharacteristicSlice& slice, const ShiftTable& table) {
    FullSet out;
    materializeShiftInto(slice, table, out);
    return out;
}

}  // namespace anicoat
