// The per-fragment half/difference lookup, line for line the twin of shaders/common_halfdiff.glsl
// (same function names, same argument order, same steps): the lookup angles of a direction pair
// and the grid position along each axis. Templated on the scalar so that T = float is what the
// GPU computes and T = double is the CPU reference (cpu_render.h); a GL test compares the two.
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace anicoat {

// The GLSL built-ins the twin uses, with GLSL's definitions (OpenGL Shading Language 4.60,
// Sec. 8.3): mod(x, y) = x − y·floor(x/y), inversesqrt(x) = 1/√x.
namespace glsl {
template <class T>
T mod(T x, T y) {
    return x - y * std::floor(x / y);
}
template <class T>
T inversesqrt(T x) {
    return T(1) / std::sqrt(x);
}
}  // namespace glsl

template <class T>
using Vec3Of = glm::vec<3, T, glm::defaultp>;

// The lookup angles of unit directions ωi, ωo in the local frame (n = z, t = x): x = θh,
// y = φh in [0, 2π), z = θd = angle(ωi, h) (Rusinkiewicz 1998). φd is not looked up: it is fixed
// by the capture (Filip et al. 2021, Sec. 4). Every angle is a two-argument arctangent: acos
// loses precision near 0 (and llvmpipe's acos is a polynomial good to about 1e-4 rad), atan2 of
// (sine part, cosine part) is well conditioned everywhere. At the pole φh is 0 (GLSL leaves
// atan(0, 0) undefined).
template <class T>
Vec3Of<T> halfDiffAngles(Vec3Of<T> wi, Vec3Of<T> wo) {
    const T kTwoPi = T(6.28318530717958647692);
    Vec3Of<T> h = wi + wo;
    T len2 = glm::dot(h, h);
    h = len2 > T(1e-24) ? h * glsl::inversesqrt(len2) : Vec3Of<T>(0, 0, 1);
    T theta_h = std::atan2(std::sqrt(h.x * h.x + h.y * h.y), h.z);
    T phi_h = h.x == T(0) && h.y == T(0) ? T(0) : std::atan2(h.y, h.x);
    if (phi_h < T(0)) phi_h += kTwoPi;
    T theta_d = std::atan2(glm::length(glm::cross(wi, h)), glm::dot(wi, h));
    return Vec3Of<T>(theta_h, phi_h, theta_d);
}

// One clamped axis (θh or θd) of a uniform grid x0 + i·dx, i < n: (i0, i1, fraction). Outside the
// captured range the nearest captured value is taken (no extrapolation).
template <class T>
Vec3Of<T> clampedSegment(T x, T x0, T dx, int n) {
    T p = n > 1 ? (x - x0) / dx : T(0);
    p = std::clamp(p, T(0), T(n - 1));
    T i0 = std::min(std::floor(p), T(n - 1));
    return Vec3Of<T>(i0, std::min(i0 + T(1), T(n - 1)), p - i0);
}

// The wrapped φh axis (n steps of dphi cover the circle): (i0, i1, fraction), i1 = (i0 + 1) mod n.
template <class T>
Vec3Of<T> wrappedSegment(T phi, T phi0, T dphi, int n) {
    T p = glsl::mod((phi - phi0) / dphi, T(n));
    T i0 = std::floor(p);
    if (i0 >= T(n)) i0 = T(0);
    T f = std::clamp(p - i0, T(0), T(1));
    return Vec3Of<T>(i0, glsl::mod(i0 + T(1), T(n)), f);
}

// A segment's grid index and linear weight on its lower (upper = 0) or upper (upper = 1) end.
template <class T>
int segmentIndex(Vec3Of<T> s, int upper) {
    return int(upper == 1 ? s.y : s.x);
}
template <class T>
T segmentWeight(Vec3Of<T> s, int upper) {
    return upper == 1 ? s.z : T(1) - s.z;
}

}  // namespace anicoat
