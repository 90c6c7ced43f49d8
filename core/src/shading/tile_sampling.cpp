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

// One tile's periodic box pyramid as luminance, sampled as the renderer samples it: bilinear
// weights sharpened by sharpenedWeight at each level, GL_REPEAT, linear between two levels
// (cpu_render.cpp CpuShadingData::bilinear / sampleTile, one tile per layer).
struct Pyramid {
    std::vector<int> width, height;
    std::vector<std::vector<double>> y;  // per level, row-major

    Pyramid(const AtlasLayout& layout, const AtlasLayer& layer) {
        for (int l = 0; l < layout.levels(); ++l) {
            const int w = layout.levelWidth(l), h = layout.levelHeight(l);
            width.push_back(w);
            height.push_back(h);
            const auto& d = layer.levels[static_cast<std::size_t>(l)];
            std::vector<double> v(static_cast<std::size_t>(w) * h);
            for (std::size_t i = 0; i < v.size(); ++i) v[i] = lum(&d[4 * i]);
            y.push_back(std::move(v));
        }
    }
    int levels() const { return static_cast<int>(y.size()); }

    double bilinearY(int level, double u, double v, double ramp) const {
        const int w = width[static_cast<std::size_t>(level)], h = height[static_cast<std::size_t>(level)];
        const double x = u * w - 0.5, yy = v * h - 0.5;
        const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(yy));
        const double fx = sharpenedWeight(x - x0, ramp), fy = sharpenedWeight(yy - y0, ramp);
        const auto& d = y[static_cast<std::size_t>(level)];
        auto at = [&](int i, int j) {
            i = ((i % w) + w) % w;
            j = ((j % h) + h) % h;
            return d[static_cast<std::size_t>(j) * w + i];
        };
        return (at(x0, y0) * (1 - fx) + at(x0 + 1, y0) * fx) * (1 - fy) +
               (at(x0, y0 + 1) * (1 - fx) + at(x0 + 1, y0 + 1) * fx) * fy;
    }
    // Variance of the texel luminances of one level (the box pixels of 2^level texels).
    double levelVariance(int level) const {
        const auto& d = y[static_cast<std::size_t>(level)];
        double s = 0.0, s2 = 0.0;
        for (double v : d) {
            s += v;
            s2 += v * v;
        }
        const double n = static_cast<double>(d.size());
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

int FootprintModel::level(double lod) const {
    const int l = static_cast<int>(std::floor(std::clamp(lod, 0.0, kLevels - 1.0)));
    return std::min(l, static_cast<int>(reliableLod));
}

FootprintModel::Entry FootprintModel::at(double lod) const {
    if (table.empty()) return {};
    const double l = std::clamp(lod, 0.0, kLevels - 1e-9);
    const int row = static_cast<int>(std::floor(l));
    const double p = (l - row) * (kPerLevel - 1);
    const int k = std::min(static_cast<int>(std::floor(p)), kPerLevel - 2);
    const float f = static_cast<float>(p - k);
    const Entry &a = table[static_cast<std::size_t>(row * kPerLevel + k)],
                &b = table[static_cast<std::size_t>(row * kPerLevel + k + 1)];
    return {a.ramp + (b.ramp - a.ramp) * f, a.gain + (b.gain - a.gain) * f};
}

FootprintModel buildFootprintModel(const std::vector<const Image*>& tiles, double maxSampledLod) {
    FootprintModel m;
    m.table.resize(FootprintModel::kSteps);
    if (tiles.empty()) return m;
    const int w = tiles[0]->width(), h = tiles[0]->height();
    // The last level at which a tile still has at least 8 × 8 texels (64 box pixels).
    m.reliableLod = std::clamp(std::floor(std::log2(std::min(w, h) / 8.0)), 0.0, std::max(0.0, maxSampledLod));
    const int top = static_cast<int>(m.reliableLod);
    const std::size_t count = std::min<std::size_t>(16, tiles.size());
    std::vector<Pyramid> pyramids;
    std::vector<std::vector<double>> levelVar;
    const AtlasLayout layout = makeAtlasLayout(1, w, h, 1, 1 << 15, 1);
    for (std::size_t k = 0; k < count; ++k) {
        const Image* tile = tiles[k * tiles.size() / count];
        pyramids.emplace_back(layout, buildAtlasLayer(layout, {tile}, 0, true));
        std::vector<double> v(static_cast<std::size_t>(top) + 1);
        for (int l = 0; l <= top; ++l) v[static_cast<std::size_t>(l)] = pyramids.back().levelVariance(l);
        levelVar.push_back(std::move(v));
    }
    // The same random positions for every candidate (common random numbers), so that the
    // variance is a monotone function of the ramp for the bisection below.
    constexpr int kN = 2048;
    std::vector<glm::dvec2> positions(static_cast<std::size_t>(kN) * count);
    std::uint32_t sx = 0x9e3779b9u, sy = 0x85ebca6bu;
    for (glm::dvec2& p : positions) {
        pcg2d(sx, sy);
        p = {(sx >> 8) / 16777216.0, (sy >> 8) / 16777216.0};
    }
    // Pooled over the images: Σ variance of the sharpened bilinear lookup at (level, ramp).
    auto sampledVariance = [&](int level, double ramp) {
        double total = 0.0;
        for (std::size_t k = 0; k < count; ++k) {
            double sum = 0.0, sum2 = 0.0;
            for (int i = 0; i < kN; ++i) {
                const glm::dvec2& p = positions[k * kN + static_cast<std::size_t>(i)];
                const double y = pyramids[k].bilinearY(level, p.x, p.y, ramp);
                sum += y;
                sum2 += y * y;
            }
            total += std::max(0.0, sum2 / kN - (sum / kN) * (sum / kN));
        }
        return total;
    };
    // Target: the box pixels of the footprint, pooled. Between levels the log-variance is
    // interpolated; beyond the reliable level it falls as 1 / (footprint area).
    auto target = [&](double lod) {
        double total = 0.0;
        for (const auto& lv : levelVar) {
            if (lod < top) {
                const int l0 = static_cast<int>(std::floor(lod));
                const double f = lod - l0, v0 = lv[static_cast<std::size_t>(l0)],
                             v1 = lv[static_cast<std::size_t>(l0 + 1)];
                total += v0 > 0.0 && v1 > 0.0 ? std::exp(std::log(v0) * (1.0 - f) + std::log(v1) * f)
                                              : v0 * (1.0 - f) + v1 * f;
            } else {
                total += lv[static_cast<std::size_t>(top)] * std::exp2(-2.0 * (lod - top));
            }
        }
        return total;
    };
    constexpr int kBisections = 12;
    // Beyond the reliable level its texels are read, with the same schedule: the ramp widens
    // until bilinear weights, then the blend towards the mean. Bilinear weights average four
    // texels of that level, which takes out part of their skewness as a box of the footprint
    // would (nearest texels scaled towards the mean kept all of it: at 6.7 mm the p99 of
    // aligned-silver's sparse glints stood 4.8 sd above the mean against 2.1 in the simulator).
    const double topBilinear = sampledVariance(top, 1.0);
    for (int row = 0; row < FootprintModel::kLevels; ++row)
        for (int k = 0; k < FootprintModel::kPerLevel; ++k) {
            const double lod = row + double(k) / (FootprintModel::kPerLevel - 1), t = target(lod);
            FootprintModel::Entry& e = m.table[static_cast<std::size_t>(row * FootprintModel::kPerLevel + k)];
            const int level = std::min(row, top);
            const double bilinear = row >= top ? topBilinear : sampledVariance(level, 1.0);
            if (bilinear >= t) {
                // Bilinear weights have spread enough (or too much): blend towards the mean.
                e.ramp = 1.0f;
                e.gain = bilinear > 0.0 ? static_cast<float>(std::sqrt(t / bilinear)) : 1.0f;
            } else {
                // Sharpen until the spread is the footprint's: the variance falls with the
                // ramp; nearest weights (ramp 0) give the level's own, the most there is.
                double lo = 0.0, hi = 1.0;
                for (int it = 0; it < kBisections; ++it) {
                    const double r = 0.5 * (lo + hi);
                    (sampledVariance(level, r) >= t ? lo : hi) = r;
                }
                e.ramp = static_cast<float>(0.5 * (lo + hi));
            }
        }
    return m;
}

FootprintModel buildFootprintModel(const Coating& coating, double maxSampledLod) {
    return buildFootprintModel(
        tileImages(coating, coating.characteristic ? TileSource::Characteristic : TileSource::Full), maxSampledLod);
}

}  // namespace anicoat
