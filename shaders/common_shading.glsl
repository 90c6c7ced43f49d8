// The shading model of core/include/anicoat/core/shading/shading.h, function for function (same names,
// same argument order). Rusinkiewicz 1998 half/difference angles, MERL frame: n = z, t = x.

const float kPi = 3.14159265358979;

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

// lookupAngles: x = θh, y = φh in [0, 2π), z = θd (angle between ωi and h).
vec3 lookupAngles(vec3 wi, vec3 wo) {
    vec3 h = wi + wo;
    float len2 = dot(h, h);
    h = len2 > 1e-24 ? h * inversesqrt(len2) : vec3(0, 0, 1);
    float theta_h = acos(clamp(h.z, -1.0, 1.0));
    float phi_h = atan(h.y, h.x);
    if (phi_h < 0.0) phi_h += 2.0 * kPi;
    float theta_d = acos(clamp(dot(wi, h), -1.0, 1.0));
    return vec3(theta_h, phi_h, theta_d);
}

// One clamped axis of lookupCorners: (i0, i1, fraction).
vec3 clampedSegment(float x, float x0, float dx, int n) {
    float p = n > 1 ? (x - x0) / dx : 0.0;
    p = clamp(p, 0.0, float(n - 1));
    float i0 = min(floor(p), float(n - 1));
    return vec3(i0, min(i0 + 1.0, float(n - 1)), p - i0);
}

// The wrapped φh axis of lookupCorners: (i0, i1, fraction).
vec3 wrappedSegment(float phi, float phi0, float dphi, int n) {
    float p = mod((phi - phi0) / dphi, float(n));
    float i0 = floor(p);
    if (i0 >= float(n)) i0 = 0.0;
    float f = clamp(p - i0, 0.0, 1.0);
    return vec3(i0, mod(i0 + 1.0, float(n)), f);
}
