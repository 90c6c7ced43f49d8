#include "anicoat/core/shading/tile_sampling.h"

#include <algorithm>
#include <cmath>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/shading/shading.h"

namespace anicoat {

namespace {

// pcg2d of Jarzynski & Olano 2020 (JCGT 9(3)), unsigned 32-bit arithmetic as in GLSL.
void pcg2d(std::uint32_t& x, std::uint32_t& y) {
    x = x * 1664525u + 1013904223u;
    y = y * 1664525u + 1013904223u;
    x += y * 1664525u;
    y += x * 1664525u;
    x ^= x >> 16;
    y ^= y >> 16;
    x += y * 1664525u;
    y += x * 1664525u;
    x ^= x >> 16;
    y ^= y >> 16;
}

double lum(const float* p) { return luminance709(p[0], p[1], p[2]); }

// Trilinear lookup of one tile's periodic box pyramid, as GL_LINEAR_MIPMAP_LINEAR with
// GL_REPEAT (cpu_render.cpp CpuShadingData::bilinear / sampleTile, one tile per layer).
struct Pyramid {
    AtlasLayout layout;
    AtlasLayer layer;

    double bilinearY(int level, double u, double v) const {
        const int w = layout.levelWidth(level), h = layout.levelHeight(level);
        const double x = u * w - 0.5, y = v * h - 0.5;
        const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
        const double fx = x - x0, fy = y - y0;
        const auto& d = layer.levels[static_cast<std::size_t>(level)];
        auto at = [&](int xx, int yy) {
            xx = ((xx % w) + w) % w;
            yy = ((yy % h) + h) % h;
            return lum(&d[(static_cast<std::size_t>(yy) * w + xx) * 4]);
        };
        return (at(x0, y0) * (1 - fx) + at(x0 + 1, y0) * fx) * (1 - fy) + (at(x0, y0 + 1) * (1 - fx) + at(x0 + 1, y0 + 1) * fx) * fy;
    }
    double trilinearY(double u, double v, double lod) const {
        const double l = std::clamp(lod, 0.0, static_cast<double>(layout.levels() - 1));
        const int l0 = static_cast<int>(std::floor(l));
        const double f = l - l0;
        double c = bilinearY(l0, u, v);
        if (f > 0.0 && l0 + 1 < layout.levels()) c = c * (1.0 - f) + bilinearY(l0 + 1, u, v) * f;
        return c;
    }
    // Variance of the texel luminances of one level (the box pixels of 2^level texels).
    double levelVariance(int level) const {
        const auto& d = layer.levels[static_cast<std::size_t>(level)];
        const std::size_t n = d.size() / 4;
        double s = 0.0, s2 = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            const double y = lum(&d[4 * i]);
            s += y;
            s2 += y * y;
        }
        return std::max(0.0, s2 / n - (s / n) * (s / n));
    }
};

}  // namespace

glm::dvec2 stochasticTileOffset(const glm::dvec2& tile) {
    std::uint32_t x = static_cast<std::uint32_t>(static_cast<std::int32_t>(std::floor(tile.x)));
    std::uint32_t y = static_cast<std::uint32_t>(static_cast<std::int32_t>(std::floor(tile.y)));
    pcg2d(x, y);
    // 24 bits: exact in a float, as the shader computes it.
    return {static_cast<double>(x >> 8) / 16777216.0, static_cast<double>(y >> 8) / 16777216.0};
}

double FootprintModel::gainAt(double lod) const {
    if (gain.empty()) return 1.0;
    const double p = std::clamp(lod / kLodStep, 0.0, static_cast<double>(gain.size() - 1));
    const auto i = static_cast<std::size_t>(std::floor(p));
    const double f = p - static_cast<double>(i);
    return i + 1 < gain.size() ? gain[i] * (1.0 - f) + gain[i + 1] * f : gain[i];
}

FootprintModel buildFootprintModel(const std::vector<const Image*>& tiles, double maxSampledLod) {
    FootprintModel m;
    m.gain.assign(FootprintModel::kSteps, 1.0f);
    if (tiles.empty()) return m;
    const int w = tiles[0]->width(), h = tiles[0]->height();
    // The last level at which a tile still has at least 8 × 8 texels (64 box pixels).
    m.reliableLod = std::clamp(std::floor(std::log2(std::min(w, h) / 8.0)), 0.0, std::max(0.0, maxSampledLod));
    const std::size_t count = std::min<std::size_t>(16, tiles.size());
    std::vector<double> sampled(FootprintModel::kSteps, 0.0), target(FootprintModel::kSteps, 0.0);
    for (std::size_t k = 0; k < count; ++k) {
        const Image* tile = tiles[k * tiles.size() / count];
        Pyramid p;
        p.layout = makeAtlasLayout(1, w, h, 1, 1 << 15, 1);
        p.layer = buildAtlasLayer(p.layout, {tile}, 0, true);
        const int top = static_cast<int>(m.reliableLod);
        std::vector<double> levelVar(static_cast<std::size_t>(top) + 1);
        for (int l = 0; l <= top; ++l) levelVar[static_cast<std::size_t>(l)] = p.levelVariance(l);
        std::uint32_t sx = 0x9e3779b9u + static_cast<std::uint32_t>(k), sy = 0x85ebca6bu;
        for (int s = 0; s < FootprintModel::kSteps; ++s) {
            const double lod = s * FootprintModel::kLodStep;
            // Target: the box pixels of the footprint. Between levels the log-variance is
            // interpolated; beyond the reliable level it falls as 1 / (footprint area).
            double t;
            if (lod <= top) {
                const int l0 = static_cast<int>(std::floor(lod));
                const int l1 = std::min(l0 + 1, top);
                const double f = lod - l0, v0 = levelVar[static_cast<std::size_t>(l0)], v1 = levelVar[static_cast<std::size_t>(l1)];
                t = v0 > 0.0 && v1 > 0.0 ? std::exp(std::log(v0) * (1.0 - f) + std::log(v1) * f) : v0 * (1.0 - f) + v1 * f;
            } else {
                t = levelVar[static_cast<std::size_t>(top)] * std::exp2(-2.0 * (lod - top));
            }
            // Sampled: the trilinear lookup at the lod the renderer samples, random positions.
            const double ls = m.sampledLod(lod);
            constexpr int kN = 2048;
            double sum = 0.0, sum2 = 0.0;
            for (int i = 0; i < kN; ++i) {
                pcg2d(sx, sy);
                const double y = p.trilinearY((sx >> 8) / 16777216.0, (sy >> 8) / 16777216.0, ls);
                sum += y;
                sum2 += y * y;
            }
            sampled[static_cast<std::size_t>(s)] += std::max(0.0, sum2 / kN - (sum / kN) * (sum / kN));
            target[static_cast<std::size_t>(s)] += t;
        }
    }
    for (int s = 0; s < FootprintModel::kSteps; ++s) {
        const double a = sampled[static_cast<std::size_t>(s)], b = target[static_cast<std::size_t>(s)];
        m.gain[static_cast<std::size_t>(s)] = a > 0.0 ? static_cast<float>(std::sqrt(b / a)) : 1.0f;
    }
    return m;
}

FootprintModel buildFootprintModel(const Coating& coating, double maxSampledLod) {
    return buildFootprintModel(tileImages(coating, coating.characteristic ? TileSource::Characteristic : TileSource::Full),
                               maxSampledLod);
}

}  // namespace anicoat
