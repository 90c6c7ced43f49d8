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
// 2. Footprint spread without negative values: the mip chain's box averages are the right pixel
//    values for a pixel of 2^L texels (the mean of the coating under it), but a trilinear lookup
//    blends 4–8 of them and so lowers the standard deviation (to about 2/3 for uncorrelated
//    texels), and past the level where a tile still has 8 × 8 texels the levels hold too few
//    values to have any spread left. A linear gain v = μ + g (s − μ) with g > 1 restores the
//    spread (Heitz & Neyret 2018, Sec. 3) but turns every sample darker than μ (1 − 1 / g)
//    negative, and clamping those biases the mean. Instead the lookup itself keeps the spread:
//    the bilinear weights of each level are sharpened towards nearest-texel weights, w(f) =
//    clamp((f − ½) / r + ½, 0, 1) with a ramp of r texels (r = 1: bilinear, r → 0: nearest;
//    the "sharp bilinear" of pixel-art upscaling). The level read is ⌊lod⌋ (one fetch, as the
//    plain lookup's trilinear is one): nearest weights at level ℓ have exactly the spread of
//    box pixels of 2^ℓ texels; as the footprint grows towards the next level the ramp widens,
//    and where even bilinear weights keep too much spread the blend towards the mean below
//    takes over. The weights are convex, so a sample is never negative, and
//    w(1 − f) = 1 − w(f) gives every texel the same average weight over the uniformly
//    distributed positions of a surface (the stochastic offsets make them uniform), so the
//    mean is the level's mean, the tile's, for any image: mean-preserving without knowing the
//    distribution. Beyond the reliable level the spread must fall further (as 1 / footprint,
//    the average of independent patches) and the linear blend towards the interpolated mean
//    with g ≤ 1 does it, v = (1 − g) μ + g s ≥ 0 (Deliot & Heitz 2019, "Procedural stochastic
//    textures by tiling and blending", GPU Zen 2). The ramp and g are tabulated per lod so that
//    the sample's spread is that of a box pixel of the footprint.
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

// The narrowest ramp, in texels: nearest-texel weights without a division by zero (GLSL alike).
inline constexpr double kMinSharpenRamp = 1.0 / 1024.0;

// The weight of the upper texel at fraction f ∈ [0, 1) between two texel centres, for a ramp of r
// texels (common_tiling.glsl sharpenedWeight).
inline double sharpenedWeight(double f, double ramp) {
    const double w = (f - 0.5) / (ramp > kMinSharpenRamp ? ramp : kMinSharpenRamp) + 0.5;
    return w < 0.0 ? 0.0 : w > 1.0 ? 1.0 : w;
}

// Within a pixel smaller than a texel (magnification) the ramp widens to 1 − ρ texels at ρ
// texels a pixel, so a close-up shows soft flakes and not texel squares; at ρ ≥ 1 the table's.
inline double magnifiedRamp(double ramp, double texelsPerPixel) {
    return texelsPerPixel < 1.0 && 1.0 - texelsPerPixel > ramp ? 1.0 - texelsPerPixel : ramp;
}

struct FootprintModel {
    // Per level ℓ a row of kPerLevel entries at lod ℓ + k / 4, k = 0 … 4 (the last is the limit
    // from below of ℓ + 1, still read at level ℓ): one level is read, never two, so a lookup is
    // one fetch per image.
    static constexpr int kLevels = 16;
    static constexpr int kPerLevel = 5;
    static constexpr int kSteps = kLevels * kPerLevel;
    struct Entry {
        float ramp = 1.0f;  // the sharpened bilinear weights' ramp, texels (1 = bilinear)
        float gain = 1.0f;  // g ≤ 1 of v = μ + g (s − μ)
    };
    double reliableLod = 0.0;  // the highest level read; beyond it only g changes
    std::vector<Entry> table;  // kSteps entries, row after row
    // The level read at footprint `lod`: ⌊lod⌋, at most the reliable level.
    int level(double lod) const;
    Entry at(double lod) const;  // linear within the row of ⌊lod⌋
};

// The table for a set of tiles (the same images the atlas holds, half-rounded as uploaded): up
// to 16 images spread over the set, each with its own box mip chain, sampled with sharpened
// bilinear weights at 2048 random positions per lod step; the ramp is found by bisection on the
// pooled variance. `maxSampledLod` caps the reliable level (the padded
// atlas stores image levels only up to kAtlasMaxLod). Deterministic.
FootprintModel buildFootprintModel(const std::vector<const Image*>& tiles, double maxSampledLod);

// The model of a coating, whichever tiles a mode reads: built from its characteristic slice
// when it has one, else from its full set, so that every mode and atlas (and the GL renderer
// and the CPU reference) use the same gains.
FootprintModel buildFootprintModel(const Coating& coating, double maxSampledLod);

}  // namespace anicoat
