// The CPU reference renderer: the same shading as the GL renderer (shading.h) in double
// precision, on a ray-cast sphere, used by the tests to check the GL images.
#pragma once

#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "anicoat/core/dataset/coating.h"
#include "anicoat/core/dataset/image.h"
#include "anicoat/core/geometry/mesh.h"
#include "anicoat/core/shading/shading.h"
#include "anicoat/core/shading/tile_sampling.h"

namespace anicoat {

// A coating prepared for one render mode: its table and the atlas exactly as the GL renderer
// uploads it (half precision, padded tiles, mip chain), so both sample the same texels.
class CpuShadingData {
public:
    CpuShadingData(const Coating& coating, const RenderTable& table, int maxLayers = 2048, int maxTextureSize = 16384);

    // BRDF (1/sr, linear RGB) for the angles at tile coordinate `tile` (in tiles, unwrapped) with
    // a footprint of `texelsPerPixel` level-0 texels.
    // With footprintStatistics (the default, ShadingSettings::footprintStatistics), the tile is
    // read at its stochastic cell offset with the footprint's sharpened weights, lod and gain
    // (tile_sampling.h); without, the plain repeated tile and mip chain.
    glm::dvec3 brdf(const LookupAngles& angles, const glm::dvec2& tile, double texelsPerPixel,
                    bool footprintStatistics = true) const;
    const FootprintModel& footprintModel() const { return m_footprint; }

    double tileSizeMm() const { return m_tileSizeMm; }
    const AtlasLayout& layout() const { return m_layout; }
    const std::vector<glm::vec3>& albedo() const { return m_albedo; }  // tableAlbedo

private:
    // `ramp`: the sharpened bilinear weights' ramp in texels (tile_sampling.h; 1 = bilinear).
    glm::dvec3 sampleTile(std::uint32_t image, const glm::dvec2& tile, double lod, double ramp) const;
    glm::dvec3 bilinear(int layer, int level, double u, double v, double ramp) const;

    UniformAxes m_axes;
    AngularGrid m_grid;
    RenderTable m_table;
    AtlasLayout m_layout;
    std::vector<AtlasLayer> m_layers;
    std::vector<glm::vec3> m_means;   // per image (tileMeans)
    std::vector<glm::vec3> m_albedo;  // tableAlbedo of the table
    FootprintModel m_footprint;
    double m_tileSizeMm = 6.3;
};

// Shades one surface point: world position, unit normal, uv tangent, surface uv in scene units
// and the footprint. Returns linear radiance (RGB): the point light (when its intensity is > 0)
// and every directional light through the table lookup, each scaled by the clear coat's
// transmission when it is on, plus the coat's Fresnel reflection of the environment.
glm::dvec3 shadePoint(const CpuShadingData& data, const ShadingSettings& settings, const glm::dvec3& position,
                      const glm::dvec3& normal, const glm::dvec3& uvTangent, const glm::dvec2& uvScene,
                      double texelsPerPixel);

// Shades a point of a part that is not the coating (tyres, rims, glass, lights, underbody:
// mesh.h SimpleMaterial), as surface_simple.frag: the point light through the whole BRDF; under
// an environment map its directional lights through the diffuse term, the smooth remainder
// through the diffuse albedo, and the Fresnel-weighted reflection of the map, prefiltered at
// the material's roughness (split sum, simple_material.h); without one the lights through the
// whole BRDF.
glm::dvec3 shadeSimpleMaterial(const SimpleMaterial& material, const ShadingSettings& settings,
                               const glm::dvec3& position, const glm::dvec3& normal);

// What a ray from `origin` along `dir` (unit) sees where no object is: the background (colour,
// environment or its blurred level) and, where enabled, the ground plane with its contact
// shadow (ShadingSettings::ground), exactly as the GL renderer's background pass.
glm::dvec3 backgroundRadiance(const ShadingSettings& settings, const glm::dvec3& origin, const glm::dvec3& dir);
// The visibility in [0, 1] of a light in direction wi (unit) from the ground point p: the cast
// shadow of the ground's occluder, the object's bounding ellipsoid, soft (Quilez's analytic
// sphere soft shadow in the ellipsoid's frame, kGroundShadowSoftness); scene_background.frag alike.
double ellipsoidShadow(const GroundPlane& ground, const glm::dvec3& p, const glm::dvec3& wi);

// Ray-casts the unit sphere at the origin (the parameterization of makeUvSphere) and shades each
// pixel centre; rows top to bottom, RGB. The footprint comes from the ray differentials of the
// neighbouring pixels. `coverage`, when given, receives 1 for pixels whose centre hits the sphere.
Image renderSphereCpu(const CpuShadingData& data, const ShadingSettings& settings, int width, int height,
                      std::vector<unsigned char>* coverage = nullptr);

// Rasterizes a triangle mesh like OpenGL does (pixel centres, perspective-correct
// interpolation, nearest depth wins, no culling) and shades each covered pixel; the footprint
// comes from the covering triangle's uv at the neighbouring pixel centres (forward differences,
// as a fragment shader's dFdx/dFdy). Vertices behind the camera are not clipped: the whole mesh
// must be in front of the eye (it is for every camera that frames it).
Image renderMeshCpu(const CpuShadingData& data, const ShadingSettings& settings, const Mesh& mesh, int width,
                    int height, std::vector<unsigned char>* coverage = nullptr);

}  // namespace anicoat
