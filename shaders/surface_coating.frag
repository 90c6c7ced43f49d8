// Table-driven coating shading (Filip et al. 2021, Sec. 6 and 8.1): every render mode is
// "image source[iT] × scale[iT]" for the eight grid cells iT around the fragment's (θh, θd, φh),
// interpolated trilinearly (φh wraps, θh and θd clamp to the captured range). The images sit in
// a tile atlas with a mip chain: one tile per array layer, wrapped and filtered by the hardware,
// or padded cells, several per layer, whose level is chosen here from the derivatives of the
// unwrapped tile coordinate so that wrapping never breaks them.
#version 330 core

#include "coating_uniforms.glsl"  // generated from coating_uniforms.h

#include "common_shading.glsl"
#include "environment_lighting.glsl"
#include "common_alignment.glsl"
#include "common_tiling.glsl"

in vec3 vPosition;
in vec3 vNormal;
in vec3 vTangent;
in vec2 vUv;

uniform sampler2DArray uAtlas;
uniform sampler2DArray uAtlasOdd;  // ANICOAT_TWO_ARRAYS: the odd images (uAtlas the even ones)
uniform sampler2D uTable;   // RGBA32F per cell and its φh neighbour: (image, scale) of (iθh, iθd, iφh) and of
                            // (iθh, iθd, (iφh + 1) mod nφh); texel (iφh, iθh·nθd + iθd)
uniform sampler2D uTableGain;  // RGBA32F colour-true gains (uChannelGain = 1): texel (2iφh, row) the
                               // cell's RGB gain, (2iφh + 1, row) its φh neighbour's


out vec4 fragColor;

// The ramp of the sharpened bilinear weights and, for one tile per layer, the sharpened
// coordinates of the fragment (common_tiling.glsl), set in main.
float gRamp = 1.0;
vec2 gSharpened;

// One tile per layer: with the footprint statistics (ANICOAT_FOOTPRINT), the cell's offset
// coordinate at the footprint's level with sharpened weights (common_tiling.glsl); without, the
// unwrapped tile coordinate, whose implicit derivatives pick the level of the full mip chain
// (its last level is the mean).
vec3 fetchLayer(sampler2DArray atlas, vec2 at, float layer, float level) {
#ifdef ANICOAT_FOOTPRINT
    return textureLod(atlas, vec3(gSharpened, layer), level).rgb;
#else
    return texture(atlas, vec3(at, layer)).rgb;
#endif
}

#ifdef ANICOAT_ONE_TILE_PER_LAYER
// One tile per layer (shading.h AtlasLayout::oneTilePerLayer): layer k is image k, repeated in
// hardware.
vec3 sampleTile(float image, vec2 tile, vec2 inCell, float level) {
    return fetchLayer(uAtlas, tile, image, level);
}
#else
// Padded cells (row-major, layer after layer): the atlas position of image k, sampled at the
// fragment's position inside the tile, at the level atlasLevel chose.
vec3 sampleTile(float image, vec2 tile, vec2 inCell, float level) {
    float layer = floor((image + 0.5) * uAtlasCells.z);
    float cell = image - layer * uAtlasCells.x;
    float row = floor((cell + 0.5) / uAtlasCells.y);
    vec2 origin = vec2(cell - row * uAtlasCells.y, row) * uCellSize + uPadOrigin;
#ifdef ANICOAT_FOOTPRINT
    return textureLod(uAtlas, vec3(sharpenedAt(origin + inCell, level, gRamp, uLayerSize), layer), level).rgb;
#else
    return textureLod(uAtlas, vec3(origin + inCell, layer), level).rgb;
#endif
}
#endif

// The table lookup for one light direction (shadeLight in core/src/shading/cpu_render.cpp): the BRDF
// interpolated over the eight grid cells around its (θh, θd, φh), 1/sr. `at` is the (offset)
// tile coordinate, `gain` the footprint's blend towards the mean (tile_sampling.h, g ≤ 1).
vec3 shadeLight(vec3 wiL, vec3 woL, vec2 at, vec2 inCell, float level, float gain) {
    vec3 a = halfDiffAngles(wiL, woL);
    vec3 sh = clampedSegment(a.x, uAxisStart.x, uAxisStep.x, uAxisCount.x);
    vec3 sd = clampedSegment(a.z, uAxisStart.y, uAxisStep.y, uAxisCount.y);
    vec3 sp = wrappedSegment(a.y, uAxisStart.z, uAxisStep.z, uAxisCount.z);
    vec3 brdf = vec3(0.0);
    for (int k = 0; k < 4; ++k) {
        int bh = k >> 1, bd = k & 1;
        float w = segmentWeight(sh, bh) * segmentWeight(sd, bd);
        int ih = segmentIndex(sh, bh);
        int id = segmentIndex(sd, bd);
        vec4 pair = texelFetch(uTable, ivec2(int(sp.x), ih * uAxisCount.y + id), 0);
        // Colour-true shifting: per-channel gains on top of the scale (exactly the scalar weight
        // without them).
        vec3 w0 = vec3(w * segmentWeight(sp, 0) * pair.y), w1 = vec3(w * segmentWeight(sp, 1) * pair.w);
        if (uChannelGain == 1) {
            w0 *= texelFetch(uTableGain, ivec2(2 * int(sp.x), ih * uAxisCount.y + id), 0).rgb;
            w1 *= texelFetch(uTableGain, ivec2(2 * int(sp.x) + 1, ih * uAxisCount.y + id), 0).rgb;
        }
#ifdef ANICOAT_TWO_ARRAYS
        // The two φh neighbours are one even and one odd image (shading.h atlasArrays): each
        // array is read once per corner, image k at layer k / 2.
        bool firstEven = mod(pair.x, 2.0) < 0.5;
        float even = firstEven ? pair.x : pair.z, odd = firstEven ? pair.z : pair.x;
        brdf += (firstEven ? w0 : w1) * fetchLayer(uAtlas, at, floor(even * 0.5), level);
        brdf += (firstEven ? w1 : w0) * fetchLayer(uAtlasOdd, at, floor(odd * 0.5), level);
#else
        brdf += w0 * sampleTile(pair.x, at, inCell, level);
        brdf += w1 * sampleTile(pair.z, at, inCell, level);
#endif
    }
#ifdef ANICOAT_FOOTPRINT
    // Beyond the reliable level the spread falls towards the interpolated mean (g ≤ 1: never
    // negative).
    vec3 mean = interpolatedMean(sh, sd, sp, uAxisCount);
    brdf = mean + gain * (brdf - mean);
#endif
    return brdf;
}

