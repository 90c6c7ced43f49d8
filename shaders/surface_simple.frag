// The parts of a mesh that are not the coating (tyres, rims, glass, lights, underbody): the glTF
// 2.0 metallic-roughness BRDF (specification Appendix B) under the light list (the point light and
// the environment's directional lights, environment_lighting.glsl), the twin of
// core/src/shading/simple_material.cpp simpleMaterialBrdf (same terms, same order).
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

void main() {
    vec3 n = normalize(vNormal);
    vec3 wo = normalize(uEye - vPosition);
    vec3 color = vec3(0.0);
    for (int k = 0; k < uLightCount; ++k) {
        vec3 irradiance;
        vec3 wi = lightDirection(k, vPosition, irradiance);
        color += simpleMaterialBrdf(n, wi, wo) * irradiance * max(dot(n, wi), 0.0);
    }
    fragColor = vec4(color, 1.0);
}
