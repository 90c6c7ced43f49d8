#include "anicoat/device/sim_coating.h"

#include <cmath>
#include <memory>
#include <random>

#include <glm/geometric.hpp>

#include "anicoat/core/angles.h"
#include "anicoat/core/error.h"
#include "anicoat/core/halfdiff.h"

namespace anicoat::device {

SimpleFlakeCoating::SimpleFlakeCoating(int widthPx, int heightPx, std::uint64_t seed)
    : m_width(widthPx), m_height(heightPx) {
    if (widthPx < 1 || heightPx < 1 || widthPx > 4096 || heightPx > 4096)
        throw ValueError("simulated coating: tile size must be 1..4096 pixels");
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n01(0.0, 1.0);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    m_pixels.resize(static_cast<std::size_t>(widthPx) * heightPx);
    for (Pixel& p : m_pixels) {
        const double v = 0.85 + 0.3 * u01(rng);
        p.albedo = glm::dvec3(0.10, 0.06, 0.03) * v;
        // Flake tilts: 6° spread about x, 14° about y (magnetically aligned pigment).
        const double tx = degToRad(6.0) * n01(rng), ty = degToRad(14.0) * n01(rng);
        p.flakeNormal = glm::normalize(glm::dvec3(std::tan(ty), std::tan(tx), 1.0));
        // One pixel in eight holds a bright flake.
        p.flakeWeight = u01(rng) < 0.125 ? 0.5 + u01(rng) : 0.0;
    }
}

Image SimpleFlakeCoating::render(const glm::dvec3& wiIn, const glm::dvec3& woIn) const {
    const glm::dvec3 wi = glm::normalize(wiIn), wo = glm::normalize(woIn);
    Image img(m_width, m_height, 3, 0.0f);
    const double ci = std::max(wi.z, 1e-4), co = std::max(wo.z, 1e-4);
    const glm::dvec3 h = glm::normalize(wi + wo);
    // Ward 1992, anisotropic Gaussian lobe: αx = 0.12 along x, αy = 0.30 along y, ρs = 0.25.
    const double ax = 0.12, ay = 0.30, rhoS = 0.25;
    const double ward = rhoS / (4.0 * kPi * ax * ay * std::sqrt(ci * co)) *
                        std::exp(-((h.x / ax) * (h.x / ax) + (h.y / ay) * (h.y / ay)) / (h.z * h.z));
    // Flake glint: Gaussian in the angle between H and the flake normal, 3° wide, peak 6 1/sr.
    const double sigma = degToRad(3.0);
    for (int y = 0; y < m_height; ++y)
        for (int x = 0; x < m_width; ++x) {
            const Pixel& p = m_pixels[static_cast<std::size_t>(y) * m_width + x];
            double glint = 0.0;
            if (p.flakeWeight > 0.0) {
                const double a = angleBetween(h, p.flakeNormal);
                glint = 6.0 * p.flakeWeight * std::exp(-0.5 * (a / sigma) * (a / sigma));
            }
            for (int c = 0; c < 3; ++c) {
                const double tint = c == 0 ? 1.0 : (c == 1 ? 0.85 : 0.6);  // gold-ish flakes
                img.at(x, y, c) = static_cast<float>(p.albedo[c] / kPi + ward + glint * tint);
            }
        }
    return img;
}

SceneRenderer makeSimpleFlakeScene(int widthPx, int heightPx, std::uint64_t seed) {
    auto model = std::make_shared<SimpleFlakeCoating>(widthPx, heightPx, seed);
    return [model](const glm::dvec3& wi, const glm::dvec3& wo) { return model->render(wi, wo); };
}

}  // namespace anicoat::device
