#include "anicoat/view/orbit_camera.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "anicoat/core/geometry/angles.h"

namespace anicoat {

void OrbitCamera::orbit(double dYawDeg, double dPitchDeg) {
    m_yawDeg = std::fmod(m_yawDeg + dYawDeg, 360.0);
    m_pitchDeg = std::clamp(m_pitchDeg + dPitchDeg, -kMaxPitchDeg, kMaxPitchDeg);
}

void OrbitCamera::zoom(double factor) {
    if (!(factor > 0.0) || !std::isfinite(factor)) return;
    m_distance = std::clamp(m_distance * factor, kMinDistance, kMaxDistance);
}

void OrbitCamera::pan(double dxFraction, double dyFraction) {
    const CameraPose p = pose();
    const glm::dvec3 forward = glm::normalize(p.target - p.eye);
    const glm::dvec3 right = glm::normalize(glm::cross(forward, p.up));
    const glm::dvec3 up = glm::cross(right, forward);
    const double visibleHeight = 2.0 * m_distance * std::tan(degToRad(m_fovYDeg) * 0.5);
    m_target += (-dxFraction * right + dyFraction * up) * visibleHeight;
}

void OrbitCamera::fit(const glm::dvec3& boxMin, const glm::dvec3& boxMax) {
    m_target = (boxMin + boxMax) * 0.5;
    const double radius = std::max(0.5 * glm::length(boxMax - boxMin), kMinDistance);
    // 1.15: a margin so the silhouette does not touch the window border.
    m_distance = std::clamp(1.15 * radius / std::sin(degToRad(m_fovYDeg) * 0.5), kMinDistance, kMaxDistance);
}

CameraPose OrbitCamera::pose() const {
    const double yaw = degToRad(m_yawDeg), pitch = degToRad(m_pitchDeg);
    const glm::dvec3 offset{std::sin(yaw) * std::cos(pitch), std::sin(pitch), std::cos(yaw) * std::cos(pitch)};
    CameraPose p;
    p.target = m_target;
    p.eye = m_target + offset * m_distance;
    p.up = {0.0, 1.0, 0.0};
    p.fovYDeg = m_fovYDeg;
    return p;
}

void OrbitCamera::setPose(const glm::dvec3& eye, const glm::dvec3& target) {
    const glm::dvec3 d = eye - target;
    m_target = target;
    m_distance = std::clamp(glm::length(d), kMinDistance, kMaxDistance);
    const glm::dvec3 n = d / std::max(glm::length(d), 1e-300);
    m_pitchDeg = std::clamp(radToDeg(std::asin(std::clamp(n.y, -1.0, 1.0))), -kMaxPitchDeg, kMaxPitchDeg);
    m_yawDeg = radToDeg(std::atan2(n.x, n.z));
}

glm::dvec3 orbitPoint(const glm::dvec3& position, const glm::dvec3& centre, double dYawDeg, double dPitchDeg) {
    OrbitCamera c;
    c.setPose(position, centre);
    c.orbit(dYawDeg, dPitchDeg);
    return c.pose().eye;
}

}  // namespace anicoat
