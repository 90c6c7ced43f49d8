// Tile sampling with the footprint statistics of the real coating (Filip et al. 2021 tiles are
// 6.3 mm of coating at 42 µm a pixel; a rendered pixel covers anything from a fraction of a
// texel to many tiles). Two parts, both used by the GL renderer (shaders/common_tiling.glsl) and
// the CPU reference (cpu_render.cpp) alike:
//
// 1. Stochastic tiling without repetition: every tile-sized cell of the surface's tile
//    coordinate reads the (periodic) tile at its own random offset, a hash of the cell. The
//    lattice of a plain repeat disappears; the marginal statistics are the tile's own, since an
//    offset of a periodic tile is the same tile. This is the random-offset tiling of Heitz &
//    Neyret 2018 ("High-performance by-example noise using a histogram-preserving blending
//    operator", HPG) without their blending band: the tiles are periodic and sparkle is white at
//    the cell scale, so a seam shows only as flakes cut along a line, and one fetch per image
//    stays one fetch.
// 2. Footprint variance: the mip chain's box averages are the right pixel values for a pixel of
//    2^L texels (the mean of the coating under it), but a trilinear lookup blends 4–8 of them
//    and so lowers the standard deviation (to about 2/3 for uncorrelated texels), and past the
//    level where a tile still has 8 × 8 texels the levels hold too few values to have any
//    spread left: the mean level returns a constant. We sample at most that reliable level and
//    rescale the deviation from the mean, v = μ + g(lod) (s − μ) (the variance-preserving
//    linear blend of Heitz & Neyret 2018, Sec. 3, and Deliot & Heitz 2019, "Procedural stochastic
//    textures by tiling and blending", GPU Zen 2), with g chosen so that the sample's spread is
//    that of a box pixel of the footprint: measured on the mip levels up to the reliable level,
//    and beyond it falling as 1 / footprint (the average of independent patches, since the tile
//    is decorrelated beyond a few texels).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>

#include "anicoat/core/dataset/coating.h"
#include "anicoat/core/dataset/image.h"

namespace anicoat {

// The random offset (in tiles, [0, 1)²) of the cell ⌊tile⌋. An integer hash (Jarzynski & Olano
// 2020, "Hash functions for GPU rendering", pcg2d) on the cell's two's-complement coordinates,
// identical in GLSL (common_tiling.glsl).
glm::dvec2 stochasticTileOffset(const glm::dvec2& tile);

struct FootprintModel {
    static constexpr double kLodStep = 0.25;
    static constexpr int kSteps = 64;    // lod 0 … 15.75
    double reliableLod = 0.0;            // the highest lod sampled; beyond it only g changes
    std::vector<float> gain;             // g at lod k · kLodStep, kSteps entries
    double gainAt(double lod) const;     // linear in lod, clamped to the table
    double sampledLod(double lod) const { return lod < reliableLod ? lod : reliableLod; }
};

// The gain table for a set of tiles (the same images the atlas holds, half-rounded as uploaded):
// up to 16 images spread over the set, each with its own box mip chain, sampled trilinearly at
// 4096 random positions per lod step. `maxSampledLod` caps the reliable level (the padded
// atlas stores image levels only up to kAtlasMaxLod). Deterministic.
FootprintModel buildFootprintModel(const std::vector<const Image*>& tiles, double maxSampledLod);

// The model of a coating, whichever tiles a mode reads: built from its characteristic slice
// when it has one, else from its full set, so that every mode and atlas (and the GL renderer
// and the CPU reference) use the same gains.
FootprintModel buildFootprintModel(const Coating& coating, double maxSampledLod);

}  // namespace anicoat
