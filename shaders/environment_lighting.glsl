// Environment lighting shared by the coating and the background pass, function for function as
// core/src/shading/environment.cpp and core/src/shading/cpu_render.cpp (same names).

// The light list (coating_renderer.cpp uploadLights): texel (k, 0) = position (w = 1: a point
// light) or direction towards the light (w = 0); texel (k, 1) = intensity (point) or
// irradiance (directional), RGB.
// Its values are members of the CoatingUniforms block (coating_uniforms.h), which the including
// shader declares first (#include "coating_uniforms.glsl").
uniform sampler2D uLights;

uniform sampler2D uEnvironment;  // equirectangular radiance, prefiltered mips (RGBA32F)

const float kInvTwoPi = 0.159154943091895;
const float kInvPi = 0.318309886183791;

// envDirectionToUv (Mitsuba 3 envmap): u = atan2(x, −z) / 2π in [0, 1), v = acos(y) / π.
vec2 envDirectionToUv(vec3 d) {
    float u = atan(d.x, -d.z) * kInvTwoPi;
    if (u < 0.0) u += 1.0;
    return vec2(u, acos(clamp(d.y, -1.0, 1.0)) * kInvPi);
}

// envToLocal: R_y(−rotation) applied to a world direction.
vec3 envToLocal(vec3 w) {
    float c = uEnvRotation.x, s = -uEnvRotation.y;
    return vec3(c * w.x + s * w.z, w.y, -s * w.x + c * w.z);
}

vec3 environmentRadiance(vec3 worldDir, float level) {
    return uEnvIntensity * textureLod(uEnvironment, envDirectionToUv(envToLocal(worldDir)), level).rgb;
}

// shIrradiance (environment.cpp) of the smooth remainder uShRemainder at unit normal n (world):
// the order-2 SH convolved with the clamped cosine (Ramamoorthi & Hanrahan 2001, Eq. 13).
vec3 remainderIrradiance(vec3 n) {
    return 3.14159265 * 0.282095 * uShRemainder[0] +
           2.0943951 * 0.488603 * (uShRemainder[1] * n.y + uShRemainder[2] * n.z + uShRemainder[3] * n.x) +
           0.78539816 * (1.092548 * (uShRemainder[4] * n.x * n.y + uShRemainder[5] * n.y * n.z +
                                     uShRemainder[7] * n.x * n.z) +
                         0.315392 * uShRemainder[6] * (3.0 * n.z * n.z - 1.0) +
                         0.546274 * uShRemainder[8] * (n.x * n.x - n.y * n.y));
}

// fresnelDielectric: unpolarized, outside index 1, inside eta.
float fresnelDielectric(float cosI, float eta) {
    cosI = clamp(cosI, 0.0, 1.0);
    float sinT2 = (1.0 - cosI * cosI) / (eta * eta);
    if (sinT2 >= 1.0) return 1.0;
    float cosT = sqrt(1.0 - sinT2);
    float rs = (cosI - eta * cosT) / (cosI + eta * cosT);
    float rp = (eta * cosI - cosT) / (eta * cosI + cosT);
    return 0.5 * (rs * rs + rp * rp);
}

// coatSpecular: GGX reflection with exact Fresnel in the shading frame, 1/sr.
float coatSpecular(vec3 wi, vec3 wo, float ior, float alpha) {
    if (wi.z <= 0.0 || wo.z <= 0.0 || alpha < 1e-3) return 0.0;
    vec3 h = normalize(wi + wo);
    float a2 = alpha * alpha;
    float d = h.z * h.z * (a2 - 1.0) + 1.0;
    float ti2 = max(0.0, 1.0 - wi.z * wi.z) / (wi.z * wi.z), to2 = max(0.0, 1.0 - wo.z * wo.z) / (wo.z * wo.z);
    float g = 4.0 / ((1.0 + sqrt(1.0 + a2 * ti2)) * (1.0 + sqrt(1.0 + a2 * to2)));
    return fresnelDielectric(dot(wi, h), ior) * a2 / (3.14159265358979 * d * d) * g / (4.0 * wi.z * wo.z);
}

// Light k at point p: direction towards it (unit) and its intensity / r² or irradiance.
vec3 lightDirection(int k, vec3 p, out vec3 irradiance) {
    vec4 l = texelFetch(uLights, ivec2(k, 0), 0);
    irradiance = texelFetch(uLights, ivec2(k, 1), 0).rgb;
    if (l.w > 0.5) {
        vec3 toLight = l.xyz - p;
        float r2 = dot(toLight, toLight);
        irradiance /= r2;
        return toLight * inversesqrt(r2);
    }
    return l.xyz;
}
