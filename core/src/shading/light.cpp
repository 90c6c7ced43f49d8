#include "anicoat/core/shading/light.h"

#include <cmath>

#include <glm/geometric.hpp>

namespace anicoat {

std::vector<Light> sceneLights(const ShadingSettings& s) {
    std::vector<Light> out;
    out.reserve(s.lights.size() + 1);
    if (s.light.intensity > 0.0) out.emplace_back(s.light);
    for (const DirectionalLight& l : s.lights) out.emplace_back(l);
    return out;
}

LightSample lightSample(const PointLight& l, const glm::dvec3& p) {
    const glm::dvec3 toLight = l.position - p;
    const double r2 = glm::dot(toLight, toLight);
    return {toLight / std::sqrt(r2), glm::dvec3(l.intensity / r2)};
}

LightSample lightSample(const DirectionalLight& l, const glm::dvec3&) {
    return {glm::normalize(l.direction), l.irradiance};
}

PackedLight packedLight(const PointLight& l) {
    return {glm::vec4(glm::vec3(l.position), 1.0f), glm::vec3(static_cast<float>(l.intensity))};
}

PackedLight packedLight(const DirectionalLight& l) {
    return {glm::vec4(glm::vec3(glm::normalize(l.direction)), 0.0f), glm::vec3(l.irradiance)};
}

}  // namespace anicoat
