#include "anicoat/core/cpu_render.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "anicoat/core/angles.h"
#include "anicoat/core/error.h"
#include "anicoat/core/parallel.h"

namespace anicoat {

CpuShadingData::CpuShadingData(const Coating& coating, const RenderTable& table, int maxLayers, int maxTextureSize)
    : m_axes(uniformAxes(coating.grid)), m_grid(coating.grid), m_table(table), m_tileSizeMm(coating.tileSizeMm()) {
    const auto tiles = tileImages(coating, table.tiles);
    table.validate(coating.grid, tiles.size());
    m_layout = makeAtlasLayout(tiles.size(), coating.tileWidthPx, coating.tileHeightPx, maxLayers, maxTextureSize);
    for (int l = 0; l < m_layout.layers; ++l) m_layers.push_back(buildAtlasLayer(m_layout, tiles, l, true));
    m_means = tileMeans(tiles);
}

glm::dvec3 CpuShadingData::bilinear(int layer, int level, double u, double v) const {
    // GL_LINEAR at one level: texel centres at (i + 0.5) / size (OpenGL 4.5, Sec. 8.14.2).
    const int w = m_layout.layerW >> level, h = m_layout.layerH >> level;
    const double x = u * w - 0.5, y = v * h - 0.5;
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    const double fx = x - x0, fy = y - y0;
    const auto& data = m_layers[layer].levels[level];
    auto at = [&](int xx, int yy) {
        xx = std::clamp(xx, 0, w - 1);
        yy = std::clamp(yy, 0, h - 1);
        const float* p = &data[(static_cast<std::size_t>(yy) * w + xx) * 4];
        return glm::dvec3(p[0], p[1], p[2]);
    };
    return (at(x0, y0) * (1 - fx) + at(x0 + 1, y0) * fx) * (1 - fy) +
           (at(x0, y0 + 1) * (1 - fx) + at(x0 + 1, y0 + 1) * fx) * fy;
}

glm::dvec3 CpuShadingData::sampleTile(std::uint32_t image, const glm::dvec2& tile, double lod) const {
    const int perLayer = m_layout.tilesPerLayer();
    const int layer = static_cast<int>(image) / perLayer, cell = static_cast<int>(image) % perLayer;
    const double fx = tile.x - std::floor(tile.x), fy = tile.y - std::floor(tile.y);
    const double u = ((cell % m_layout.cols) * m_layout.cellW + kAtlasPad + fx * m_layout.tileW) / m_layout.layerW;
    const double v = ((cell / m_layout.cols) * m_layout.cellH + kAtlasPad + fy * m_layout.tileH) / m_layout.layerH;
    const double l = std::clamp(lod, 0.0, static_cast<double>(kAtlasMaxLod));
    const int l0 = static_cast<int>(std::floor(l));
    const double f = l - l0;
    glm::dvec3 c = bilinear(layer, l0, u, v);
    if (f > 0.0 && l0 < kAtlasMaxLod) c = c * (1.0 - f) + bilinear(layer, l0 + 1, u, v) * f;
    // Beyond the stored levels, fade to the tile mean as the pixel footprint grows to a whole tile.
    if (lod > kAtlasMaxLod) {
        const double span = std::max(1.0, std::log2(std::max(m_layout.tileW, m_layout.tileH)) - kAtlasMaxLod);
        const double m = std::clamp((lod - kAtlasMaxLod) / span, 0.0, 1.0);
        c = c * (1.0 - m) + glm::dvec3(m_means[image]) * m;
    }
    return c;
}

glm::dvec3 CpuShadingData::brdf(const LookupAngles& a, const glm::dvec2& tile, double texelsPerPixel) const {
    const double lod = mipLevel(texelsPerPixel);
    glm::dvec3 sum(0.0);
    for (const Corner& c : lookupCorners(m_axes, a.theta_h, a.theta_d, a.phi_h)) {
        if (c.weight <= 0.0) continue;
        const std::size_t iT = m_grid.fullIndex(c.ih, c.id, c.ip);
        sum += c.weight * static_cast<double>(m_table.scale[iT]) * sampleTile(m_table.source[iT], tile, lod);
    }
    return sum;
}

glm::dvec3 shadePoint(const CpuShadingData& data, const ShadingSettings& s, const glm::dvec3& position,
                      const glm::dvec3& normal, const glm::dvec3& uvTangent, const glm::dvec2& uvScene,
                      double texelsPerPixel) {
    const ShadingFrame f = shadingFrame(normal, uvTangent, s);
    const glm::dvec3 toLight = s.light.position - position;
    const double r2 = glm::dot(toLight, toLight);
    const glm::dvec3 wi = toLight / std::sqrt(r2);
    const glm::dvec3 wo = glm::normalize(s.camera.eye - position);
    const glm::dvec3 wiL{glm::dot(wi, f.t), glm::dot(wi, f.b), glm::dot(wi, f.n)};
    const glm::dvec3 woL{glm::dot(wo, f.t), glm::dot(wo, f.b), glm::dot(wo, f.n)};
    // Light or viewer below the surface: no reflection.
    if (wiL.z <= 0.0 || woL.z <= 0.0) return glm::dvec3(0.0);
    const LookupAngles a = lookupAngles(wiL, woL);
    const double tileScale = s.metresPerUnit / (data.tileSizeMm() * 1e-3);
    const glm::dvec3 b = data.brdf(a, uvScene * tileScale, texelsPerPixel);
    return b * (a.cosTheta_i * s.light.intensity / r2);
}

Image renderSphereCpu(const CpuShadingData& data, const ShadingSettings& s, int width, int height,
                      std::vector<unsigned char>* coverage) {
    s.validate();
    if (width <= 0 || height <= 0) throw ValueError("render size must be positive");
    Image out(width, height, 3);
    if (coverage) coverage->assign(static_cast<std::size_t>(width) * height, 0);
    const glm::dvec3 fwd = glm::normalize(s.camera.target - s.camera.eye);
    const glm::dvec3 right = glm::normalize(glm::cross(fwd, s.camera.up));
    const glm::dvec3 up = glm::cross(right, fwd);
    const double ty = std::tan(degToRad(s.camera.fovYDeg) * 0.5), tx = ty * width / height;
    auto ray = [&](double px, double py) {
        const double x = (2.0 * px / width - 1.0) * tx, y = (1.0 - 2.0 * py / height) * ty;
        return glm::normalize(fwd + x * right + y * up);
    };
    const glm::dvec3 o = s.camera.eye;
    const double tileScale = s.metresPerUnit / (data.tileSizeMm() * 1e-3);
    parallelFor(static_cast<std::size_t>(height), [&](std::size_t row) {
        const int py = static_cast<int>(row);
        for (int px = 0; px < width; ++px) {
            const glm::dvec3 d = ray(px + 0.5, py + 0.5);
            const double bq = glm::dot(o, d), cq = glm::dot(o, o) - 1.0, disc = bq * bq - cq;
            glm::dvec3 c = s.background;
            if (disc >= 0.0) {
                const double t = -bq - std::sqrt(disc);
                if (t > 0.0) {
                    const glm::dvec3 p = o + t * d, n = glm::normalize(p);
                    // makeUvSphere: n = (sinθ cosφ, cosθ, −sinθ sinφ).
                    const double theta = std::acos(std::clamp(n.y, -1.0, 1.0));
                    double phi = std::atan2(-n.z, n.x);
                    if (phi < 0.0) phi += 2.0 * kPi;
                    const glm::dvec3 tangent{-std::sin(phi), 0.0, -std::cos(phi)};
                    const glm::dvec2 uv{phi, theta};
                    // Ray differentials: the neighbouring pixels' rays meet the tangent plane.
                    auto uvAt = [&](const glm::dvec3& dn) {
                        const double tt = glm::dot(p - o, n) / glm::dot(dn, n);
                        const glm::dvec3 dp = o + tt * dn - p;
                        const double sinT = std::max(std::sin(theta), 1e-6);
                        const glm::dvec3 thetaDir{std::cos(theta) * std::cos(phi), -std::sin(theta),
                                                  -std::cos(theta) * std::sin(phi)};
                        return glm::dvec2(glm::dot(dp, tangent) / sinT, glm::dot(dp, thetaDir));
                    };
                    const glm::dvec2 dx = uvAt(ray(px + 1.5, py + 0.5)) * tileScale;
                    const glm::dvec2 dy = uvAt(ray(px + 0.5, py + 1.5)) * tileScale;
                    const glm::dvec2 texel{data.layout().tileW, data.layout().tileH};
                    const double rho = std::max(glm::length(dx * texel), glm::length(dy * texel));
                    c = shadePoint(data, s, p, n, tangent, uv, rho);
                    if (coverage) (*coverage)[static_cast<std::size_t>(py) * width + px] = 1;
                }
            }
            out.at(px, py, 0) = static_cast<float>(c.x);
            out.at(px, py, 1) = static_cast<float>(c.y);
            out.at(px, py, 2) = static_cast<float>(c.z);
        }
    });
    return out;
}

}  // namespace anicoat
