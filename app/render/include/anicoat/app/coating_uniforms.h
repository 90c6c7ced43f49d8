// The uniforms of the scene programs (surface_coating.vert/.frag, scene_background.frag,
// surface_simple.frag, bench_floor.frag) as one std140 block: the C++ struct below is the one
// definition, and the GLSL block `CoatingUniforms` (shaders include "coating_uniforms.glsl") is
// generated from the same list at build time (coating_uniforms_glsl.cpp), so a member the
// shaders read and the member C++ fills cannot differ in name, type or offset. Filament's
// UibStructs.h is the pattern; docs/renderer.md "How to add a uniform" is the recipe.
#pragma once

#include <cstddef>
#include <string>
#include <type_traits>

namespace anicoat {

inline constexpr int kMaxFieldPathPoints =
    16;  // alignment_field.h kMaxSwipePoints (static_assert in coating_renderer.cpp)
inline constexpr int kFootprintEntries = 80;  // FootprintModel::table size (static_assert in coating_renderer.cpp)
inline constexpr int kShRemainderCoefficients = 9;  // ShCoefficients: the order-2 SH of the remainder
inline constexpr int kAlbedoEntries = 16;           // kAlbedoSamples (static_assert in coating_renderer.cpp)

// std140 member types (OpenGL 4.6 core, Sec. 7.6.2.2): C++ alignment = the std140 base
// alignment, C++ size >= the std140 size (a vec3 takes 16 bytes here, 12 in the block; the
// generator pads the block to the C++ offsets, so a float after a vec3 is at +16 on both sides).
namespace std140 {
using Float = float;
using Int = int;
struct alignas(8) Vec2 {
    float x = 0, y = 0;
};
struct alignas(16) Vec3 {
    float x = 0, y = 0, z = 0;
};
struct alignas(16) Vec4 {
    float x = 0, y = 0, z = 0, w = 0;
};
struct alignas(16) IVec3 {
    int x = 0, y = 0, z = 0;
};
struct alignas(16) Mat4 {
    float m[16] = {};  // column-major, as glm::value_ptr
};
// An array: every element starts on a 16-byte boundary (the std140 array stride rule).
template <class T, int N>
struct alignas(16) Array {
    struct alignas(16) Element {
        T v{};
    };
    Element e[N];
    static constexpr int kSize = N;
    T& operator[](int i) { return e[i].v; }
    const T& operator[](int i) const { return e[i].v; }
};

// The GLSL name and the std140 base alignment of each member type.
template <class T>
struct Traits;
template <>
struct Traits<Float> {
    static constexpr const char* kGlsl = "float";
    static constexpr std::size_t kAlign = 4, kSize = 4;
    static constexpr int kCount = 0;
};
template <>
struct Traits<Int> {
    static constexpr const char* kGlsl = "int";
    static constexpr std::size_t kAlign = 4, kSize = 4;
    static constexpr int kCount = 0;
};
template <>
struct Traits<Vec2> {
    static constexpr const char* kGlsl = "vec2";
    static constexpr std::size_t kAlign = 8, kSize = 8;
    static constexpr int kCount = 0;
};
template <>
struct Traits<Vec3> {
    static constexpr const char* kGlsl = "vec3";
    static constexpr std::size_t kAlign = 16, kSize = 12;
    static constexpr int kCount = 0;
};
template <>
struct Traits<Vec4> {
    static constexpr const char* kGlsl = "vec4";
    static constexpr std::size_t kAlign = 16, kSize = 16;
    static constexpr int kCount = 0;
};
template <>
struct Traits<IVec3> {
    static constexpr const char* kGlsl = "ivec3";
    static constexpr std::size_t kAlign = 16, kSize = 12;
    static constexpr int kCount = 0;
};
template <>
struct Traits<Mat4> {
    static constexpr const char* kGlsl = "mat4";
    static constexpr std::size_t kAlign = 16, kSize = 64;
    static constexpr int kCount = 0;
};
template <class T, int N>
struct Traits<Array<T, N>> {
    static constexpr const char* kGlsl = Traits<T>::kGlsl;
    static constexpr int kCount = N;
    static constexpr std::size_t kAlign = 16, kSize = 16 * N;
};

using FieldPath = Array<Vec3, kMaxFieldPathPoints>;
using FootprintTable = Array<Vec2, kFootprintEntries>;
using ShRemainder = Array<Vec3, kShRemainderCoefficients>;
using AlbedoTable = Array<Vec3, kAlbedoEntries>;

static_assert(sizeof(Vec2) == 8 && alignof(Vec2) == 8);
static_assert(sizeof(Vec3) == 16 && alignof(Vec3) == 16);
static_assert(sizeof(Vec4) == 16 && alignof(Vec4) == 16);
static_assert(sizeof(IVec3) == 16 && alignof(IVec3) == 16);
static_assert(sizeof(Mat4) == 64 && alignof(Mat4) == 16);
static_assert(sizeof(Array<float, 4>) == 64 && sizeof(Array<Vec3, 2>) == 32);
}  // namespace std140

// X(type, name, comment): the members in block order. A new uniform is one line here (and its
// value in CoatingRenderer's fillUniforms); the block, its offsets and the checks follow.
#define ANICOAT_COATING_UNIFORMS(X)                                                                    \
    /* surface_coating.vert */                                                                         \
    X(Mat4, uViewProjection, "world to clip")                                                          \
    /* surface_coating.frag: the lookup and the atlas (shading.h UniformAxes, AtlasLayout) */          \
    X(Vec3, uAxisStart, "theta_h0, theta_d0, phi_h0")                                                  \
    X(Vec3, uAxisStep, "dtheta_h, dtheta_d, dphi_h")                                                   \
    X(IVec3, uAxisCount, "n theta_h, n theta_d, n phi_h")                                              \
    X(Vec3, uAtlasCells, "tiles per layer, cells per row, 1 / tiles per layer")                        \
    X(Vec2, uCellSize, "cell size, normalized to the layer")                                           \
    X(Vec2, uPadOrigin, "the tile's start inside its cell, normalized to the layer")                   \
    X(Vec2, uLayerSize, "layer size, texels")                                                          \
    X(Vec2, uTileSizePx, "tile size, texels")                                                          \
    X(Float, uMaxLod, "the last image level; the level after it holds the tile means")                 \
    X(Float, uMeanSpan, "atlasFadeSpan")                                                               \
    X(Float, uTileScale, "tiles per scene unit of uv (bench_floor.frag: of the layer)")                \
    X(Vec3, uEye, "camera position, scene units")                                                      \
    X(Vec3, uLightPos, "the point light, also light 0 of uLights when its intensity is > 0")           \
    X(Float, uLightIntensity, "the point light's intensity")                                           \
    X(Int, uChannelGain, "1: colour-true gains in uTableGain")                                         \
    X(Int, uCoat, "1: clear coat on (ShadingSettings::coat)")                                          \
    X(Float, uCoatIor, "clear coat index of refraction")                                               \
    X(Float, uCoatRoughness, "GGX alpha of the coat's highlight of the point light")                   \
    X(Int, uCoatEnvironment, "1: the coat reflects the environment (one is set)")                      \
    X(Int, uRemainder, "1: add the environment's smooth remainder")                                    \
    X(ShRemainder, uShRemainder, "environmentRemainder, world frame")                                  \
    X(AlbedoTable, uAlbedo, "tableAlbedo at cos theta_o = (k + 1/2) / 16")                             \
    X(Float, uCoatRestTransmission, "1 - fresnelHemisphericalMean(ior)")                               \
    X(Float, uCoatLevel, "the prefiltered environment level (coatEnvironmentLevel)")                   \
    X(Vec2, uAlignment, "cos, sin of the alignment angle")                                             \
    X(Int, uAxisMode, "0 uv tangent, 1 world direction")                                               \
    X(Vec3, uAxisDirection, "unit world direction of the anisotropy axis (uAxisMode 1)")               \
    /* environment_lighting.glsl */                                                                    \
    X(Int, uLightCount, "texels of uLights (the light list)")                                          \
    X(Vec2, uEnvRotation, "cos, sin of the environment rotation about +y")                             \
    X(Float, uEnvIntensity, "environment radiance scale")                                              \
    /* common_alignment.glsl (alignment_field.h) */                                                    \
    X(Int, uFieldKind, "FieldKind order: 0 uniform ... 9 direction map; -1 no field")                  \
    X(Vec2, uFieldRotation, "cos, sin of alignmentDeg + rotationDeg (+ angleDeg for uniform)")         \
    X(Vec3, uFieldCentre, "scene units")                                                               \
    X(Vec3, uFieldDirection, "unit: the world axis, the body axis or the stripes' direction")          \
    X(Vec3, uFieldAcross, "unit: the stripes alternate along it")                                      \
    X(Vec4, uFieldParams, "angle (rad), angle2 (rad), mm per scene unit, 1 / period (1/mm)")           \
    X(Vec2, uFieldParams2, "stripes: transition half-width (periods); swirl: twist (rad/mm)")          \
    X(Int, uFieldPathCount, "swipe path points in use")                                                \
    X(FieldPath, uFieldPath, "swipe path, scene units")                                                \
    X(Float, uFieldSigma2, "swipe: (width in scene units)^2")                                          \
    X(Int, uFieldBaked, "swipe: 1 when uFieldMap holds the baked path (bakeSwipeField)")               \
    X(Vec4, uFieldMapTransform, "origin (mm), 1 / size (mm)")                                          \
    X(Float, uFieldUvScale, "mesh uv to scene units")                                                  \
    /* common_tiling.glsl (tile_sampling.h) */                                                         \
    X(Float, uReliableLod, "FootprintModel::reliableLod: the highest level read")                      \
    X(FootprintTable, uFootprint, "FootprintModel::table: (ramp, gain), 5 per level at lod l + k / 4") \
    /* scene_background.frag */                                                                        \
    X(Vec3, uForward, "unit view direction")                                                           \
    X(Vec3, uRightTan, "right x tan(fov_x / 2)")                                                       \
    X(Vec3, uUpTan, "up x tan(fov_y / 2)")                                                             \
    X(Int, uBackgroundMode, "0 colour, 1 environment, 2 blurred")                                      \
    X(Float, uBlurLevel, "kBlurredBackgroundLevel")                                                    \
    X(Vec3, uBackground, "linear RGB background colour")                                               \
    X(Int, uGround, "1: ground plane on")                                                              \
    X(Float, uGroundAlbedo, "ground albedo")                                                           \
    X(Float, uGroundHeight, "y of the ground plane")                                                   \
    X(Vec3, uGroundCentre, "the object's bounding box centre")                                         \
    X(Vec3, uGroundHalfExtent, "the object's bounding box half extent")                                \
    X(Float, uGroundFade, "fade radius, in bounding radii")

struct CoatingUniforms {
#define ANICOAT_UNIFORM_MEMBER(type, name, comment) std140::type name{};
    ANICOAT_COATING_UNIFORMS(ANICOAT_UNIFORM_MEMBER)
#undef ANICOAT_UNIFORM_MEMBER
};

// The layout checks: standard layout (offsetof is defined), every member on its std140 base
// alignment (so the generated block, padded to the C++ offsets, places it at the same byte), a
// size that is a multiple of 16 and within GL's guaranteed 16 KiB uniform block size.
static_assert(std::is_standard_layout_v<CoatingUniforms>);
static_assert(sizeof(CoatingUniforms) % 16 == 0);
static_assert(sizeof(CoatingUniforms) <= 16384);
#define ANICOAT_UNIFORM_ALIGNED(type, name, comment)                                           \
    static_assert(offsetof(CoatingUniforms, name) % std140::Traits<std140::type>::kAlign == 0, \
                  #name " is not on its std140 base alignment");
ANICOAT_COATING_UNIFORMS(ANICOAT_UNIFORM_ALIGNED)
#undef ANICOAT_UNIFORM_ALIGNED

// The uniform block's name, its binding point and the generated shader file that declares it.
inline constexpr const char* kCoatingUniformsBlock = "CoatingUniforms";
inline constexpr unsigned kCoatingUniformsBinding = 0;
inline constexpr const char* kCoatingUniformsShader = "coating_uniforms.glsl";

// One member of the block as the generator and the layout test see it.
struct UniformMember {
    const char* name;
    const char* glslType;
    int arrayCount;  // 0: not an array
    std::size_t offset;
    std::size_t std140Size;
    std::size_t std140Align;
    const char* comment;
};

// Every member in block order (offsets from offsetof).
const UniformMember* coatingUniformMembers(std::size_t& count);
// The GLSL text of the block: `layout(std140) uniform CoatingUniforms { … };`, padded to the
// C++ offsets.
std::string coatingUniformsGlsl();

}  // namespace anicoat
