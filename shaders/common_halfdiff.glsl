// The per-fragment half/difference lookup, line for line the twin of
// core/include/anicoat/core/shading/halfdiff_lookup.h (same function names, same argument order,
// same steps; tests/app/test_halfdiff_twin.cpp runs both on the same direction pairs).

const float kPi = 3.14159265358979;

// halfDiffAngles: x = θh, y = φh in [0, 2π), z = θd = angle(ωi, h) (Rusinkiewicz 1998); every
// angle a two-argument arctangent (well conditioned; llvmpipe's acos is good to about 1e-4 rad),
// φh = 0 at the pole (atan(0, 0) is undefined in GLSL).
vec3 halfDiffAngles(vec3 wi, vec3 wo) {
    const float kTwoPi = 6.28318530717958647692;
    vec3 h = wi + wo;
    float len2 = dot(h, h);
    h = len2 > 1e-24 ? h * inversesqrt(len2) : vec3(0, 0, 1);
    float theta_h = atan(sqrt(h.x * h.x + h.y * h.y), h.z);
    float phi_h = h.x == 0.0 && h.y == 0.0 ? 0.0 : atan(h.y, h.x);
    if (phi_h < 0.0) phi_h += kTwoPi;
    float theta_d = atan(length(cross(wi, h)), dot(wi, h));
    return vec3(theta_h, phi_h, theta_d);
}

// One clamped axis (θh or θd): (i0, i1, fraction).
vec3 clampedSegment(float x, float x0, float dx, int n) {
    float p = n > 1 ? (x - x0) / dx : 0.0;
    p = clamp(p, 0.0, float(n - 1));
    float i0 = min(floor(p), float(n - 1));
    return vec3(i0, min(i0 + 1.0, float(n - 1)), p - i0);
}

// The wrapped φh axis: (i0, i1, fraction), i1 = (i0 + 1) mod n.
vec3 wrappedSegment(float phi, float phi0, float dphi, int n) {
    float p = mod((phi - phi0) / dphi, float(n));
    float i0 = floor(p);
    if (i0 >= float(n)) i0 = 0.0;
    float f = clamp(p - i0, 0.0, 1.0);
    return vec3(i0, mod(i0 + 1.0, float(n)), f);
}

// A segment's grid index and linear weight on its lower (upper = 0) or upper (upper = 1) end.
int segmentIndex(vec3 s, int upper) {
    return int(upper == 1 ? s.y : s.x);
}
float segmentWeight(vec3 s, int upper) {
    return upper == 1 ? s.z : 1.0 - s.z;
}
