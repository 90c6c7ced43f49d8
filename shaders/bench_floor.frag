// The benchmark floor: eight plain mipmapped fetches from the same texture array per fragment,
// no shading, the least any 8-corner lookup must cost. uPerPixelLayers = 1 is the variant whose
// layers change from pixel to pixel (as the coating lookup's do), to show what that costs.
#version 330 core

#include "coating_uniforms.glsl"  // generated from coating_uniforms.h

in vec3 vPosition;
in vec3 vNormal;
in vec3 vTangent;
in vec2 vUv;

uniform sampler2DArray uAtlas;
uniform int uLayers;
uniform int uPerPixelLayers;  // 1: the layer also varies from pixel to pixel, as a lookup's do

out vec4 fragColor;

void main() {
    vec2 uv = vUv * uTileScale;
    vec3 c = vec3(0.0);
    int offset = uPerPixelLayers == 1 ? int(gl_FragCoord.x) * 3 + int(gl_FragCoord.y) * 5 : 0;
    for (int k = 0; k < 8; ++k) c += texture(uAtlas, vec3(uv, float((k * 7 + offset) % uLayers))).rgb;
    fragColor = vec4(c * 0.125, 1.0);
}
