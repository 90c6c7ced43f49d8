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

LightSample sampleLight(const Light& light, const glm::dvec3& p) {
    return std::visit(Overloaded{[&](const PointLight& l) {
                                     const glm::dvec3 toLight = l.position - p;
                                     const double r2 = glm::dot(toLight, toLight);
                                     return LightSample{toLight / std::sqrt(r2), glm::dvec3(l.intensity / r2)};
                                 },
                                 [](const DirectionalLight& l) {
                                     return LightSample{glm::normalize(l.direction), l.irradiance};
                                 }},
                      light);
}

PackedLight packLight(const Light& light) {
    return std::visit(Overloaded{[](const PointLight& l) {
                                     return PackedLight{glm::vec4(glm::vec3(l.position), 1.0f),
                                                        glm::vec3(static_cast<float>(l.intensity))};
                                 },
                                 [](const DirectionalLight& l) {
                                     return PackedLight{glm::vec4(glm::vec3(glm::normalize(l.direction)), 0.0f),
                                                        glm::vec3(l.irradiance)};
                                 }},
                      light);
}

}  // namespace anicoat
