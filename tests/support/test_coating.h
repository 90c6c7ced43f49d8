// A small analytic coating for the renderer tests: a specular lobe elongated along φh, a diffuse
// floor and a per-pixel sparkle pattern, with its full set, characteristic slice and anisotropic
// slice all computed from the same formula.
#pragma once

#include <cmath>
#include <cstdint>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/dataset/coating.h"

namespace anicoat::test {

// Coarse grid so that the tests stay fast: θh 0–85° step 5°, θd 0–60° step 15°, φh step 45°.
inline AngularGrid smallGrid() { return AngularGrid::uniformDeg(18, 5.0, 5, 15.0, 8, 45.0, 90.0); }

// BRDF of the analytic coating (1/sr). anisotropy = 0 makes it independent of φh.
inline double analyticBrdf(double theta_h, double theta_d, double phi_h, double anisotropy) {
    const double sigma = degToRad(12.0) * (1.0 + 0.6 * anisotropy * std::cos(2.0 * (phi_h - degToRad(30.0))));
    return 0.08 + 6.0 * std::exp(-theta_h * theta_h / (2.0 * sigma * sigma)) * (1.0 - 0.3 * std::sin(theta_d));
}

// Deterministic sparkle in [0.25, 1.75] per pixel and image.
inline float sparkle(int x, int y, std::uint32_t image) {
    std::uint32_t h = static_cast<std::uint32_t>(x) * 73856093u ^ static_cast<std::uint32_t>(y) * 19349663u ^
                      (image + 1u) * 83492791u;
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    h ^= h >> 15;
    return 0.25f + 1.5f * static_cast<float>(h & 0xffffu) / 65535.0f;
}

inline Image analyticTile(int size, double brdf, std::uint32_t pattern) {
    Image img(size, size, 3);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const float s = sparkle(x, y, pattern);
            img.at(x, y, 0) = static_cast<float>(brdf * s * 1.00);
            img.at(x, y, 1) = static_cast<float>(brdf * s * 0.85);
            img.at(x, y, 2) = static_cast<float>(brdf * s * 0.60);
        }
    return img;
}

// The characteristic slice is taken at φh index `phiStar`; sparkle patterns depend on (θh, θd)
// only, as in a real coating where the same flakes light up along φh.
inline Coating analyticCoating(int tileSize = 32, double anisotropy = 1.0, std::size_t phiStar = 2,
                               const AngularGrid& grid = smallGrid()) {
    Coating c;
    c.name = "analytic";
    c.grid = grid;
    c.tileWidthPx = c.tileHeightPx = tileSize;
    c.pixelPitchUm = 42.0;
    const AngularGrid& g = c.grid;
    FullSet full;
    full.images.resize(g.nTheta_h() * g.nTheta_d() * g.nPhi_h());
    CharacteristicSlice ch;
    ch.phi_h = g.phi_h[phiStar];
    ch.images.resize(g.nTheta_h() * g.nTheta_d());
    AnisotropicSlice an;
    an.values.resize(g.nTheta_h() * g.nPhi_h());
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < g.nTheta_d(); ++id) {
            const auto pattern = static_cast<std::uint32_t>(g.charIndex(ih, id));
            for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip) {
                const double b = analyticBrdf(g.theta_h[ih], g.theta_d[id], g.phi_h[ip], anisotropy);
                full.images[g.fullIndex(ih, id, ip)] = analyticTile(tileSize, b, pattern);
                if (ip == phiStar) ch.images[g.charIndex(ih, id)] = analyticTile(tileSize, b, pattern);
                if (id == 0) an.values[g.anisoIndex(ih, ip)] = b;
            }
        }
    c.full = std::move(full);
    c.characteristic = std::move(ch);
    c.anisotropic = std::move(an);
    return c;
}

}  // namespace anicoat::test
