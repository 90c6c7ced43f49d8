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

// FootprintModel::gainAt.
float footprintGain(float lod) {
    float p = clamp(lod * 4.0, 0.0, 63.0);
    int i = int(floor(p));
    float f = p - float(i);
    return i < 63 ? mix(uFootprintGain[i], uFootprintGain[i + 1], f) : uFootprintGain[63];
}

// The eight-corner interpolation of the cells' scaled means (the segments of lookupCorners).
vec3 interpolatedMean(vec3 sh, vec3 sd, vec3 sp, ivec3 counts) {
    vec3 at = vec3((sp.x + sp.z + 0.5) / float(counts.z), (sd.x + sd.z + 0.5) / float(counts.y),
                   (sh.x + sh.z + 0.5) / float(counts.x));
    return texture(uMeanTable, at).rgb;
}
