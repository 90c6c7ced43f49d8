// A render table: for each grid cell the image it shows and its scale. Every render mode is one
// (render_modes.h builds them); the GL renderer and the CPU reference read nothing else.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "anicoat/core/dataset/coating.h"
#include "anicoat/core/dataset/image.h"
#include "anicoat/core/geometry/grid.h"

namespace anicoat {

// Render tables: every mode is "image source[iT] scaled by scale[iT]" for each grid cell iT
// (fullIndex layout). Reference: source = iT over the full set. Isotropic: the characteristic
// image of the same (θh, θd), s = 1. Weighting: the same image, s = B/B_C (Filip et al. 2021,
// Sec. 6 step 3). Shift and parametric: the shift table (Sec. 6 step 4, Fig. 13).

enum class TileSource { Full, Characteristic };

struct RenderTable {
    TileSource tiles = TileSource::Characteristic;
    std::vector<std::uint32_t> source;  // image index into the full set or characteristic slice
    std::vector<float> scale;
    // Colour-true shifting (shift_table.h colourTrueGains): an RGB factor per cell on top of
    // `scale`, so the image's mean colour is the composed colour. Empty: one scalar per cell.
    std::vector<std::array<float, 3>> channelGain;
    void validate(const AngularGrid& grid, std::size_t imageCount) const;
};

RenderTable referenceTable(const AngularGrid& grid);
RenderTable isotropicTable(const AngularGrid& grid);
// `scale` in fullIndex layout (B/B_C for the weighting baseline).
RenderTable characteristicScaledTable(const AngularGrid& grid, const std::vector<float>& scale);
// A shift table: θh source indices (iS, same θd) and scales, both in fullIndex layout.
// `channelGain` (fullIndex layout or empty) goes into RenderTable::channelGain.
RenderTable shiftRenderTable(const AngularGrid& grid, const std::vector<std::uint16_t>& sourceTheta_h,
                             const std::vector<float>& scale,
                             const std::vector<std::array<float, 3>>& channelGain = {});

// The images a table refers to, in order.
std::vector<const Image*> tileImages(const Coating& coating, TileSource source);

}  // namespace anicoat
