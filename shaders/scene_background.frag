// The background pass under the object: per pixel the eye ray's background (a colour, the
// environment, or its blurred level) and the ground plane with its contact shadow, as
// backgroundRadiance in core/src/shading/cpu_render.cpp.
#version 330 core

#include "coating_uniforms.glsl"  // generated from coating_uniforms.h

#include "environment_lighting.glsl"

in vec2 vUv;


out vec4 fragColor;

const float kGroundShadowSoftness = 3.0;  // shading.h

// ellipsoidShadow (cpu_render.cpp): the bounding ellipsoid's soft cast shadow of a light.
float ellipsoidShadow(vec3 p, vec3 wi) {
    vec3 o = (p - uGroundCentre) / uGroundHalfExtent;
    vec3 d = normalize(wi / uGroundHalfExtent);
    float b = dot(o, d);
    if (b >= 0.0) return 1.0;
    float dist = sqrt(max(dot(o, o) - b * b, 0.0)) - 1.0;
    return smoothstep(-1.0, 1.0, kGroundShadowSoftness * dist / -b);
}

void main() {
    vec2 ndc = 2.0 * vUv - 1.0;
    vec3 dir = normalize(uForward + ndc.x * uRightTan + ndc.y * uUpTan);
    vec3 bg = uBackground;
    if (uBackgroundMode != 0) bg = environmentRadiance(dir, uBackgroundMode == 2 ? uBlurLevel : 0.0);
    vec3 c = bg;
    if (uGround == 1 && dir.y < 0.0 && uEye.y > uGroundHeight) {
        vec3 p = uEye + dir * ((uGroundHeight - uEye.y) / dir.y);
        float radius = length(uGroundHalfExtent);
        float dist = length(p.xz - uGroundCentre.xz);
        float fade = 1.0 - smoothstep(0.5 * uGroundFade * radius, uGroundFade * radius, dist);
        vec3 q = (p - uGroundCentre) / uGroundHalfExtent;
        float l = length(q);
        // Bounding-ellipsoid ambient occlusion: the unit sphere's cosθ / l² in its frame.
        float occ = clamp(-q.y / (l * l * l), 0.0, 1.0);
        vec3 e = vec3(0.0);
        for (int k = 0; k < uLightCount; ++k) {
            vec3 irr;
            vec3 wi = lightDirection(k, p, irr);
            e += wi.y > 0.0 ? irr * (wi.y * ellipsoidShadow(p, wi)) : vec3(0.0);
        }
        // Squared: a darker, tighter contact shadow than plain cosine-weighted occlusion.
        c = mix(bg, e * (uGroundAlbedo * kInvPi) * ((1.0 - occ) * (1.0 - occ)), fade);
    }
    fragColor = vec4(c, 0.0);  // alpha 0: not the object (CoatingRenderer::readPixels coverage)
}
