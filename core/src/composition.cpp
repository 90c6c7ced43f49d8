#include "anicoat/core/composition.h"

#include <algorithm>
#include <string>

#include "anicoat/core/averaging.h"
#include "anicoat/core/error.h"

namespace anicoat {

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

}  // namespace

std::vector<double> composeBrdf(const AngularGrid& grid, const std::vector<double>& bc, const std::vector<double>& ba,
                                std::size_t phiStarIndex) {
    checkBrdfValues(bc, grid.nTheta_h() * grid.nTheta_d(), "characteristic BRDF B_C");
    checkInputs(grid, ba, phiStarIndex);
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

std::size_t guardedCompositionRows(const AngularGrid& grid, const std::vector<double>& ba, std::size_t phiStarIndex) {
    checkInputs(grid, ba, phiStarIndex);
    const double floor = compositionFloor(ba);
    std::size_t n = 0;
    for (std::size_t ih = 0; ih < grid.nTheta_h(); ++ih)
        if (ba[grid.anisoIndex(ih, phiStarIndex)] < floor) ++n;
    return n;
}

}  // namespace anicoat
