// The shading frame of core/include/anicoat/core/shading/shading.h (same name, same argument
// order) and the half/difference lookup (common_halfdiff.glsl, the twin of halfdiff_lookup.h).
// MERL frame: n = z, t = x.

#include "common_halfdiff.glsl"

// shadingFrame: tangent orthogonalized against n, optionally replaced by a world direction
// projected onto the tangent plane, then rotated by the alignment (cos, sin) about n.
mat3 shadingFrame(vec3 normal, vec3 uvTangent, int axisMode, vec3 axisDirection, vec2 alignment) {
    vec3 n = normalize(normal);
    vec3 raw = uvTangent;
    if (axisMode == 1) {
        vec3 p = axisDirection - n * dot(n, axisDirection);
        if (dot(p, p) > 1e-8) raw = p;
    }
    vec3 t = raw - n * dot(n, raw);
    // A degenerate tangent falls back to a fixed direction orthogonal to n; one normalization
    // for either case.
    if (dot(t, t) <= 1e-24) t = cross(n, abs(n.x) < 0.9 ? vec3(1, 0, 0) : vec3(0, 1, 0));
    t *= inversesqrt(dot(t, t));
    vec3 b = cross(n, t);
    // Rotated by the alignment about n: n × (c t + s b) = c b − s t.
    return mat3(alignment.x * t + alignment.y * b, alignment.x * b - alignment.y * t, n);
}
