#include "anicoat/core/geometry/halfdiff.h"

#include <cmath>

#include <glm/geometric.hpp>

#include "anicoat/core/util/error.h"

namespace anicoat {

glm::dvec3 rotateZ(const glm::dvec3& v, double angle) {
    const double c = std::cos(angle), s = std::sin(angle);
    return {c * v.x - s * v.y, s * v.x + c * v.y, v.z};
}

glm::dvec3 rotateY(const glm::dvec3& v, double angle) {
    const double c = std::cos(angle), s = std::sin(angle);
    return {c * v.x + s * v.z, v.y, -s * v.x + c * v.z};
}

glm::dvec3 sphericalDirection(double theta, double phi) {
    const double st = std::sin(theta);
    return {st * std::cos(phi), st * std::sin(phi), std::cos(theta)};
}

glm::dvec3 halfVector(double theta_h, double phi_h) { return sphericalDirection(theta_h, phi_h); }

double angleBetween(const glm::dvec3& a, const glm::dvec3& b) {
    // atan2 of |a×b| and a·b keeps full precision near 0 and π, unlike acos.
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

namespace {

// Polar angle from the +z axis and azimuth, both accurate at the poles (atan2, not acos).
void polarAzimuth(const glm::dvec3& v, double& theta, double& phi) {
    const double rxy = std::hypot(v.x, v.y);
    theta = std::atan2(rxy, v.z);
    phi = rxy > 0.0 ? std::atan2(v.y, v.x) : 0.0;
    if (phi < 0.0) phi += 2.0 * 3.14159265358979323846;
}

}  // namespace

HalfDiff toHalfDiff(const glm::dvec3& wiIn, const glm::dvec3& woIn) {
    const glm::dvec3 wi = glm::normalize(wiIn);
    const glm::dvec3 wo = glm::normalize(woIn);
    const glm::dvec3 sum = wi + wo;
    const double len = glm::length(sum);
    if (!(len > 1e-12)) throw ValueError("toHalfDiff: incident and outgoing directions are opposite");
    const glm::dvec3 half = sum / len;

    HalfDiff hd;
    polarAzimuth(half, hd.theta_h, hd.phi_h);
    // Rusinkiewicz 1998: the difference vector is ωi expressed in the frame where H is the pole.
    const glm::dvec3 diff = rotateY(rotateZ(wi, -hd.phi_h), -hd.theta_h);
    polarAzimuth(diff, hd.theta_d, hd.phi_d);
    return hd;
}

DirectionPair fromHalfDiff(const HalfDiff& hd) {
    const glm::dvec3 d = sphericalDirection(hd.theta_d, hd.phi_d);
    const glm::dvec3 l = rotateZ(rotateY(d, hd.theta_h), hd.phi_h);
    const glm::dvec3 h = halfVector(hd.theta_h, hd.phi_h);
    DirectionPair p;
    p.wi = l;
    p.wo = 2.0 * glm::dot(h, l) * h - l;
    return p;
}

}  // namespace anicoat
