// Rusinkiewicz half/difference parameterization (Rusinkiewicz 1998) with the conventions of the
// MERL BRDF reference code: z is the surface normal, x the tangent (φ = 0), y the bitangent.
#pragma once

#include <glm/vec3.hpp>

namespace anicoat {

// The four half/difference angles, radians.
struct HalfDiff {
    double theta_h = 0.0;
    double phi_h = 0.0;
    double theta_d = 0.0;
    double phi_d = 0.0;
};

// Incident and outgoing unit directions in the local frame (both point away from the surface).
struct DirectionPair {
    glm::dvec3 wi{0.0, 0.0, 1.0};
    glm::dvec3 wo{0.0, 0.0, 1.0};
};

// Distance from the pole axis (the xy length of a unit vector, θ for small θ) below which an
// azimuth is rounding noise: kinematics leave the azimuth free there (0, or an axis at home).
// 1e-12 rad is far below any encoder step and far above double rounding of unit vectors (1e-16).
inline constexpr double kPoleEpsilon = 1e-12;

// (ωi, ωo) -> (θh, φh, θd, φd). half = normalize(ωi + ωo), diff = Ry(−θh)·Rz(−φh)·ωi.
// At the poles the azimuth is undefined and returned as 0 (φh when θh = 0, φd when θd = 0).
// Directions need not be normalized; they must not be opposite (ωi + ωo = 0).
HalfDiff toHalfDiff(const glm::dvec3& wi, const glm::dvec3& wo);

// (θh, φh, θd, φd) -> (ωi, ωo). L = Rz(φh)·Ry(θh)·D(θd, φd), V = 2(H·L)H − L, where
// D(θ, φ) = (sinθ cosφ, sinθ sinφ, cosθ) and H = Rz(φh)·Ry(θh)·ẑ. Defined everywhere, poles included.
DirectionPair fromHalfDiff(const HalfDiff& hd);

// Half vector of the given angles (unit length).
glm::dvec3 halfVector(double theta_h, double phi_h);

// Spherical direction (sinθ cosφ, sinθ sinφ, cosθ).
glm::dvec3 sphericalDirection(double theta, double phi);

// Angle between two unit vectors, accurate also for nearly parallel vectors.
double angleBetween(const glm::dvec3& a, const glm::dvec3& b);

// Rotation of v about the z axis, then the y axis (right-handed, radians).
glm::dvec3 rotateZ(const glm::dvec3& v, double angle);
glm::dvec3 rotateY(const glm::dvec3& v, double angle);

}  // namespace anicoat
