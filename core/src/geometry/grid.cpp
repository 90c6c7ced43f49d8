#include "anicoat/core/geometry/grid.h"

#include <cmath>
#include <string>
#include <utility>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"

namespace anicoat {

AngularGrid AngularGrid::uniformDeg(std::size_t nTheta_h, double stepTheta_hDeg, std::size_t nTheta_d,
                                    double stepTheta_dDeg, std::size_t nPhi_h, double stepPhi_hDeg, double phi_dDeg) {
    const std::pair<const char*, std::size_t> counts[] = {
        {"theta_h", nTheta_h}, {"theta_d", nTheta_d}, {"phi_h", nPhi_h}};
    for (const auto& [name, n] : counts)
        if (n > kMaxAxisSamples)
            throw ValueError(std::string("grid axis ") + name + ": " + std::to_string(n) + " samples, at most " +
                             std::to_string(kMaxAxisSamples));
    AngularGrid g;
    for (std::size_t i = 0; i < nTheta_h; ++i) g.theta_h.push_back(degToRad(stepTheta_hDeg * double(i)));
    for (std::size_t i = 0; i < nTheta_d; ++i) g.theta_d.push_back(degToRad(stepTheta_dDeg * double(i)));
    for (std::size_t i = 0; i < nPhi_h; ++i) g.phi_h.push_back(degToRad(stepPhi_hDeg * double(i)));
    g.phi_d = degToRad(phi_dDeg);
    return g;
}

AngularGrid AngularGrid::paperDefault() { return uniformDeg(18, 5.0, 5, 15.0, 24, 15.0, 90.0); }

long AngularGrid::findIndex(const std::vector<double>& axis, double value, double tol) {
    for (std::size_t i = 0; i < axis.size(); ++i)
        if (std::abs(axis[i] - value) <= tol) return static_cast<long>(i);
    return -1;
}

namespace {

void checkAxis(const std::vector<double>& axis, const char* name, double lo, double hiExclusive) {
    if (axis.empty()) throw ValueError(std::string("grid axis ") + name + " is empty");
    if (axis.size() > kMaxAxisSamples)
        throw ValueError(std::string("grid axis ") + name + " has " + std::to_string(axis.size()) +
                         " values, at most " + std::to_string(kMaxAxisSamples));
    for (std::size_t i = 0; i < axis.size(); ++i) {
        const double v = axis[i];
        if (!std::isfinite(v) || v < lo - 1e-12 || v >= hiExclusive)
            throw ValueError(std::string("grid axis ") + name + ": value " + std::to_string(radToDeg(v)) +
                             " deg is outside [" + std::to_string(radToDeg(lo)) + ", " +
                             std::to_string(radToDeg(hiExclusive)) + ") deg");
        if (i > 0 && !(v > axis[i - 1]))
            throw ValueError(std::string("grid axis ") + name + " is not strictly increasing at index " +
                             std::to_string(i));
    }
}

}  // namespace

void AngularGrid::validate() const {
    checkAxis(theta_h, "theta_h", 0.0, kPi / 2.0);
    checkAxis(theta_d, "theta_d", 0.0, kPi / 2.0);
    checkAxis(phi_h, "phi_h", 0.0, 2.0 * kPi);
    const std::size_t cells = theta_h.size() * theta_d.size() * phi_h.size();  // each <= 1024: no overflow
    if (cells > kMaxGridCells)
        throw ValueError("grid of " + std::to_string(theta_h.size()) + " x " + std::to_string(theta_d.size()) + " x " +
                         std::to_string(phi_h.size()) + " = " + std::to_string(cells) + " cells exceeds the limit of " +
                         std::to_string(kMaxGridCells));
    if (!std::isfinite(phi_d) || phi_d < 0.0 || phi_d >= 2.0 * kPi)
        throw ValueError("grid phi_d = " + std::to_string(radToDeg(phi_d)) + " deg is outside [0, 360) deg");
}

}  // namespace anicoat
