// Environment lighting: an equirectangular HDR radiance map with Mitsuba 3's `envmap` mapping,
// its prefiltered mip chain (the clear coat's reflection and the blurred background), the
// procedural studio that needs no file, and its deterministic conversion into directional
// lights (median cut, Debevec 2005) that the table-driven shading evaluates one by one.
#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "anicoat/core/dataset/image.h"

namespace anicoat {

// Mitsuba 3 `envmap` (y up, identity to_world): a direction d (unit, in the map's own frame)
// maps to u = atan2(d.x, −d.z) / 2π wrapped into [0, 1), v = acos(d.y) / π; u runs left to
// right over the image columns, v top to bottom over its rows (v = 0: straight up).
// The inverse: φ = 2πu, θ = πv, d = (sinθ sinφ, cosθ, −sinθ cosφ). Texel (i, j) of a W × H map
// covers u ∈ [i/W, (i+1)/W), v ∈ [j/H, (j+1)/H); filtering takes texel centres at (i + ½)/W.
glm::dvec2 envDirectionToUv(const glm::dvec3& d);
glm::dvec3 envUvToDirection(const glm::dvec2& uv);

// A world direction in the frame of an environment rotated by `rotationRad` about +y (the
// to_world of Mitsuba's emitter is rotate(y, rotation)): d_local = R_y(−rotation) d_world.
glm::dvec3 envToLocal(const glm::dvec3& world, double rotationRad);
glm::dvec3 envToWorld(const glm::dvec3& local, double rotationRad);

// A radiance map (linear RGB, W = 2H) with its mip chain: level L is the 2 × 2 box average of
// level L − 1 down to a 2 × 1 image (the average over all texels, not over solid angle).
struct EnvironmentMap {
    std::string name;           // "studio", a blender-data name or the file path
    std::vector<Image> levels;  // levels[0]: the map, 3 channels
    int width() const { return levels.empty() ? 0 : levels[0].width(); }
    int height() const { return levels.empty() ? 0 : levels[0].height(); }
    int levelCount() const { return static_cast<int>(levels.size()); }
    // Radiance in direction `local` (the map's own frame) at a fractional mip level, filtered
    // like GL_LINEAR_MIPMAP_LINEAR with GL_REPEAT along u and GL_CLAMP_TO_EDGE along v.
    glm::dvec3 radiance(const glm::dvec3& local, double level = 0.0) const;
    glm::dvec3 texel(int level, int x, int y) const;
};

// Builds the map and its chain from a radiance image. Throws FormatError naming `source` when
// the image is not 2:1, has fewer than 8 × 4 texels, or holds a NaN, infinite or negative texel
// (negatives down to 5 % of the map's mean, lossy-compression noise, read as 0).
std::shared_ptr<const EnvironmentMap> makeEnvironment(const Image& radiance, const std::string& source);

// The procedural photographic studio (no file needed): a soft grey gradient above the horizon,
// a dim floor, one large overhead softbox and two tall side strips; 1024 × 512.
std::shared_ptr<const EnvironmentMap> studioEnvironment();

// "studio" (procedural), a name of Debian's blender-data HDRIs (city, courtyard, forest,
// interior, night, sunrise, sunset; "blender-studio" for its studio.exr) or a file (.exr,
// .hdr, anything readImage reads). Throws IoError / FormatError naming the file.
std::shared_ptr<const EnvironmentMap> loadEnvironment(const std::string& nameOrFile);
// Where the blender-data HDRIs are looked for: $ANICOAT_HDRI_DIR, then
// /usr/share/blender/datafiles/studiolights/world.
std::vector<std::filesystem::path> hdriDirectories();
std::vector<std::string> environmentNames();

// A light at infinity: radiance += BRDF · cosθi · irradiance, wi = direction (unit, world,
// towards the light). irradiance is ∫ L dω over the part of the sphere the light stands for.
struct DirectionalLight {
    glm::dvec3 direction{0.0, 1.0, 0.0};
    glm::dvec3 irradiance{0.0};
};

// Median cut (Debevec 2005, "A median cut algorithm for light probe sampling"): the map is
// split, region by region, at the energy median along its longer side (lengths measured on the
// sphere, the width scaled by sinθ), always splitting the region of highest energy next, into
// `count` regions; each becomes one light at its energy centroid holding the region's
// ∫ L dω. Deterministic; the lights together hold the whole map's energy (nothing is left out,
// so even few lights keep the right total). Works on the first mip level at most 512 wide.
// Directions are world directions (rotated by `rotationRad`, radiance × intensity).
std::vector<DirectionalLight> environmentLights(const EnvironmentMap& env, int count, double rotationRad,
                                                double intensity);

// The low-frequency rest of the environment that a set of lights does not carry: order-2 real
// spherical harmonics (9 RGB coefficients, Ramamoorthi & Hanrahan 2001, world frame) of the
// environment minus those of the lights (each a delta of its irradiance). The lights keep the
// highlights; the remainder corrects the smooth part of the illumination that a few lights
// misplace. All zero: nothing to add.
using ShCoefficients = std::array<glm::dvec3, 9>;
ShCoefficients environmentSh(const EnvironmentMap& env, double rotationRad, double intensity);
ShCoefficients lightsSh(const std::vector<DirectionalLight>& lights);
ShCoefficients environmentRemainder(const EnvironmentMap& env, const std::vector<DirectionalLight>& lights,
                                    double rotationRad, double intensity);
// The irradiance ∫ L(ω) max(n·ω, 0) dω of an SH radiance at the world normal n (unit):
// Σ Â_l L_lm Y_lm(n), Â = (π, 2π/3, π/4) (Ramamoorthi & Hanrahan 2001, Eq. 8 and 12).
glm::dvec3 shIrradiance(const ShCoefficients& sh, const glm::dvec3& n);

// The progressive refinement's light sets: the median cut into `fine` lights grouped by the
// `coarse` regions they refine (the greedy cut into `fine` lights passes through the cut into
// `coarse`). Batch j holds, from every coarse region, one of its fine lights in turn (or every
// batchCount-th where it has more), each scaled so that the mean of all batches is exactly the
// `fine`-light render while every batch alone carries the whole environment.
// batchCount = ceil(fine / coarse).
std::vector<std::vector<DirectionalLight>> environmentLightBatches(const EnvironmentMap& env, int coarse, int fine,
                                                                   double rotationRad, double intensity);

// Exact Fresnel reflectance of unpolarized light at a dielectric interface (outside n = 1,
// inside `ior`), for the cosine of the incidence angle (outside).
double fresnelDielectric(double cosTheta, double ior);

// The cosine-weighted hemispherical mean of fresnelDielectric, 2 ∫ F(μ) μ dμ (0.092 for 1.5).
double fresnelHemisphericalMean(double ior);

// The clear coat's reflection of a light in the shading frame (n = z): GGX microfacet reflection
// with exact Fresnel, F(ωi·h) D(h) G1(ωi) G1(ωo) / (4 cosθi cosθo) (Walter et al. 2007, Eq. 20,
// 33 and 34), 1/sr; 0 below the surface and for α < 0.001 (a mirror). The simulator's top interface (synth.cpp) with a flat
// pixel normal.
double coatSpecular(const glm::dvec3& wiL, const glm::dvec3& woL, double ior, double alpha);

// The prefiltered level the clear coat reads for a roughness (the GGX α of its lobe): the level
// whose texel spans the lobe's angular width 2α; 0 for a mirror.
double coatEnvironmentLevel(const EnvironmentMap& env, double roughness);

}  // namespace anicoat
