// The parts of a mesh that are not the coating (tyres, rims, glass, lights, underbody): the glTF
// 2.0 metallic-roughness BRDF (specification Appendix B) under the light list (the point light and
// the environment's directional lights, environment_lighting.glsl), and under an environment map
// its prefiltered reflection; the twin of core/src/shading/simple_material.cpp (same functions,
// same terms, same order) and cpu_render.cpp shadeSimpleMaterial.
#version 330 core

#include "coating_uniforms.glsl"  // generated from coating_uniforms.h

#include "environment_lighting.glsl"

in vec3 vPosition;
in vec3 vNormal;
in vec3 vTangent;
in vec2 vUv;

uniform vec3 uBaseColor;
uniform float uMetallic;
uniform float uRoughness;
// The prefiltered environment level for the material's roughness (coatEnvironmentLevel of
// simpleMaterialAlpha); negative without an environment map.
uniform float uEnvLevel;

out vec4 fragColor;

const float kSimplePi = 3.14159265358979;

vec3 simpleMaterialBrdf(vec3 n, vec3 wi, vec3 wo) {
    float nl = dot(n, wi), nv = dot(n, wo);
    if (nl <= 0.0 || nv <= 0.0) return vec3(0.0);
    vec3 h = normalize(wi + wo);
    float nh = max(dot(n, h), 0.0), vh = max(dot(wo, h), 0.0);
    float r = max(uRoughness, 0.03), a2 = r * r * r * r;
    float dd = nh * nh * (a2 - 1.0) + 1.0;
    float D = a2 / (kSimplePi * dd * dd);
    float V = 1.0 / ((nl + sqrt(a2 + (1.0 - a2) * nl * nl)) * (nv + sqrt(a2 + (1.0 - a2) * nv * nv)));
    float schlick = pow(1.0 - vh, 5.0);
    float fDielectric = 0.04 + 0.96 * schlick;
    vec3 fMetal = uBaseColor + (vec3(1.0) - uBaseColor) * schlick;
    vec3 dielectric = uBaseColor * ((1.0 - fDielectric) / kSimplePi) + vec3(fDielectric * D * V);
    vec3 metal = fMetal * (D * V);
    return mix(dielectric, metal, uMetallic);
}

vec3 simpleMaterialDiffuse(vec3 n, vec3 wi, vec3 wo) {
    float nl = dot(n, wi), nv = dot(n, wo);
    if (nl <= 0.0 || nv <= 0.0) return vec3(0.0);
    vec3 h = normalize(wi + wo);
    float vh = max(dot(wo, h), 0.0);
    float fDielectric = 0.04 + 0.96 * pow(1.0 - vh, 5.0);
    return uBaseColor * ((1.0 - fDielectric) / kSimplePi * (1.0 - uMetallic));
}

// Karis 2014, EnvBRDFApprox: F0 · A + B at n·v for roughness r.
vec3 simpleMaterialEnvironmentSpecular(float r, float metallic, float cosO) {
    float nv = clamp(cosO, 0.0, 1.0);
    float rx = -r + 1.0, ry = -0.0275 * r + 0.0425, rz = -0.572 * r + 1.04, rw = 0.022 * r - 0.04;
    float a004 = min(rx * rx, exp2(-9.28 * nv)) * rx + ry;
    float a = -1.04 * a004 + rz, b = 1.04 * a004 + rw;
    vec3 f0 = vec3(0.04) * (1.0 - metallic) + uBaseColor * metallic;
    return f0 * a + vec3(b);
}

void main() {
    vec3 n = normalize(vNormal);
    vec3 wo = normalize(uEye - vPosition);
    bool env = uEnvLevel >= 0.0;
    // The point light through the whole BRDF; under the map the directional lights through the
    // diffuse term only, the specular lobe being the prefiltered reflection (shadeSimpleMaterial).
    vec3 color = vec3(0.0), diffuse = vec3(0.0);
    for (int k = 0; k < uLightCount; ++k) {
        vec3 irradiance;
        vec3 wi = lightDirection(k, vPosition, irradiance);
        bool directional = texelFetch(uLights, ivec2(k, 0), 0).w < 0.5;
        float cosI = max(dot(n, wi), 0.0);
        if (!directional) color += simpleMaterialBrdf(n, wi, wo) * irradiance * cosI;
        else diffuse += (env ? simpleMaterialDiffuse(n, wi, wo) : simpleMaterialBrdf(n, wi, wo)) * irradiance * cosI;
    }
    float cosO = dot(n, wo);
    if (env && cosO > 0.0) {
        if (uRemainder == 1) {
            vec3 albedo = uBaseColor * (1.0 - uMetallic) * (vec3(1.0) - simpleMaterialEnvironmentSpecular(uRoughness, 0.0, cosO));
            diffuse = max(diffuse + albedo / kSimplePi * remainderIrradiance(n), vec3(0.0));
        }
        color += simpleMaterialEnvironmentSpecular(uRoughness, uMetallic, cosO) *
                 environmentRadiance(2.0 * cosO * n - wo, uEnvLevel);
    }
    fragColor = vec4(color + diffuse, 1.0);
}
