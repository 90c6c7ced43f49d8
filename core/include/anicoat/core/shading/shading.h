// The shading model shared by the GL renderer (shaders/surface_coating.frag) and the CPU
// reference (cpu_render.h): scene settings, the per-fragment half/difference lookup with
// trilinear interpolation, the render tables that drive every mode, and the tile atlas layout
// with its mip chain. The GLSL side mirrors these functions name for name.
#pragma once

#include <array>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <memory>

#include <glm/vec3.hpp>

#include "anicoat/core/dataset/coating.h"
#include "anicoat/core/util/half.h"
#include "anicoat/core/shading/environment.h"
#include "anicoat/core/geometry/grid.h"
#include "anicoat/core/dataset/image.h"

namespace anicoat {

// ---------------------------------------------------------------------------------------------
// Scene

struct Camera {
    glm::dvec3 eye{0.0, 0.6, 4.2};
    glm::dvec3 target{0.0, 0.0, 0.0};
    glm::dvec3 up{0.0, 1.0, 0.0};
    double fovYDeg = 30.0;  // vertical field of view
    void validate() const;
};

// A point light: radiance = BRDF · cosθi · intensity / r², r in scene units.
struct PointLight {
    glm::dvec3 position{2.5, 3.0, 4.0};
    double intensity = 30.0;
    void validate() const;
};

struct AlignmentField;  // alignment_field.h

enum class AnisotropyAxis {
    UvTangent,       // the mesh's tangent (∂P/∂u)
    WorldDirection,  // a world direction projected onto the tangent plane
};

// A dielectric top interface over the coating (clear coat): it reflects the prefiltered
// environment with exact Fresnel (fresnelDielectric) and the coating beneath receives what it
// transmits, (1 − F(cosθi)) (1 − F(cosθo)) per light. Off for data whose images already contain
// the top-surface reflection (measured coatings: Coating::includesTopReflection).
struct ClearCoat {
    bool enabled = false;
    double ior = 1.5;
    double roughness = 0.03;  // GGX α of the reflection lobe: picks the prefiltered level
    void validate() const;
};

// What fills the pixels no surface covers.
enum class BackgroundMode {
    Colour,       // ShadingSettings::background
    Environment,  // the environment map seen through the pixel
    Blurred,      // the environment at a coarse prefiltered level (kBlurredBackgroundLevel)
};
inline constexpr double kBlurredBackgroundLevel = 5.0;
// The cast shadow's penumbra: that of an area light of angular radius 1 / 3 (about 18°, a
// studio softbox seen from the ground).
inline constexpr double kGroundShadowSoftness = 3.0;

// The display tone curve after exposure (PNG output and the viewer; EXR stays linear): clip
// (clamp to [0, 1]), ACES (Narkowicz 2015's fit of the ACES RRT + ODT), AgX (Sobotka's AgX base
// in Wrensch's polynomial fit, 2023). Each maps linear scene values to linear display values
// in [0, 1]; the sRGB transfer follows.
enum class ToneCurve { Clip, Aces, Agx };
const char* toneCurveName(ToneCurve curve);
ToneCurve parseToneCurve(const std::string& name);  // throws ValueError listing the names
// One channel triple through the curve.
glm::dvec3 applyToneCurve(ToneCurve curve, const glm::dvec3& linear);

// A ground plane under the object (y = its lowest point) with a soft contact shadow: the
// ambient occlusion of the object's bounding ellipsoid (the analytic occlusion of a sphere,
// Quilez 2014, in the ellipsoid's normalized frame) and each light's cast shadow of the same
// ellipsoid (cpu_render.h ellipsoidShadow); radiance = albedo/π · Σ lights' cosine irradiance ·
// shadow · (1 − occlusion)², fading into the background beyond `radius` × the object size.
struct GroundPlane {
    bool enabled = false;
    double albedo = 0.15;
    double height = 0.0;                    // y of the plane
    glm::dvec3 centre{0.0}, halfExtent{1.0};  // the object's bounding box (the occluder)
    double fadeRadius = 4.0;                // in bounding radii
    void validate() const;
};

struct ShadingSettings {
    Camera camera;
    PointLight light;
    double alignmentDeg = 0.0;  // rotation of the anisotropy tangent about the normal
    AnisotropyAxis axis = AnisotropyAxis::UvTangent;
    glm::dvec3 axisDirection{0.0, 0.0, 1.0};  // for WorldDirection
    double metresPerUnit = 0.01;              // physical size of one scene unit
    glm::dvec3 background{0.0, 0.0, 0.0};     // linear RGB where no surface is hit
    // Environment lighting (environment.h): the directional lights it was cut into, shaded
    // like the point light and added to it; the map itself for the coat and the background.
    std::vector<DirectionalLight> lights;
    // The environment's low-frequency rest that `lights` miss (environmentRemainder), shaded as
    // its SH irradiance × the coating's directional albedo at the view angle (tableAlbedo).
    ShCoefficients lightRemainder{};
    std::shared_ptr<const EnvironmentMap> environment;
    double environmentRotationDeg = 0.0;  // about +y, as the lights were made
    double environmentIntensity = 1.0;
    ClearCoat coat;
    BackgroundMode backgroundMode = BackgroundMode::Colour;
    GroundPlane ground;
    // An alignment field (alignment_field.h) replaces axis / axisDirection when set; alignmentDeg
    // is added to its rotation. Shared and immutable, so copies of the settings stay cheap.
    std::shared_ptr<const AlignmentField> field;
    // Stochastic tiling and footprint variance (tile_sampling.h); false: the plain repeated
    // tile and its mip chain (the tile mean at a distance).
    bool footprintStatistics = true;
    void validate() const;
};

// The local shading frame: n = z, t = x (φ = 0), b = y (MERL convention, halfdiff.h).
struct ShadingFrame {
    glm::dvec3 t, b, n;
};

// Frame from a normal and a raw tangent (orthogonalized, then rotated by `alignment` radians
// about n). For WorldDirection the raw tangent is the direction projected onto the plane; when
// it is parallel to n the uv tangent is used instead.
ShadingFrame shadingFrame(const glm::dvec3& normal, const glm::dvec3& uvTangent, const ShadingSettings& s);

// The lookup angles of one fragment. θd = angle(ωi, h) (Rusinkiewicz 1998); φd is not looked
// up: it is fixed by the capture (Filip et al. 2021, Sec. 4).
struct LookupAngles {
    double theta_h = 0.0, phi_h = 0.0, theta_d = 0.0;
    double cosTheta_i = 0.0, cosTheta_o = 0.0;
};
LookupAngles lookupAngles(const glm::dvec3& wiLocal, const glm::dvec3& woLocal);

// ---------------------------------------------------------------------------------------------
// Trilinear lookup over the grid

// A uniform grid as the shader sees it: start, step and count per axis.
struct UniformAxes {
    double theta_h0 = 0, dTheta_h = 0, theta_d0 = 0, dTheta_d = 0, phi_h0 = 0, dPhi_h = 0;
    int nTheta_h = 0, nTheta_d = 0, nPhi_h = 0;
};
// Throws ValueError when an axis is not uniform (within 1e-6 rad) or φh does not cover the full
// circle (nφh · Δφh = 2π); the GL renderer needs both.
UniformAxes uniformAxes(const AngularGrid& grid);

// The eight (θh, θd, φh) grid corners around a lookup, with weights summing to 1.
// Clamping (documented in docs/renderer.md): θh and θd outside the captured range take the
// nearest captured value (the edge image, no extrapolation); φh wraps around the circle.
struct Corner {
    int ih, id, ip;
    double weight;
};
std::array<Corner, 8> lookupCorners(const UniformAxes& axes, double theta_h, double theta_d, double phi_h);

// ---------------------------------------------------------------------------------------------
// Render tables: every mode is "image source[iT] scaled by scale[iT]" for each grid cell iT
// (fullIndex layout). Reference: source = iT over the full set. Isotropic: the characteristic
// image of the same (θh, θd), s = 1. Weighting: the same image, s = B/B_C (Filip et al. 2021,
// Sec. 6 step 3). Shift and parametric: the shift table (Sec. 6 step 4, Fig. 13).

enum class RenderMode { Reference, Shift, Isotropic, Weighting, Parametric };
const char* renderModeName(RenderMode mode);
RenderMode parseRenderMode(const std::string& name);  // throws ValueError listing the names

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

// The table of a mode for a coating, through the framework (composition.h, shift_table.h):
// weighting s = B/B_C(iT) with B composed from B_C and B_A (0 where B_C is 0); shift from
// buildShiftTable(B_C, B); parametric the same with B_A evaluated from `params` (aniso_model.h).
// Throws ValueError / FormatError when the coating lacks a slice the mode needs, or
// parametric is asked without params.
// With `colourTrue`, shift and parametric tables carry colour-true gains (colourTrueGains).
struct AnisoModelParams;
RenderTable modeTable(const Coating& coating, RenderMode mode, const AnisoModelParams* params = nullptr,
                      bool colourTrue = false);
// The directional albedo ∫ f(ωi, ωo) cosθi dωi of a table over its tile means, at
// cosθo = (k + ½) / kAlbedoSamples (k = 0 … kAlbedoSamples − 1), averaged over the view azimuth:
// what the environment's smooth remainder (ShadingSettings::lightRemainder) is shaded with.
// `means` per image of the table's source (tileMeans).
inline constexpr int kAlbedoSamples = 16;
std::vector<glm::vec3> tableAlbedo(const AngularGrid& grid, const RenderTable& table, const std::vector<glm::vec3>& means);
// Linear in cosθo between the samples, clamped at the ends (environment_lighting.glsl alike).
glm::dvec3 albedoAt(const std::vector<glm::vec3>& albedo, double cosTheta_o);

// Modes a coating can render without params: reference needs the full set; iso, weight and
// shift need the characteristic slice (weight and shift also the anisotropic slice).
std::vector<RenderMode> availableModes(const Coating& coating);

// ---------------------------------------------------------------------------------------------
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
    int pad = kAtlasPad;        // wrap padding around each tile in its cell (0 for one tile per layer)
    int cellW = 0, cellH = 0;   // tile + 2 pad, rounded up to a multiple of 2^kAtlasMeanLevel
    int cols = 0, rows = 0;     // cells per layer
    int layers = 0;             // per array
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

// The images a table refers to, in order.
std::vector<const Image*> tileImages(const Coating& coating, TileSource source);

// The mip level the renderer uses for a footprint of `texelsPerPixel` level-0 texels.
inline double mipLevel(double texelsPerPixel) { return texelsPerPixel > 1.0 ? std::log2(texelsPerPixel) : 0.0; }

}  // namespace anicoat
