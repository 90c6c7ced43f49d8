#include "anicoat/core/shading/simple_material.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "anicoat/core/geometry/angles.h"

namespace anicoat {

glm::dvec3 simpleMaterialBrdf(const SimpleMaterial& m, const glm::dvec3& n, const glm::dvec3& wi,
                              const glm::dvec3& wo) {
    const double nl = glm::dot(n, wi), nv = glm::dot(n, wo);
    if (nl <= 0.0 || nv <= 0.0) return glm::dvec3(0.0);
    const glm::dvec3 h = glm::normalize(wi + wo);
    const double nh = std::max(glm::dot(n, h), 0.0), vh = std::max(glm::dot(wo, h), 0.0);
    // A floor on α keeps the highlight of a near-mirror finite under a point light.
    const double r = std::max(static_cast<double>(m.roughness), 0.03), a2 = r * r * r * r;
    const double dd = nh * nh * (a2 - 1.0) + 1.0;
    const double D = a2 / (kPi * dd * dd);
    const double V = 1.0 / ((nl + std::sqrt(a2 + (1.0 - a2) * nl * nl)) * (nv + std::sqrt(a2 + (1.0 - a2) * nv * nv)));
    const double schlick = std::pow(1.0 - vh, 5.0);
    const glm::dvec3 base(m.baseColor);
    const double fDielectric = 0.04 + 0.96 * schlick;
    const glm::dvec3 fMetal = base + (glm::dvec3(1.0) - base) * schlick;
    const glm::dvec3 dielectric = base * ((1.0 - fDielectric) / kPi) + glm::dvec3(fDielectric * D * V);
    const glm::dvec3 metal = fMetal * (D * V);
    const double k = m.metallic;
    return dielectric * (1.0 - k) + metal * k;
}

glm::dvec3 simpleMaterialDiffuse(const SimpleMaterial& m, const glm::dvec3& n, const glm::dvec3& wi,
                                 const glm::dvec3& wo) {
    const double nl = glm::dot(n, wi), nv = glm::dot(n, wo);
    if (nl <= 0.0 || nv <= 0.0) return glm::dvec3(0.0);
    const glm::dvec3 h = glm::normalize(wi + wo);
    const double vh = std::max(glm::dot(wo, h), 0.0);
    const double fDielectric = 0.04 + 0.96 * std::pow(1.0 - vh, 5.0);
    return glm::dvec3(m.baseColor) * ((1.0 - fDielectric) / kPi * (1.0 - m.metallic));
}

glm::dvec3 simpleMaterialEnvironmentSpecular(const SimpleMaterial& m, double cosO) {
    // Karis 2014, EnvBRDFApprox: c0 = (−1, −0.0275, −0.572, 0.022), c1 = (1, 0.0425, 1.04, −0.04).
    const double r = m.roughness, nv = std::clamp(cosO, 0.0, 1.0);
    const double rx = -r + 1.0, ry = -0.0275 * r + 0.0425, rz = -0.572 * r + 1.04, rw = 0.022 * r - 0.04;
    const double a004 = std::min(rx * rx, std::exp2(-9.28 * nv)) * rx + ry;
    const double a = -1.04 * a004 + rz, b = 1.04 * a004 + rw;
    const glm::dvec3 f0 = glm::dvec3(0.04) * (1.0 - m.metallic) + glm::dvec3(m.baseColor) * double(m.metallic);
    return f0 * a + glm::dvec3(b);
}

double simpleMaterialAlpha(const SimpleMaterial& m) {
    const double r = std::max(static_cast<double>(m.roughness), 0.03);
    return r * r;
}

}  // namespace anicoat
