// A light as the shading sees it: one of a set of types in a std::variant, each with its two
// overloads (lightSample, packedLight), visited with no default, so a light type without one is
// a compile error. The GL
// renderer packs the list into its light texture (coating_renderer.cpp uploadLights,
// environment_lighting.glsl lightDirection) and the CPU reference (cpu_render.cpp shadePoint)
// shades it, both through sceneLights and the visitors below.
#pragma once

#include <variant>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "anicoat/core/shading/environment.h"
#include "anicoat/core/shading/scene_settings.h"

namespace anicoat {

using Light = std::variant<PointLight, DirectionalLight>;

// The lights of a scene in the order both renderers loop over them: the point light when its
// intensity is > 0, then the environment's directional lights in their order.
std::vector<Light> sceneLights(const ShadingSettings& s);

// A light seen from point p: the unit direction towards it and what arrives (intensity / r² for
// a point light, the irradiance of a directional one), RGB.
struct LightSample {
    glm::dvec3 direction{0.0, 0.0, 1.0};
    glm::dvec3 irradiance{0.0};
};
LightSample lightSample(const PointLight& light, const glm::dvec3& p);
LightSample lightSample(const DirectionalLight& light, const glm::dvec3& p);

// The two texels of a light in the GL light texture (environment_lighting.glsl): position
// (w = 1) or unit direction (w = 0), and intensity or irradiance.
struct PackedLight {
    glm::vec4 where{0.0f};
    glm::vec3 value{0.0f};
};
PackedLight packedLight(const PointLight& light);
PackedLight packedLight(const DirectionalLight& light);

// Any light of a variant (Light, or a longer list): the overloads above, or those found next to
// a type's definition (argument-dependent lookup), chosen by the compiler.
template <class... L>
LightSample sampleLight(const std::variant<L...>& light, const glm::dvec3& p) {
    return std::visit([&](const auto& l) { return lightSample(l, p); }, light);
}
template <class... L>
PackedLight packLight(const std::variant<L...>& light) {
    return std::visit([](const auto& l) { return packedLight(l); }, light);
}

}  // namespace anicoat
