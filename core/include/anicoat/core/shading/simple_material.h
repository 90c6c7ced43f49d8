// The BRDF of the parts of a mesh that are not the coating (mesh.h SimpleMaterial): the glTF 2.0
// metallic-roughness model (glTF 2.0 specification, Appendix B). shaders/surface_simple.frag is
// the GL twin, function for function.
#pragma once

#include <glm/vec3.hpp>

#include "anicoat/core/geometry/mesh.h"

namespace anicoat {

// BRDF (1/sr, no cosine), linear RGB, for unit vectors n (normal), wi (towards the light) and wo
// (towards the viewer); zero when either is below the surface. Lambert diffuse, GGX distribution
// D = α²/(π((n·h)²(α²−1)+1)²) with α = roughness², separable Smith visibility
// V = 1/((n·l + √(α² + (1−α²)(n·l)²))(n·v + √(α² + (1−α²)(n·v)²))), Schlick Fresnel with
// F0 = 0.04 (dielectric) mixed to the base colour by `metallic` (the specification's
// fresnel_mix and conductor_fresnel).
glm::dvec3 simpleMaterialBrdf(const SimpleMaterial& m, const glm::dvec3& n, const glm::dvec3& wi, const glm::dvec3& wo);

// The diffuse term of simpleMaterialBrdf alone, base · (1 − F(v·h)) / π · (1 − metallic): what
// the environment's directional lights add under an environment, whose specular part is the
// prefiltered reflection below (as the clear coat's is, cpu_render.cpp shadePoint).
glm::dvec3 simpleMaterialDiffuse(const SimpleMaterial& m, const glm::dvec3& n, const glm::dvec3& wi,
                                 const glm::dvec3& wo);

// The specular lobe's directional albedo under a smooth environment at n·v = cosO, the
// split-sum weight F0 · A + B of the prefiltered reflection (Karis 2014, "Physically Based
// Shading on Mobile", the analytic fit of the GGX/Smith table after Lazarov 2013), with
// F0 = 0.04 mixed to the base colour by `metallic`: 0.04 head-on for glass, about 1 at grazing.
glm::dvec3 simpleMaterialEnvironmentSpecular(const SimpleMaterial& m, double cosO);

// The GGX α of the material (roughness², with the BRDF's floor), the width its prefiltered
// environment level is chosen for (environment.h coatEnvironmentLevel).
double simpleMaterialAlpha(const SimpleMaterial& m);

}  // namespace anicoat
