// The GPU tile atlas: how tiles are packed into texture array layers with wrap padding, their mip
// chain and mean level, and the level a footprint samples. The CPU reference builds the same
// levels, so both filter alike.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include <glm/vec3.hpp>

#include "anicoat/core/dataset/image.h"
#include "anicoat/core/geometry/grid.h"
#include "anicoat/core/shading/render_table.h"
#include "anicoat/core/util/half.h"

namespace anicoat {

// Tile atlas: one tile per array layer where the layer limit allows (the hardware wraps it), else
// several per layer, each padded with its own wrapped content so that hardware bilinear filtering
// and the mip chain never mix neighbouring tiles.

inline constexpr int kAtlasMaxLod = 3;  // mip levels 0..3 hold the tiles' images
// Level 4 holds each cell filled with its tile's mean: trilinear filtering between level 3 and
// this level is the fade to the mean, so a lookup needs no separate mean fetch (atlasLevel).
inline constexpr int kAtlasMeanLevel = kAtlasMaxLod + 1;
// 12 texels of wrap padding: at level 3 (8:1) the bilinear footprint reaches 1.5 level-3 texels
// = 12 level-0 texels outside the tile, so every texel that can be fetched is a wrapped copy.
inline constexpr int kAtlasPad = 12;

struct AtlasLayout {
    int tileW = 0, tileH = 0;
    // One tile per layer (when the tiles fit the layer limit): no padding, the layer is the tile,
    // the hardware's repeat wrap tiles it and the mip chain runs down to 1 × 1 (the tile mean).
    // Otherwise several padded cells per layer, image levels 0..kAtlasMaxLod and the mean level.
    bool oneTilePerLayer = false;
    // Texture arrays the tiles alternate between (one tile per layer only): tile k is layer
    // k / arrays of array k % arrays. Two let a full paper set (2160 tiles) use one tile per
    // layer under a 2048-layer limit; see atlasArrays.
    int arrays = 1;
    int pad = kAtlasPad;       // wrap padding around each tile in its cell (0 for one tile per layer)
    int cellW = 0, cellH = 0;  // tile + 2 pad, rounded up to a multiple of 2^kAtlasMeanLevel
    int cols = 0, rows = 0;    // cells per layer
    int layers = 0;            // per array
    int layerW = 0, layerH = 0;
    int levelCount = kAtlasMeanLevel + 1;
    std::size_t tiles = 0;
    int tilesPerLayer() const { return cols * rows; }
    int levels() const { return levelCount; }
    // Level sizes as OpenGL defines them: max(1, ⌊size / 2^L⌋).
    int levelWidth(int level) const { return std::max(1, layerW >> level); }
    int levelHeight(int level) const { return std::max(1, layerH >> level); }
    // Bytes of one RGBA16F copy with all stored levels, all arrays.
    std::size_t bytesRgba16f() const;
    // The same as RGB16F (what the renderer uploads: 3/4 of it).
    std::size_t bytesRgb16f() const;
};

// One tile per layer when `tiles` ≤ maxArrays × maxLayers (in as few arrays as that needs);
// otherwise packs them into as few layers of one array as the limits allow (then as square
// layers as possible). Throws ValueError when they cannot fit.
AtlasLayout makeAtlasLayout(std::size_t tiles, int tileW, int tileH, int maxLayers, int maxTextureSize,
                            int maxArrays = 1);

// The texture arrays a tile source may be split into: 2 for the full set when nφh is even, so
// that a lookup's two φh neighbours (fullIndex differs by 1, or by nφh − 1 at the wrap: always
// one even, one odd image) fall into different arrays and every fragment reads each array
// equally often; 1 otherwise. Tables on a split atlas must keep that property
// (alternatesAlongPhi).
int atlasArrays(TileSource source, const AngularGrid& grid);
bool alternatesAlongPhi(const RenderTable& table, const AngularGrid& grid);

// One layer of the atlas at every stored level, RGBA float (alpha 1).
// One tile per layer: level 0 is the tile, level L the area average of the periodic level L−1
// over the texels of the smaller size (the 2×2 box where sizes halve exactly), so every level
// keeps the tile's mean and wraps seamlessly. Padded cells: level 0 holds each tile with its
// wrapped padding; level L ≤ kAtlasMaxLod is the 2×2 box average of level L−1; level
// kAtlasMeanLevel holds every cell filled with its tile's mean.
struct AtlasLayer {
    std::vector<std::vector<float>> levels;  // levels[L]: levelWidth(L) × levelHeight(L) × 4
};
// With one tile per layer, `layer` is the tile index (its array and layer follow from arrays).
AtlasLayer buildAtlasLayer(const AtlasLayout& layout, const std::vector<const Image*>& tiles, int layer,
                           bool roundToHalf);

// The half an atlas texel holds: the nearest IEEE half, saturating at ±65504 (a tile brighter
// than the half range keeps its largest value instead of turning infinite).
inline Half atlasHalf(float v) {
    const float a = std::fabs(v);
    return a >= 65504.0f && std::isfinite(a) ? toHalf(std::copysign(65504.0f, v)) : toHalf(v);
}
// One RGBA float level of buildAtlasLayer as RGB halves (atlasHalf), for a GL_RGB16F upload with
// GL_HALF_FLOAT data: 6 bytes a texel instead of 16 to transfer, 6 instead of 8 to store.
std::vector<Half> atlasLevelToRgbHalf(const std::vector<float>& rgba);

// The per-image spatial means (RGB), used where a pixel covers more than 2^kAtlasMaxLod texels.
std::vector<glm::vec3> tileMeans(const std::vector<const Image*>& tiles);

// The atlas level sampled for a footprint level `lod` (mipLevel): the level itself up to
// kAtlasMaxLod; beyond it, a linear fade to the mean level as the footprint grows to a whole tile
// (at lod = log2 of the tile size, at least one level later).
inline double atlasFadeSpan(int tileW, int tileH) {
    return std::max(1.0, std::log2(static_cast<double>(std::max(tileW, tileH))) - kAtlasMaxLod);
}
inline double atlasLevel(double lod, double fadeSpan) {
    if (lod <= kAtlasMaxLod) return std::max(lod, 0.0);
    return kAtlasMaxLod + std::min((lod - kAtlasMaxLod) / fadeSpan, 1.0);
}

// The mip level the renderer uses for a footprint of `texelsPerPixel` level-0 texels.
inline double mipLevel(double texelsPerPixel) { return texelsPerPixel > 1.0 ? std::log2(texelsPerPixel) : 0.0; }

}  // namespace anicoat
