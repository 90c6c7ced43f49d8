// Tile sampling with the coating's footprint statistics (the ANICOAT_FOOTPRINT variants): core/include/anicoat/core/shading/tile_sampling.h
// and core/src/shading/tile_sampling.cpp, function for function (same hash, same gain table).

// Its values are members of the CoatingUniforms block (coating_uniforms.h), which the including
// shader declares first (#include "coating_uniforms.glsl").
uniform sampler3D uMeanTable;        // scale × image mean per cell, texel (iφh, iθd, iθh)

// pcg2d (Jarzynski & Olano 2020, JCGT 9(3)).
uvec2 pcg2d(uvec2 v) {
    v = v * 1664525u + 1013904223u;
    v.x += v.y * 1664525u;
    v.y += v.x * 1664525u;
    v = v ^ (v >> 16u);
    v.x += v.y * 1664525u;
    v.y += v.x * 1664525u;
    v = v ^ (v >> 16u);
    return v;
}

// stochasticTileOffset: the random offset of the cell ⌊tile⌋, 24 bits per axis.
vec2 stochasticTileOffset(vec2 tile) {
    uvec2 v = pcg2d(uvec2(ivec2(floor(tile))));
    return vec2(v >> 8u) / 16777216.0;
}

// FootprintModel::level: the level read at `lod`.
float footprintLevel(float lod) {
    return min(floor(clamp(lod, 0.0, 15.0)), uReliableLod);
}

// FootprintModel::at: (ramp, gain) at `lod`, linear within the row of ⌊lod⌋.
vec2 footprintEntry(float lod) {
    float l = clamp(lod, 0.0, 15.999);
    float row = floor(l);
    float p = (l - row) * 4.0;
    float k = min(floor(p), 3.0);
    int i = int(row) * 5 + int(k);
    return mix(uFootprint[i], uFootprint[i + 1], p - k);
}

// magnifiedRamp: a pixel of rho < 1 texels widens the ramp to 1 − rho.
float magnifiedRamp(float ramp, float rho) {
    return rho < 1.0 ? max(ramp, 1.0 - rho) : ramp;
}

// sharpenedWeight applied through the hardware's bilinear filter: the coordinate at which
// GL_LINEAR's weights on a level of `size` texels are the sharpened ones.
vec2 sharpenedCoord(vec2 uv, vec2 size, float ramp) {
    vec2 x = uv * size - 0.5;
    vec2 i = floor(x);
    vec2 w = clamp((x - i - 0.5) / max(ramp, 1.0 / 1024.0) + 0.5, 0.0, 1.0);
    return (i + 0.5 + w) / size;
}

// The sharpened lookup at one level (CpuShadingData::sampleTile with the footprint statistics).
// Where every image shares the coordinate (one tile per layer) it is computed once per
// fragment; padded cells compute it per image. `size0`: the layer's texels at level 0.
vec2 sharpenedAt(vec2 uv, float level, float ramp, vec2 size0) {
    return sharpenedCoord(uv, max(floor(size0 / exp2(level)), vec2(1.0)), ramp);
}

// The eight-corner interpolation of the cells' scaled means (the segments of lookupCorners).
vec3 interpolatedMean(vec3 sh, vec3 sd, vec3 sp, ivec3 counts) {
    vec3 at = vec3((sp.x + sp.z + 0.5) / float(counts.z), (sd.x + sd.z + 0.5) / float(counts.y),
                   (sh.x + sh.z + 0.5) / float(counts.x));
    return texture(uMeanTable, at).rgb;
}
