// Display transform of a linear render: ×2^EV, clamp, sRGB (IEC 61966-2-1), the same as
// toDisplay() in app/render/src/scene.cpp; or |image − other| × scale for comparisons.
#version 330 core

in vec2 vUv;

uniform sampler2D uImage;
uniform sampler2D uOther;
uniform int uDifference;
uniform float uDifferenceScale;
uniform float uExposure;
uniform int uSrgb;
uniform int uToneCurve;  // 0 clip, 1 ACES, 2 AgX (applyToneCurve in core/src/shading/shading.cpp)

out vec4 fragColor;

vec3 srgbEncode(vec3 x) {
    return mix(12.92 * x, 1.055 * pow(x, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), x));
}

vec3 toneCurve(vec3 x) {
    if (uToneCurve == 1) {
        x = max(x, 0.0);
        return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
    }
    if (uToneCurve == 2) {
        const mat3 inset = mat3(0.842479062253094, 0.0423282422610123, 0.0423756549057051, 0.0784335999999992,
                                0.878468636469772, 0.0784336, 0.0792237451477643, 0.0791661274605434, 0.879142973793104);
        const mat3 outset = mat3(1.19687900512017, -0.0528968517574562, -0.0529716355144438, -0.0980208811401368,
                                 1.15190312990417, -0.0980434501171241, -0.0990297440797205, -0.0989611768448433,
                                 1.15107367264116);
        const float minEv = -12.47393, maxEv = 4.026069;
        vec3 v = inset * max(x, 1e-10);
        vec3 e = (clamp(log2(max(v, 1e-10)), minEv, maxEv) - minEv) / (maxEv - minEv);
        vec3 e2 = e * e, e4 = e2 * e2;
        v = 15.5 * e4 * e2 - 40.14 * e4 * e + 31.96 * e4 - 6.868 * e2 * e + 0.4298 * e2 + 0.1191 * e - 0.00232;
        return pow(clamp(outset * v, 0.0, 1.0), vec3(2.2));
    }
    return clamp(x, 0.0, 1.0);
}

void main() {
    vec3 c = texture(uImage, vUv).rgb;
    if (uDifference == 1) c = abs(c - texture(uOther, vUv).rgb) * uDifferenceScale;
    c = uDifference == 1 ? clamp(c * uExposure, 0.0, 1.0) : toneCurve(c * uExposure);
    fragColor = vec4(uSrgb == 1 ? srgbEncode(c) : c, 1.0);
}
