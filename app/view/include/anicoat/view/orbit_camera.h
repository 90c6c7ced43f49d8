// The viewer's camera: orbit about a target (yaw about world y, pitch), zoom by distance, pan in
// the view plane, and fit to a bounding box. Pure math, no window, so it is tested headless.
#pragma once

#include <glm/vec3.hpp>

namespace anicoat {

struct CameraPose {
    glm::dvec3 eye{0.0, 0.0, 4.0};
    glm::dvec3 target{0.0};
    glm::dvec3 up{0.0, 1.0, 0.0};
    double fovYDeg = 30.0;
};

class OrbitCamera {
public:
    OrbitCamera() = default;

    // Angles in degrees (the UI's unit); pitch is kept inside ±kMaxPitchDeg.
    void orbit(double dYawDeg, double dPitchDeg);
    // Multiplies the distance by `factor` (> 0), kept within [kMinDistance, kMaxDistance].
    void zoom(double factor);
    // Moves target and eye along the view plane by fractions of the visible height.
    void pan(double dxFraction, double dyFraction);
    // Centres on a box and sets the distance so that its bounding sphere fills the vertical
    // field of view with a small margin; keeps yaw and pitch.
    void fit(const glm::dvec3& boxMin, const glm::dvec3& boxMax);

    CameraPose pose() const;
    // Sets yaw, pitch and distance from an eye and target.
    void setPose(const glm::dvec3& eye, const glm::dvec3& target);

    double yawDeg() const { return m_yawDeg; }
    double pitchDeg() const { return m_pitchDeg; }
    double distance() const { return m_distance; }
    const glm::dvec3& target() const { return m_target; }
    double fovYDeg() const { return m_fovYDeg; }
    void setFovYDeg(double fov) { m_fovYDeg = fov; }

    // 89°: at ±90° the view direction would be parallel to up and the frame degenerate.
    static constexpr double kMaxPitchDeg = 89.0;
    static constexpr double kMinDistance = 1e-3;
    static constexpr double kMaxDistance = 1e4;

private:
    double m_yawDeg = 0.0;
    double m_pitchDeg = 8.0;
    double m_distance = 4.24;
    double m_fovYDeg = 30.0;
    glm::dvec3 m_target{0.0};
};

// Rotates `position` about `centre` by yaw (about world y) and pitch (about the horizontal axis
// perpendicular to the offset), degrees; the distance to the centre is kept. Used to drag the
// light; pitch stops short of the poles.
glm::dvec3 orbitPoint(const glm::dvec3& position, const glm::dvec3& centre, double dYawDeg, double dPitchDeg);

}  // namespace anicoat
