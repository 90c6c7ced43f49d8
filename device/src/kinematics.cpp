#include "anicoat/device/kinematics.h"

#include <cmath>
#include <cstdio>

#include <glm/geometric.hpp>

#include "anicoat/core/geometry/angles.h"

namespace anicoat::device {

namespace {

void polar(const glm::dvec3& v, double& theta, double& phi) {
    const double rxy = std::hypot(v.x, v.y);
    theta = std::atan2(rxy, v.z);
    phi = rxy > 1e-12 ? std::atan2(v.y, v.x) : 0.0;
}

// Wraps to (−π, π], the range of the azimuthal axes.
double wrapSigned(double a) { return azimuthDifference(a, 0.0); }

std::string deg(double rad) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3f°", radToDeg(rad));
    return b;
}

}  // namespace

DirectionPair forwardKinematics(const AxisPositions& axes) {
    const double tau = axes[3];
    const glm::dvec3 lightInst = sphericalDirection(axes[0], axes[1]);
    const glm::dvec3 cameraInst = sphericalDirection(axes[2], 0.0);
    DirectionPair p;
    p.wi = rotateZ(lightInst, -tau);
    p.wo = rotateZ(cameraInst, -tau);
    return p;
}

std::optional<AxisPositions> inverseKinematics(const InstrumentSpec& spec, const DirectionPair& dirs, std::string* why) {
    double theta_i, phi_i, theta_o, phi_o;
    polar(dirs.wi, theta_i, phi_i);
    polar(dirs.wo, theta_o, phi_o);
    AxisPositions ax{};
    // The camera arm lies at instrument azimuth 0: the turntable brings ωo's azimuth there.
    // With the camera at the pole any τ works; 0 keeps the turntable still.
    const double tau = theta_o > 1e-12 ? wrapSigned(-phi_o) : 0.0;
    ax[2] = theta_o;
    ax[3] = tau;
    ax[0] = theta_i;
    ax[1] = theta_i > 1e-12 ? wrapSigned(phi_i + tau) : spec.axes[1].home;
    if (ax[1] > spec.axes[1].max && ax[1] - 2 * kPi >= spec.axes[1].min) ax[1] -= 2 * kPi;
    if (ax[1] < spec.axes[1].min && ax[1] + 2 * kPi <= spec.axes[1].max) ax[1] += 2 * kPi;
    for (std::size_t i = 0; i < kAxisCount; ++i) {
        // 1e-9 rad of slack: grid values converted from degrees land exactly on a limit.
        if (ax[i] < spec.axes[i].min - 1e-9 || ax[i] > spec.axes[i].max + 1e-9) {
            if (why)
                *why = std::string(kAxisNames[i]) + " " + deg(ax[i]) + " is outside [" + deg(spec.axes[i].min) + ", " +
                       deg(spec.axes[i].max) + "]";
            return std::nullopt;
        }
        ax[i] = std::clamp(ax[i], spec.axes[i].min, spec.axes[i].max);
    }
    const double sep = angleBetween(glm::normalize(dirs.wi), glm::normalize(dirs.wo));
    if (sep < spec.minLightCamera - 1e-9) {
        if (why) *why = "light and camera " + deg(sep) + " apart, below the minimum " + deg(spec.minLightCamera);
        return std::nullopt;
    }
    return ax;
}

HalfDiff actualAngles(const DirectionPair& dirs, const HalfDiff& nominal) {
    HalfDiff hd = toHalfDiff(dirs.wi, dirs.wo);
    // 1e-6 rad: 0.2 arc seconds, far below the 0.03° repeatability; a grid θh of 0 lands here.
    if (hd.theta_h < 1e-6) {
        const double sum = hd.phi_h + hd.phi_d;
        hd.phi_h = nominal.phi_h;
        hd.phi_d = wrapAzimuth(sum - nominal.phi_h);
    }
    return hd;
}

RealisedGeometry realise(const InstrumentSpec& spec, const HalfDiff& nominal) {
    RealisedGeometry g;
    g.nominal = nominal;
    HalfDiff target = nominal;
    // Light and camera are 2θd apart (Rusinkiewicz 1998): below the arms' minimum separation the
    // closest geometry keeps θh, φh and φd and raises θd to half that minimum.
    const double minTheta_d = spec.minLightCamera / 2.0 + 1e-7;
    if (target.theta_d < minTheta_d) {
        target.theta_d = minTheta_d;
        g.adjusted = true;
    }
    const DirectionPair dirs = fromHalfDiff(target);
    std::string why;
    const auto ax = inverseKinematics(spec, dirs, &why);
    if (!ax) {
        g.why = why;
        return g;
    }
    g.axes = *ax;
    g.reachable = true;
    g.dirs = forwardKinematics(g.axes);
    g.actual = actualAngles(g.dirs, nominal);
    return g;
}

}  // namespace anicoat::device
