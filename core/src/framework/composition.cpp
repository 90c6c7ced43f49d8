#include "anicoat/core/framework/composition.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "anicoat/core/framework/averaging.h"
#include "anicoat/core/util/enum_names.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/geometry/halfdiff.h"

namespace anicoat {

void CompositionOptions::validate() const {
    if (!std::isfinite(binderIndex) || binderIndex < 1.0 || binderIndex > 3.0)
        throw ValueError("composition option binderIndex = " + std::to_string(binderIndex) +
                         " must be finite and in [1, 3]");
}

namespace {

constexpr auto kCompositionRules = enumNames<CompositionRule>(
    "composition", {{CompositionRule::Paper, "paper"}, {CompositionRule::Internal, "internal"}});
static_assert(kCompositionRules.unique());

}  // namespace

CompositionRule parseCompositionRule(const std::string& word) { return kCompositionRules.parse(word); }

const char* compositionName(CompositionRule rule) { return kCompositionRules.name(rule).data(); }

namespace {

double compositionFloor(const std::vector<double>& ba) {
    const double maxBa = *std::max_element(ba.begin(), ba.end());
    return std::max(kCompositionAbsoluteFloor, kCompositionRelativeFloor * maxBa);
}

void checkInputs(const AngularGrid& grid, const std::vector<double>& ba, std::size_t phiStarIndex) {
    checkBrdfValues(ba, grid.nTheta_h() * grid.nPhi_h(), "anisotropic slice B_A");
    if (phiStarIndex >= grid.nPhi_h())
        throw ValueError("characteristic azimuth index " + std::to_string(phiStarIndex) + " is outside the " +
                         std::to_string(grid.nPhi_h()) + " phi_h values of the grid");
    if (*std::max_element(ba.begin(), ba.end()) <= 0.0)
        throw ValueError("anisotropic slice B_A is zero everywhere: nothing to compose with");
}

// Elevation of the internal half vector of (θh, θd) at φd: both directions refracted into a
// binder of index n (Snell: the tangential component shrinks by 1/n).
double internalElevation(double thetaH, double thetaD, double phiD, double n) {
    const DirectionPair d = fromHalfDiff({thetaH, 0.0, thetaD, phiD});
    auto refract = [n](const glm::dvec3& w) {
        const double x = w.x / n, y = w.y / n;
        return glm::dvec3(x, y, std::sqrt(std::max(0.0, 1.0 - x * x - y * y)));
    };
    const glm::dvec3 h = refract(d.wi) + refract(d.wo);
    return std::atan2(std::hypot(h.x, h.y), h.z);
}

std::vector<double> composeInternal(const AngularGrid& grid, const std::vector<double>& bc,
                                    const std::vector<double>& ba, std::size_t phiStarIndex,
                                    const CompositionOptions& o) {
    const std::size_t nh = grid.nTheta_h(), nd = grid.nTheta_d(), np = grid.nPhi_h();
    const double guard = compositionFloor(ba);
    // Azimuth-independent floor F₀ (separateFloor): the smallest value of either slice at θd = 0.
    // One constant for every θd, as a Lambert floor is; the lobe is what the ratio scales.
    double f0 = 0.0;
    if (o.separateFloor) {
        f0 = *std::min_element(ba.begin(), ba.end());
        for (std::size_t ih = 0; ih < nh; ++ih) f0 = std::min(f0, bc[grid.charIndex(ih, 0)]);
    }
    std::vector<double> b(nh * nd * np), a(np);
    for (std::size_t ih = 0; ih < nh; ++ih)
        for (std::size_t id = 0; id < nd; ++id) {
            // Row of B_A (fractional) whose internal half vector matches this target's.
            std::size_t j = ih;
            double w = 0.0;
            if (id > 0 || o.binderIndex != 1.0) {
                const double n = o.binderIndex;
                const double ti = internalElevation(grid.theta_h[ih], grid.theta_d[id], grid.phi_d, n);
                const double te = std::asin(std::min(1.0, n * std::sin(ti)));
                if (std::abs(te - grid.theta_h[ih]) > 1e-9) {
                    j = 0;
                    while (j + 1 < nh && grid.theta_h[j + 1] <= te) ++j;
                    if (j + 1 < nh)
                        w = std::clamp((te - grid.theta_h[j]) / (grid.theta_h[j + 1] - grid.theta_h[j]), 0.0, 1.0);
                }
            }
            for (std::size_t ip = 0; ip < np; ++ip) {
                double v = ba[grid.anisoIndex(j, ip)];
                if (w > 0.0) {
                    // Geometric between rows: a lobe falls off exponentially in θh.
                    const double v1 = ba[grid.anisoIndex(j + 1, ip)];
                    v = v > 0.0 && v1 > 0.0 ? std::exp((1.0 - w) * std::log(v) + w * std::log(v1))
                                            : (1.0 - w) * v + w * v1;
                }
                a[ip] = v - f0;
            }
            const double den = std::max(a[phiStarIndex], guard);
            const double c = bc[grid.charIndex(ih, id)], f = f0;
            for (std::size_t ip = 0; ip < np; ++ip)
                b[grid.fullIndex(ih, id, ip)] =
                    ip == phiStarIndex ? c : std::max(0.0, f + (c - f) * (std::max(a[ip], 0.0) / den));
        }
    return b;
}

}  // namespace

std::vector<double> composeBrdf(const AngularGrid& grid, const std::vector<double>& bc, const std::vector<double>& ba,
                                std::size_t phiStarIndex) {
    return composeBrdf(grid, bc, ba, phiStarIndex, CompositionOptions{});
}

std::vector<double> composeBrdf(const AngularGrid& grid, const std::vector<double>& bc, const std::vector<double>& ba,
                                std::size_t phiStarIndex, const CompositionOptions& options) {
    options.validate();
    checkBrdfValues(bc, grid.nTheta_h() * grid.nTheta_d(), "characteristic BRDF B_C");
    checkInputs(grid, ba, phiStarIndex);
    if (options.rule == CompositionRule::Internal) return composeInternal(grid, bc, ba, phiStarIndex, options);
    const double floor = compositionFloor(ba);
    const std::size_t nh = grid.nTheta_h(), nd = grid.nTheta_d(), np = grid.nPhi_h();
    std::vector<double> b(nh * nd * np);
    std::vector<double> ratio(np);
    for (std::size_t ih = 0; ih < nh; ++ih) {
        // Filip et al. 2021, Fig. 11: B = B_C(θh, θd) · B_A(θh, φh) / B_A(θh, φ*).
        const double den = std::max(ba[grid.anisoIndex(ih, phiStarIndex)], floor);
        for (std::size_t ip = 0; ip < np; ++ip) ratio[ip] = ba[grid.anisoIndex(ih, ip)] / den;
        // Exactly 1 at φ* (x / x), so B(θh, θd, φ*) = B_C bit for bit, unless the guard acted.
        for (std::size_t id = 0; id < nd; ++id) {
            const double c = bc[grid.charIndex(ih, id)];
            for (std::size_t ip = 0; ip < np; ++ip) b[grid.fullIndex(ih, id, ip)] = c * ratio[ip];
        }
    }
    return b;
}

std::vector<bool> guardedCompositionRowMask(const AngularGrid& grid, const std::vector<double>& ba,
                                            std::size_t phiStarIndex) {
    checkInputs(grid, ba, phiStarIndex);
    const double floor = compositionFloor(ba);
    std::vector<bool> mask(grid.nTheta_h());
    for (std::size_t ih = 0; ih < grid.nTheta_h(); ++ih) mask[ih] = ba[grid.anisoIndex(ih, phiStarIndex)] < floor;
    return mask;
}

std::size_t guardedCompositionRows(const AngularGrid& grid, const std::vector<double>& ba, std::size_t phiStarIndex) {
    const std::vector<bool> mask = guardedCompositionRowMask(grid, ba, phiStarIndex);
    return std::size_t(std::count(mask.begin(), mask.end(), true));
}

}  // namespace anicoat
