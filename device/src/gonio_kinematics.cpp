#include "anicoat/device/gonio_kinematics.h"

#include <cmath>

#include "anicoat/core/geometry/angles.h"

namespace anicoat::device {

namespace {

constexpr std::size_t kLightElevation = static_cast<std::size_t>(FourAxisGonio::Axis::LightElevation);
constexpr std::size_t kLightAzimuth = static_cast<std::size_t>(FourAxisGonio::Axis::LightAzimuth);
constexpr std::size_t kCameraElevation = static_cast<std::size_t>(FourAxisGonio::Axis::CameraElevation);
constexpr std::size_t kTurntable = static_cast<std::size_t>(FourAxisGonio::Axis::Turntable);

void polar(const glm::dvec3& v, double& theta, double& phi) {
    const double rxy = std::hypot(v.x, v.y);
    theta = std::atan2(rxy, v.z);
    phi = rxy > kPoleEpsilon ? std::atan2(v.y, v.x) : 0.0;
}

// Wraps to (−π, π], the range of the azimuthal axes.
double wrapSigned(double a) { return azimuthDifference(a, 0.0); }

}  // namespace

std::string FourAxisGonio::checkAxes(std::span<const AxisSpec> axes) const {
    const AxisSpec& light = axes[kLightElevation];
    const AxisSpec& camera = axes[kCameraElevation];
    if (light.min < 0.0 || light.max >= degToRad(90.0) || camera.min < 0.0 || camera.max >= degToRad(90.0))
        return "elevations (zenith angles) must lie in [0°, 90°)";
    return {};
}

DirectionPair FourAxisGonio::forward(const AxisPositions& axes) const {
    const double tau = axes[kTurntable];
    const glm::dvec3 lightInst = sphericalDirection(axes[kLightElevation], axes[kLightAzimuth]);
    const glm::dvec3 cameraInst = sphericalDirection(axes[kCameraElevation], 0.0);
    DirectionPair p;
    p.wi = rotateZ(lightInst, -tau);
    p.wo = rotateZ(cameraInst, -tau);
    return p;
}

std::optional<AxisPositions> FourAxisGonio::inverse(const DirectionPair& dirs, std::span<const AxisSpec> axes,
                                                    std::string*) const {
    double theta_i, phi_i, theta_o, phi_o;
    polar(dirs.wi, theta_i, phi_i);
    polar(dirs.wo, theta_o, phi_o);
    AxisPositions ax(kAxisNames.size());
    // The camera arm lies at instrument azimuth 0: the turntable brings ωo's azimuth there.
    // With the camera at the pole any τ works; 0 keeps the turntable still.
    const double tau = theta_o > kPoleEpsilon ? wrapSigned(-phi_o) : 0.0;
    ax[kCameraElevation] = theta_o;
    ax[kTurntable] = tau;
    ax[kLightElevation] = theta_i;
    // With the light at the pole its azimuth does not matter: it stays at home.
    const AxisSpec& az = axes[kLightAzimuth];
    double& phi = ax[kLightAzimuth];
    phi = theta_i > kPoleEpsilon ? wrapSigned(phi_i + tau) : az.home;
    if (phi > az.max && phi - 2 * kPi >= az.min) phi -= 2 * kPi;
    if (phi < az.min && phi + 2 * kPi <= az.max) phi += 2 * kPi;
    return ax;
}

}  // namespace anicoat::device
