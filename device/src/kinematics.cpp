#include "anicoat/device/kinematics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>

#include <glm/geometric.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "anicoat/device/gonio_kinematics.h"

namespace anicoat::device {

namespace {

std::string deg(double rad) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3f°", radToDeg(rad));
    return b;
}

// The known arrangements: the built-in ones, then those registered at run time.
struct Registry {
    std::mutex mutex;
    std::vector<std::shared_ptr<const Kinematics>> list{std::make_shared<FourAxisGonio>()};
};

Registry& registry() {
    static Registry r;
    return r;
}

}  // namespace

std::shared_ptr<const Kinematics> findKinematics(std::string_view kind) {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    for (const auto& k : r.list)
        if (k->kind() == kind) return k;
    return nullptr;
}

std::vector<std::string> kinematicsKinds() {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    std::vector<std::string> kinds;
    for (const auto& k : r.list) kinds.emplace_back(k->kind());
    return kinds;
}

void registerKinematics(std::shared_ptr<const Kinematics> kinematics) {
    ANICOAT_CHECK(kinematics != nullptr, "registerKinematics: null kinematics");
    const std::string kind(kinematics->kind());
    if (kind.empty()) throw ValueError("kinematics: the kind must not be empty");
    if (kinematics->axisCount() < 1 || kinematics->axisCount() > kMaxAxes)
        throw ValueError("kinematics '" + kind + "': " + std::to_string(kinematics->axisCount()) +
                         " axes, expected 1 to " + std::to_string(kMaxAxes));
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    for (const auto& k : r.list)
        if (k->kind() == kind) throw ValueError("kinematics '" + kind + "' is already known");
    r.list.push_back(std::move(kinematics));
}

DirectionPair forwardKinematics(const InstrumentSpec& spec, const AxisPositions& axes) {
    ANICOAT_CHECK(spec.kinematics && axes.size() == spec.axisCount(),
                  "axis positions do not match the instrument's axes");
    return spec.kinematics->forward(axes);
}

std::optional<AxisPositions> inverseKinematics(const InstrumentSpec& spec, const DirectionPair& dirs,
                                               std::string* why) {
    ANICOAT_CHECK(spec.kinematics != nullptr, "instrument without kinematics");
    std::optional<AxisPositions> ax = spec.kinematics->inverse(dirs, spec.axes, why);
    if (!ax) return std::nullopt;
    ANICOAT_CHECK(ax->size() == spec.axisCount(), "inverse kinematics returned the wrong number of axes");
    for (std::size_t i = 0; i < ax->size(); ++i) {
        double& v = (*ax)[i];
        const AxisSpec& a = spec.axes[i];
        // 1e-9 rad of slack: grid values converted from degrees land exactly on a limit.
        if (v < a.min - 1e-9 || v > a.max + 1e-9) {
            if (why) *why = a.name + " " + deg(v) + " is outside [" + deg(a.min) + ", " + deg(a.max) + "]";
            return std::nullopt;
        }
        v = std::clamp(v, a.min, a.max);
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
    g.dirs = forwardKinematics(spec, g.axes);
    g.actual = actualAngles(g.dirs, nominal);
    return g;
}

}  // namespace anicoat::device
