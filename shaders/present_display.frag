// Display transform of a linear render: ×2^EV, clamp, sRGB (IEC 61966-2-1), the same as
// toDisplay() in app/src/render/scene.cpp; or |image − other| × scale for comparisons.
#version 330 core

in vec2 vUv;

uniform sampler2D uImage;
uniform sampler2D uOther;
uniform int uDifference;
uniform float uDifferenceScale;
uniform float uExposure;
uniform int uSrgb;

out vec4 fragColor;

vec3 srgbEncode(vec3 x) {
    return mix(12.92 * x, 1.055 * pow(x, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), x));
}

void main() {
    vec3 c = texture(uImage, vUv).rgb;
    if (uDifference == 1) c = abs(c - texture(uOther, vUv).rgb) * uDifferenceScale;
    c = clamp(c * uExposure, 0.0, 1.0);
    fragColor = vec4(uSrgb == 1 ? srgbEncode(c) : c, 1.0);
}
