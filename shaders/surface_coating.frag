// Table-driven coating shading (Filip et al. 2021, Sec. 6 and 8.1): every render mode is
// "image source[iT] × scale[iT]" for the eight grid cells iT around the fragment's (θh, θd, φh),
// interpolated trilinearly (φh wraps, θh and θd clamp to the captured range). The images sit in
// a padded tile atlas (several tiles per array layer) with a mip chain; the level is chosen here
// from the derivatives of the unwrapped tile coordinate so that wrapping never breaks them.
#version 330 core

#include "common_shading.glsl"

in vec3 vPosition;
in vec3 vNormal;
in vec3 vTangent;
in vec2 vUv;

uniform sampler2DArray uAtlas;
uniform sampler2D uTable;   // RG32F: x = source image, y = scale; texel (iφh, iθh·nθd + iθd)
uniform sampler2D uMeans;   // RGB32F tile means, texel (k % width, k / width)
uniform int uMeansWidth;

uniform vec3 uAxisStart;    // θh0, θd0, φh0
uniform vec3 uAxisStep;
uniform ivec3 uAxisCount;

uniform ivec4 uAtlasGrid;   // cols, tiles per layer, cell width, cell height
uniform vec2 uLayerSize;
uniform vec2 uTileSizePx;
uniform float uPad;
uniform float uMaxLod;
uniform float uMeanSpan;

uniform float uTileScale;   // tiles per scene unit of uv
uniform vec3 uEye;
uniform vec3 uLightPos;
uniform float uLightIntensity;
uniform vec2 uAlignment;    // cos, sin of the alignment angle
uniform int uAxisMode;      // 0 uv tangent, 1 world direction
uniform vec3 uAxisDirection;

out vec4 fragColor;

vec3 sampleTile(int image, vec2 tile, float lod) {
    int layer = image / uAtlasGrid.y;
    int cell = image - layer * uAtlasGrid.y;
    int cy = cell / uAtlasGrid.x;
    int cx = cell - cy * uAtlasGrid.x;
    vec2 f = fract(tile);
    vec2 uv = (vec2(cx * uAtlasGrid.z, cy * uAtlasGrid.w) + uPad + f * uTileSizePx) / uLayerSize;
    vec3 c = textureLod(uAtlas, vec3(uv, float(layer)), min(lod, uMaxLod)).rgb;
    if (lod > uMaxLod) {
        // Beyond the stored levels, fade to the tile mean (shading.h, CpuShadingData::sampleTile).
        float m = clamp((lod - uMaxLod) / uMeanSpan, 0.0, 1.0);
        vec3 mean = texelFetch(uMeans, ivec2(image % uMeansWidth, image / uMeansWidth), 0).rgb;
        c = mix(c, mean, m);
    }
    return c;
}

void main() {
    // Derivatives first, in uniform control flow.
    vec2 tile = vUv * uTileScale;
    vec2 dx = dFdx(tile) * uTileSizePx, dy = dFdy(tile) * uTileSizePx;
    float rho = max(length(dx), length(dy));
    float lod = rho > 1.0 ? log2(rho) : 0.0;

    mat3 frame = shadingFrame(vNormal, vTangent, uAxisMode, uAxisDirection, uAlignment);
    vec3 toLight = uLightPos - vPosition;
    float r2 = dot(toLight, toLight);
    vec3 wi = toLight * inversesqrt(r2);
    vec3 wo = normalize(uEye - vPosition);
    vec3 wiL = wi * frame;  // (t·ω, b·ω, n·ω)
    vec3 woL = wo * frame;
    if (wiL.z <= 0.0 || woL.z <= 0.0) {
        fragColor = vec4(0.0, 0.0, 0.0, 1.0);
        return;
    }
    vec3 a = lookupAngles(wiL, woL);
    vec3 sh = clampedSegment(a.x, uAxisStart.x, uAxisStep.x, uAxisCount.x);
    vec3 sd = clampedSegment(a.z, uAxisStart.y, uAxisStep.y, uAxisCount.y);
    vec3 sp = wrappedSegment(a.y, uAxisStart.z, uAxisStep.z, uAxisCount.z);
    vec3 brdf = vec3(0.0);
    for (int k = 0; k < 8; ++k) {
        int bh = k >> 2, bd = (k >> 1) & 1, bp = k & 1;
        float w = (bh == 1 ? sh.z : 1.0 - sh.z) * (bd == 1 ? sd.z : 1.0 - sd.z) * (bp == 1 ? sp.z : 1.0 - sp.z);
        int ih = int(bh == 1 ? sh.y : sh.x);
        int id = int(bd == 1 ? sd.y : sd.x);
        int ip = int(bp == 1 ? sp.y : sp.x);
        vec2 entry = texelFetch(uTable, ivec2(ip, ih * uAxisCount.y + id), 0).xy;
        brdf += (w * entry.y) * sampleTile(int(entry.x + 0.5), tile, lod);
    }
    fragColor = vec4(brdf * (wiL.z * uLightIntensity / r2), 1.0);
}