void main() {
    // Derivatives first, in uniform control flow.
    vec2 tile = vUv * uTileScale;
    vec2 dx = dFdx(tile) * uTileSizePx, dy = dFdy(tile) * uTileSizePx;
    float rho = max(length(dx), length(dy));
    float lod = rho > 1.0 ? log2(rho) : 0.0;
    // tile_sampling.h: each tile-sized cell reads the tile at its own offset, at the footprint's
    // level with sharpened weights (the spread of a box pixel of the footprint, never negative).
#ifdef ANICOAT_FOOTPRINT
    vec2 at = tile + stochasticTileOffset(tile);
    vec2 entry = footprintEntry(lod);
    float sampledLod = footprintLevel(lod);
    gRamp = magnifiedRamp(entry.x, rho);
    float gain = entry.y;
#else
    vec2 at = tile;
    float sampledLod = lod;
    float gain = 1.0;
#endif

    mat3 frame = alignmentFrame(vPosition, vNormal, vTangent, vUv, uAxisMode, uAxisDirection, uAlignment);
    vec3 wo = normalize(uEye - vPosition);
    vec3 woL = wo * frame;  // (t·ω, b·ω, n·ω)
    vec2 inCell = fract(at) * uTileSizePx / uLayerSize;
    // shading.h atlasLevel: beyond the image levels, trilinear filtering towards the mean level
    // fades to the tile mean as the footprint grows to a whole tile.
#ifdef ANICOAT_ONE_TILE_PER_LAYER
    float level = sampledLod;  // the full chain (fetchLayer; unused by the plain texture())
#ifdef ANICOAT_FOOTPRINT
    gSharpened = sharpenedAt(fract(at), level, gRamp, uTileSizePx);
#endif
#else
    float level = sampledLod <= uMaxLod ? sampledLod : uMaxLod + min((sampledLod - uMaxLod) / uMeanSpan, 1.0);
#endif
    float fo = uCoat == 1 ? fresnelDielectric(woL.z, uCoatIor) : 0.0;
    vec3 color = vec3(0.0);
    // A uniform loop bound: the samples in shadeLight take implicit derivatives, which need
    // every fragment of the 2×2 quad in uniform control flow, so no light returns early either.
    for (int k = 0; k < uLightCount; ++k) {
        vec3 irradiance;
        vec3 wiL = lightDirection(k, vPosition, irradiance) * frame;
        bool lit = wiL.z > 0.0 && woL.z > 0.0;
        vec3 brdf = shadeLight(wiL, woL, at, inCell, level, gain);
        float t = uCoat == 1 ? (1.0 - fresnelDielectric(wiL.z, uCoatIor)) * (1.0 - fo) : 1.0;
        color += lit ? brdf * irradiance * (wiL.z * t) : vec3(0.0);
    }
    if (uRemainder == 1 && woL.z > 0.0) {
        // shIrradiance × albedoAt / π (cpu_render.cpp shadePoint), through the coat.
        vec3 e = remainderIrradiance(frame[2]);
        float x = clamp(woL.z * 16.0 - 0.5, 0.0, 15.0);
        int i = min(int(x), 14);
        vec3 albedo = mix(uAlbedo[i], uAlbedo[i + 1], x - float(i));
        float t = uCoat == 1 ? (1.0 - fo) * uCoatRestTransmission : 1.0;
        color = max(color + albedo * kInvPi * e * t, vec3(0.0));
    }
    if (uCoat == 1 && uLightIntensity > 0.0) {
        // The coat's own highlight of the point light (the environment's is the fetch below).
        vec3 toLight = uLightPos - vPosition;
        float r2 = dot(toLight, toLight);
        vec3 wiL = toLight * inversesqrt(r2) * frame;
        color += vec3(coatSpecular(wiL, woL, uCoatIor, uCoatRoughness) * max(wiL.z, 0.0) * uLightIntensity / r2);
    }
    if (uCoatEnvironment == 1 && woL.z > 0.0) color += fo * environmentRadiance(2.0 * woL.z * frame[2] - wo, uCoatLevel);
    fragColor = vec4(color, 1.0);
}
