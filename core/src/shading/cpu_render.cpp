#include "anicoat/core/shading/cpu_render.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <variant>

#include <glm/geometric.hpp>

#include "anicoat/core/shading/alignment_field.h"
#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/shading/environment.h"
#include "anicoat/core/shading/light.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/util/parallel.h"
#include "anicoat/core/shading/simple_material.h"
#include "anicoat/core/util/scalar.h"

namespace anicoat {

CpuShadingData::CpuShadingData(const Coating& coating, const RenderTable& table, int maxLayers, int maxTextureSize)
    : m_axes(uniformAxes(coating.grid)), m_grid(coating.grid), m_table(table), m_tileSizeMm(coating.tileSizeMm()) {
    const auto tiles = tileImages(coating, table.tiles);
    table.validate(coating.grid, tiles.size());
    // The renderer's layout for this source (coating_renderer.cpp), so both filter alike.
    m_layout = makeAtlasLayout(tiles.size(), coating.tileWidthPx, coating.tileHeightPx, maxLayers, maxTextureSize,
                               atlasArrays(table.tiles, coating.grid));
    // One tile per layer: entry k is tile k whichever array holds it.
    const int count = m_layout.oneTilePerLayer ? static_cast<int>(tiles.size()) : m_layout.layers;
    for (int l = 0; l < count; ++l) m_layers.push_back(buildAtlasLayer(m_layout, tiles, l, true));
    m_means = tileMeans(tiles);
    m_albedo = tableAlbedo(coating.grid, table, m_means);
    // The padded atlas stores image levels up to kAtlasMaxLod only (coating_renderer.cpp alike).
    m_footprint =
        buildFootprintModel(coating, m_layout.oneTilePerLayer ? m_layout.levels() - 1.0 : double(kAtlasMaxLod));
}

glm::dvec3 CpuShadingData::bilinear(int layer, int level, double u, double v, double ramp) const {
    // GL_LINEAR at one level: texel centres at (i + 0.5) / size (OpenGL 4.5, Sec. 8.14.2); the
    // one-tile-per-layer atlas wraps (GL_REPEAT), padded cells never reach the layer's edge.
    const int w = m_layout.levelWidth(level), h = m_layout.levelHeight(level);
    const double x = u * w - 0.5, y = v * h - 0.5;
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    // The weights sharpened towards the nearer texel (tile_sampling.h sharpenedWeight; ramp 1
    // is GL_LINEAR's own).
    const double fx = sharpenedWeight(x - x0, ramp), fy = sharpenedWeight(y - y0, ramp);
    const auto& data = m_layers[layer].levels[level];
    const bool repeat = m_layout.oneTilePerLayer;
    auto at = [&](int xx, int yy) {
        xx = repeat ? ((xx % w) + w) % w : std::clamp(xx, 0, w - 1);
        yy = repeat ? ((yy % h) + h) % h : std::clamp(yy, 0, h - 1);
        const float* p = &data[(static_cast<std::size_t>(yy) * w + xx) * 4];
        return glm::dvec3(p[0], p[1], p[2]);
    };
    return (at(x0, y0) * (1 - fx) + at(x0 + 1, y0) * fx) * (1 - fy) +
           (at(x0, y0 + 1) * (1 - fx) + at(x0 + 1, y0 + 1) * fx) * fy;
}

glm::dvec3 CpuShadingData::sampleTile(std::uint32_t image, const glm::dvec2& tile, double lod, double ramp) const {
    const double fx = tile.x - std::floor(tile.x), fy = tile.y - std::floor(tile.y);
    if (m_layout.oneTilePerLayer) {
        // The layer is the tile: trilinear over the whole chain, whose last level is the mean.
        const double l = std::clamp(lod, 0.0, static_cast<double>(m_layout.levels() - 1));
        const int l0 = static_cast<int>(std::floor(l));
        const double f = l - l0;
        const int layer = static_cast<int>(image);
        glm::dvec3 c = bilinear(layer, l0, fx, fy, ramp);
        if (f > 0.0 && l0 + 1 < m_layout.levels()) c = c * (1.0 - f) + bilinear(layer, l0 + 1, fx, fy, ramp) * f;
        return c;
    }
    const int perLayer = m_layout.tilesPerLayer();
    const int layer = static_cast<int>(image) / perLayer, cell = static_cast<int>(image) % perLayer;
    const double u = ((cell % m_layout.cols) * m_layout.cellW + m_layout.pad + fx * m_layout.tileW) / m_layout.layerW;
    const double v = ((cell / m_layout.cols) * m_layout.cellH + m_layout.pad + fy * m_layout.tileH) / m_layout.layerH;
    // Trilinear between two stored levels; beyond kAtlasMaxLod the upper one is the mean level,
    // so the image fades to the tile mean as the footprint grows to a whole tile.
    const double l = atlasLevel(lod, atlasFadeSpan(m_layout.tileW, m_layout.tileH));
    const int l0 = std::min(static_cast<int>(std::floor(l)), kAtlasMeanLevel);
    const double f = l - l0;
    glm::dvec3 c = bilinear(layer, l0, u, v, ramp);
    if (f > 0.0 && l0 < kAtlasMeanLevel) c = c * (1.0 - f) + bilinear(layer, l0 + 1, u, v, ramp) * f;
    return c;
}

glm::dvec3 CpuShadingData::brdf(const LookupAngles& a, const glm::dvec2& tile, double texelsPerPixel,
                                bool footprintStatistics) const {
    const double lod = mipLevel(texelsPerPixel);
    // tile_sampling.h: the cell's random offset, the footprint's lod and sharpened weights, and
    // the blend towards the (interpolated) mean by g ≤ 1.
    const glm::dvec2 at = footprintStatistics ? tile + stochasticTileOffset(tile) : tile;
    const FootprintModel::Entry e = footprintStatistics ? m_footprint.at(lod) : FootprintModel::Entry{};
    const double sampled = footprintStatistics ? double(m_footprint.level(lod)) : lod;
    const double ramp = footprintStatistics ? magnifiedRamp(e.ramp, texelsPerPixel) : 1.0;
    glm::dvec3 sum(0.0), mean(0.0);
    for (const Corner& c : lookupCorners(m_axes, a.theta_h, a.theta_d, a.phi_h)) {
        if (c.weight <= 0.0) continue;
        const std::size_t iT = m_grid.fullIndex(c.ih, c.id, c.ip);
        const double w = c.weight * static_cast<double>(m_table.scale[iT]);
        // Colour-true gains per channel (RenderTable::channelGain), as surface_coating.frag.
        const glm::dvec3 wc =
            m_table.channelGain.empty()
                ? glm::dvec3(w)
                : w * glm::dvec3(m_table.channelGain[iT][0], m_table.channelGain[iT][1], m_table.channelGain[iT][2]);
        sum += wc * sampleTile(m_table.source[iT], at, sampled, ramp);
        mean += wc * glm::dvec3(m_means[m_table.source[iT]]);
    }
    if (!footprintStatistics) return sum;
    return mean + double(e.gain) * (sum - mean);
}

namespace {

// One light through the table lookup: BRDF · cosθi, or 0 below the surface.
glm::dvec3 shadeLight(const CpuShadingData& data, const ShadingFrame& f, const glm::dvec3& wi, const glm::dvec3& wo,
                      const glm::dvec2& tile, double texelsPerPixel, bool footprintStatistics, double& cosI) {
    const glm::dvec3 wiL{glm::dot(wi, f.t), glm::dot(wi, f.b), glm::dot(wi, f.n)};
    const glm::dvec3 woL{glm::dot(wo, f.t), glm::dot(wo, f.b), glm::dot(wo, f.n)};
    cosI = wiL.z;
    // Light or viewer below the surface: no reflection.
    if (wiL.z <= 0.0 || woL.z <= 0.0) return glm::dvec3(0.0);
    const LookupAngles a = lookupAngles(wiL, woL);
    return data.brdf(a, tile, texelsPerPixel, footprintStatistics) * a.cosTheta_i;
}

}  // namespace

double ellipsoidShadow(const GroundPlane& g, const glm::dvec3& p, const glm::dvec3& wi) {
    // In the frame where the ellipsoid is the unit sphere: the ray's closest approach D to the
    // centre at distance t along it; D − 1 < 0 is a hit. The penumbra widens with t as behind
    // an area light of angular radius 1 / kGroundShadowSoftness (Quilez's sphere soft shadow).
    const glm::dvec3 o = (p - g.centre) / g.halfExtent;
    const glm::dvec3 d = glm::normalize(wi / g.halfExtent);
    const double b = glm::dot(o, d);
    if (b >= 0.0) return 1.0;  // the ellipsoid lies behind the ray
    const double dist = std::sqrt(std::max(glm::dot(o, o) - b * b, 0.0)) - 1.0;
    return smoothstep(-1.0, 1.0, kGroundShadowSoftness * dist / -b);
}

glm::dvec3 shadePoint(const CpuShadingData& data, const ShadingSettings& s, const glm::dvec3& position,
                      const glm::dvec3& normal, const glm::dvec3& uvTangent, const glm::dvec2& uvScene,
                      double texelsPerPixel) {
    const ShadingFrame f = alignmentFrame(position, normal, uvTangent, uvScene, s);
    const glm::dvec3 wo = glm::normalize(s.camera.eye - position);
    const double tileScale = s.metresPerUnit / (data.tileSizeMm() * 1e-3);
    const glm::dvec2 tile = uvScene * tileScale;
    const double cosO = glm::dot(wo, f.n);
    const bool coat = s.coat.enabled;
    const double fo = coat ? fresnelDielectric(cosO, s.coat.ior) : 0.0;
    auto transmit = [&](double cosI) { return coat ? (1.0 - fresnelDielectric(cosI, s.coat.ior)) * (1.0 - fo) : 1.0; };
    glm::dvec3 sum(0.0), coatTop(0.0);  // beneath the coat; the coat's own reflection
    double cosI = 0.0;
    // light.h: the same list, in the same order, as the GL light texture.
    for (const Light& light : sceneLights(s)) {
        const LightSample l = sampleLight(light, position);
        const glm::dvec3 b = shadeLight(data, f, l.direction, wo, tile, texelsPerPixel, s.footprintStatistics, cosI);
        if (coat && std::holds_alternative<PointLight>(light)) {
            // The coat's own highlight of the point light (the environment's lights are in the
            // prefiltered reflection below).
            const PointLight& pl = std::get<PointLight>(light);
            const glm::dvec3 toLight = pl.position - position;
            const double r2 = glm::dot(toLight, toLight);
            const glm::dvec3 wi = toLight / std::sqrt(r2);
            const glm::dvec3 wiL{glm::dot(wi, f.t), glm::dot(wi, f.b), glm::dot(wi, f.n)};
            const glm::dvec3 woL{glm::dot(wo, f.t), glm::dot(wo, f.b), cosO};
            if (wiL.z > 0.0)
                coatTop += glm::dvec3(coatSpecular(wiL, woL, s.coat.ior, s.coat.roughness) * wiL.z * pl.intensity / r2);
        }
        sum += b * l.irradiance * transmit(cosI);
    }
    if (cosO > 0.0 && s.lightRemainder != ShCoefficients{}) {
        // The environment's smooth rest: its irradiance at n × the albedo at this view angle,
        // through the coat with (1 − F(cosθo)) (1 − F̄), F̄ the coat's mean over the hemisphere.
        const double t = coat ? (1.0 - fo) * (1.0 - fresnelHemisphericalMean(s.coat.ior)) : 1.0;
        sum += albedoAt(data.albedo(), cosO) / kPi * shIrradiance(s.lightRemainder, f.n) * t;
        sum = glm::max(sum, glm::dvec3(0.0));  // the rest may be negative where the lights overshoot
    }
    sum += coatTop;
    if (coat && s.environment && cosO > 0.0) {
        // The mirror direction of the top interface, read from the prefiltered environment.
        const glm::dvec3 r = 2.0 * cosO * f.n - wo;
        const double level = coatEnvironmentLevel(*s.environment, s.coat.roughness);
        sum += fo * s.environmentIntensity *
               s.environment->radiance(envToLocal(r, degToRad(s.environmentRotationDeg)), level);
    }
    return sum;
}

glm::dvec3 shadeSimpleMaterial(const SimpleMaterial& m, const ShadingSettings& s, const glm::dvec3& position,
                               const glm::dvec3& normal) {
    const glm::dvec3 n = glm::normalize(normal), wo = glm::normalize(s.camera.eye - position);
    // The point light: the whole BRDF · cosθi · I / r².
    const glm::dvec3 toLight = s.light.position - position;
    const double r2 = glm::dot(toLight, toLight);
    const glm::dvec3 wi = toLight / std::sqrt(r2);
    glm::dvec3 c = simpleMaterialBrdf(m, n, wi, wo) * (std::max(glm::dot(n, wi), 0.0) * s.light.intensity / r2);
    // The environment's directional lights, as for the coating. Under the environment map they
    // add the diffuse term only: the specular lobe is the prefiltered reflection below, as the
    // clear coat's is (shadePoint), so that a near-mirror (glass, chrome) reflects the whole
    // map and not 16 points of it. Without a map the lights are all there is: the whole BRDF.
    const bool env = static_cast<bool>(s.environment);
    glm::dvec3 diffuse(0.0);
    for (const DirectionalLight& l : s.lights) {
        const glm::dvec3 li = glm::normalize(l.direction);
        diffuse += (env ? simpleMaterialDiffuse(m, n, li, wo) : simpleMaterialBrdf(m, n, li, wo)) * l.irradiance *
                   std::max(glm::dot(n, li), 0.0);
    }
    const double cosO = glm::dot(n, wo);
    if (env && cosO > 0.0) {
        if (s.lightRemainder != ShCoefficients{}) {
            // The smooth rest of the map through the diffuse term (its albedo: the base colour
            // less what the specular lobe takes, 1 − split-sum of a dielectric).
            SimpleMaterial dielectric = m;
            dielectric.metallic = 0.0f;
            const glm::dvec3 albedo = glm::dvec3(m.baseColor) * (1.0 - double(m.metallic)) *
                                      (glm::dvec3(1.0) - simpleMaterialEnvironmentSpecular(dielectric, cosO));
            diffuse = glm::max(diffuse + albedo / kPi * shIrradiance(s.lightRemainder, n), glm::dvec3(0.0));
        }
        // The mirror direction read from the prefiltered map at the lobe's width, weighted by
        // the lobe's directional albedo (split sum).
        const glm::dvec3 r = 2.0 * cosO * n - wo;
        const double level = coatEnvironmentLevel(*s.environment, simpleMaterialAlpha(m));
        c += simpleMaterialEnvironmentSpecular(m, cosO) * s.environmentIntensity *
             s.environment->radiance(envToLocal(r, degToRad(s.environmentRotationDeg)), level);
    }
    return c + diffuse;
}

glm::dvec3 backgroundRadiance(const ShadingSettings& s, const glm::dvec3& origin, const glm::dvec3& dir) {
    glm::dvec3 bg = s.background;
    if (s.backgroundMode != BackgroundMode::Colour && s.environment) {
        const double level = s.backgroundMode == BackgroundMode::Blurred ? kBlurredBackgroundLevel : 0.0;
        bg = s.environmentIntensity *
             s.environment->radiance(envToLocal(dir, degToRad(s.environmentRotationDeg)), level);
    }
    const GroundPlane& g = s.ground;
    if (!g.enabled || !(dir.y < 0.0) || !(origin.y > g.height)) return bg;
    const glm::dvec3 p = origin + dir * ((g.height - origin.y) / dir.y);
    const double radius = glm::length(g.halfExtent);
    const double dist = glm::length(glm::dvec2(p.x - g.centre.x, p.z - g.centre.z));
    const double fade = 1.0 - smoothstep(0.5 * g.fadeRadius * radius, g.fadeRadius * radius, dist);
    if (fade <= 0.0) return bg;
    // Ambient occlusion of the bounding ellipsoid: the unit sphere's analytic occlusion
    // cosθ / l² (Quilez) in the frame where the ellipsoid is that sphere.
    const glm::dvec3 q = (p - g.centre) / g.halfExtent;
    const glm::dvec3 nq = glm::normalize(glm::dvec3(0.0, 1.0, 0.0) * g.halfExtent);
    const double l = glm::length(q);
    const double occ = std::clamp(glm::dot(nq, -q / l) / (l * l), 0.0, 1.0);
    glm::dvec3 e(0.0);
    // Each light casts the ellipsoid's soft shadow (ellipsoidShadow).
    if (s.light.intensity > 0.0) {
        const glm::dvec3 toLight = s.light.position - p;
        const double r2 = glm::dot(toLight, toLight);
        const double r = std::sqrt(r2);
        if (toLight.y > 0.0)
            e += glm::dvec3(s.light.intensity * toLight.y / (r2 * r) * ellipsoidShadow(g, p, toLight / r));
    }
    for (const DirectionalLight& li : s.lights) {
        const glm::dvec3 wi = glm::normalize(li.direction);
        if (wi.y > 0.0) e += li.irradiance * (wi.y * ellipsoidShadow(g, p, wi));
    }
    // Squared: a darker, tighter contact shadow than plain cosine-weighted occlusion.
    const glm::dvec3 ground = e * (g.albedo / kPi) * ((1.0 - occ) * (1.0 - occ));
    return bg * (1.0 - fade) + ground * fade;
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
            glm::dvec3 c = backgroundRadiance(s, o, d);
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

namespace {

// The pinhole camera's frame: x right, y up, z = distance along the view direction.
struct ViewFrame {
    glm::dvec3 fwd, right, up;
    double tx, ty;  // tangents of the half field of view across and up
};

ViewFrame viewFrame(const Camera& camera, int width, int height) {
    ViewFrame v;
    v.fwd = glm::normalize(camera.target - camera.eye);
    v.right = glm::normalize(glm::cross(v.fwd, camera.up));
    v.up = glm::cross(v.right, v.fwd);
    v.ty = std::tan(degToRad(camera.fovYDeg) * 0.5);
    v.tx = v.ty * width / height;
    return v;
}

// A vertex in pixel coordinates (sx, sy) and its distance z along the view direction.
struct Projected {
    double sx, sy, z;
};

std::vector<Projected> projectVertices(const Mesh& mesh, const glm::dvec3& eye, const ViewFrame& v, int width,
                                       int height) {
    std::vector<Projected> pv(mesh.vertexCount());
    for (std::size_t i = 0; i < pv.size(); ++i) {
        const glm::dvec3 d = glm::dvec3(mesh.positions[i]) - eye;
        const double z = glm::dot(d, v.fwd);
        if (!(z > 1e-9)) throw ValueError("renderMeshCpu: the mesh reaches behind the camera");
        const double nx = glm::dot(d, v.right) / (z * v.tx), ny = glm::dot(d, v.up) / (z * v.ty);
        pv[i] = {(nx + 1.0) * 0.5 * width, (1.0 - ny) * 0.5 * height, z};
    }
    return pv;
}

// The nearest triangle (its first index in mesh.indices) covering each pixel centre, -1 where
// none does: a depth-buffered rasterization with perspective-correct depth.
std::vector<std::int64_t> nearestTriangles(const Mesh& mesh, const std::vector<Projected>& pv, int width, int height) {
    const std::size_t n = static_cast<std::size_t>(width) * height;
    std::vector<double> depth(n, std::numeric_limits<double>::infinity());
    std::vector<std::int64_t> tri(n, -1);
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const Projected& a = pv[mesh.indices[t]];
        const Projected& b = pv[mesh.indices[t + 1]];
        const Projected& c = pv[mesh.indices[t + 2]];
        const double area = (b.sx - a.sx) * (c.sy - a.sy) - (b.sy - a.sy) * (c.sx - a.sx);
        if (std::fabs(area) < 1e-14) continue;
        const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.sx, b.sx, c.sx}))));
        const int x1 = std::min(width - 1, static_cast<int>(std::ceil(std::max({a.sx, b.sx, c.sx}))));
        const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.sy, b.sy, c.sy}))));
        const int y1 = std::min(height - 1, static_cast<int>(std::ceil(std::max({a.sy, b.sy, c.sy}))));
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                const double px = x + 0.5, py = y + 0.5;
                const double w0 = ((b.sx - px) * (c.sy - py) - (b.sy - py) * (c.sx - px)) / area;
                const double w1 = ((c.sx - px) * (a.sy - py) - (c.sy - py) * (a.sx - px)) / area;
                const double w2 = 1.0 - w0 - w1;
                if (w0 < 0.0 || w1 < 0.0 || w2 < 0.0) continue;
                const double z = 1.0 / (w0 / a.z + w1 / b.z + w2 / c.z);  // perspective-correct depth
                const std::size_t k = static_cast<std::size_t>(y) * width + x;
                if (z < depth[k]) {
                    depth[k] = z;
                    tri[k] = static_cast<std::int64_t>(t);
                }
            }
    }
    return tri;
}

// Material per triangle (mesh.h MeshPart): the coating or a simple material.
std::vector<int> triangleMaterials(const Mesh& mesh) {
    std::vector<int> triMaterial(mesh.triangleCount(), MeshPart::kCoatingMaterial);
    for (const MeshPart& part : mesh.parts)
        std::fill_n(triMaterial.begin() + part.firstIndex / 3, part.indexCount / 3, part.material);
    return triMaterial;
}

}  // namespace

Image renderMeshCpu(const CpuShadingData& data, const ShadingSettings& settings, const Mesh& mesh, int width,
                    int height, std::vector<unsigned char>* coverage) {
    settings.validate();
    mesh.validate();
    // A body field follows this mesh's length, as in the GL renderer (CoatingRenderer::setMesh).
    ShadingSettings s = settings;
    if (s.field && s.field->kind == FieldKind::Body) {
        auto f = std::make_shared<AlignmentField>(*s.field);
        f->bodyAxis = bodyLengthAxis(meshBounds(mesh).extent());
        s.field = std::move(f);
    }
    if (width <= 0 || height <= 0) throw ValueError("render size must be positive");
    const ViewFrame view = viewFrame(s.camera, width, height);
    const std::vector<Projected> pv = projectVertices(mesh, s.camera.eye, view, width, height);
    const std::vector<std::int64_t> tri = nearestTriangles(mesh, pv, width, height);
    // Perspective-correct barycentrics of triangle t at a pixel centre (also outside it, as a
    // GPU's helper invocations extrapolate a triangle's attributes for derivatives).
    auto bary = [&](std::size_t t, double px, double py) {
        const Projected& a = pv[mesh.indices[t]];
        const Projected& b = pv[mesh.indices[t + 1]];
        const Projected& c = pv[mesh.indices[t + 2]];
        const double area = (b.sx - a.sx) * (c.sy - a.sy) - (b.sy - a.sy) * (c.sx - a.sx);
        const double w0 = ((b.sx - px) * (c.sy - py) - (b.sy - py) * (c.sx - px)) / area;
        const double w1 = ((c.sx - px) * (a.sy - py) - (c.sy - py) * (a.sx - px)) / area;
        const double w2 = 1.0 - w0 - w1;
        glm::dvec3 p{w0 / a.z, w1 / b.z, w2 / c.z};
        return p / (p.x + p.y + p.z);
    };
    auto uvAt = [&](std::size_t t, const glm::dvec3& w) {
        return glm::dvec2(mesh.uvs[mesh.indices[t]]) * w.x + glm::dvec2(mesh.uvs[mesh.indices[t + 1]]) * w.y +
               glm::dvec2(mesh.uvs[mesh.indices[t + 2]]) * w.z;
    };
    const std::vector<int> triMaterial = triangleMaterials(mesh);
    Image out(width, height, 3);
    if (coverage) coverage->assign(static_cast<std::size_t>(width) * height, 0);
    auto pixelRay = [&](double px, double py) {
        const double x = (2.0 * px / width - 1.0) * view.tx, y = (1.0 - 2.0 * py / height) * view.ty;
        return glm::normalize(view.fwd + x * view.right + y * view.up);
    };
    const double tileScale = s.metresPerUnit * mesh.uvScale / (data.tileSizeMm() * 1e-3);
    const glm::dvec2 texel{data.layout().tileW, data.layout().tileH};
    parallelFor(static_cast<std::size_t>(height), [&](std::size_t row) {
        const int y = static_cast<int>(row);
        for (int x = 0; x < width; ++x) {
            const std::size_t k = static_cast<std::size_t>(y) * width + x;
            glm::dvec3 c(0.0);
            if (tri[k] < 0) c = backgroundRadiance(s, s.camera.eye, pixelRay(x + 0.5, y + 0.5));
            if (tri[k] >= 0) {
                const auto t = static_cast<std::size_t>(tri[k]);
                const glm::dvec3 w = bary(t, x + 0.5, y + 0.5);
                const auto i0 = mesh.indices[t], i1 = mesh.indices[t + 1], i2 = mesh.indices[t + 2];
                const glm::dvec3 p = glm::dvec3(mesh.positions[i0]) * w.x + glm::dvec3(mesh.positions[i1]) * w.y +
                                     glm::dvec3(mesh.positions[i2]) * w.z;
                const glm::dvec3 nn = glm::dvec3(mesh.normals[i0]) * w.x + glm::dvec3(mesh.normals[i1]) * w.y +
                                      glm::dvec3(mesh.normals[i2]) * w.z;
                const glm::dvec3 tt = glm::dvec3(glm::vec3(mesh.tangents[i0])) * w.x +
                                      glm::dvec3(glm::vec3(mesh.tangents[i1])) * w.y +
                                      glm::dvec3(glm::vec3(mesh.tangents[i2])) * w.z;
                const int material = triMaterial[t / 3];
                if (material != MeshPart::kCoatingMaterial) {
                    c = shadeSimpleMaterial(mesh.materials[static_cast<std::size_t>(material)], s, p, nn);
                    if (coverage) (*coverage)[k] = 1;
                    out.at(x, y, 0) = static_cast<float>(c.x);
                    out.at(x, y, 1) = static_cast<float>(c.y);
                    out.at(x, y, 2) = static_cast<float>(c.z);
                    continue;
                }
                const glm::dvec2 uv = uvAt(t, w);
                const glm::dvec2 dx = (uvAt(t, bary(t, x + 1.5, y + 0.5)) - uv) * tileScale * texel;
                const glm::dvec2 dy = (uvAt(t, bary(t, x + 0.5, y + 1.5)) - uv) * tileScale * texel;
                c = shadePoint(data, s, p, nn, tt, uv * mesh.uvScale, std::max(glm::length(dx), glm::length(dy)));
                if (coverage) (*coverage)[k] = 1;
            }
            out.at(x, y, 0) = static_cast<float>(c.x);
            out.at(x, y, 1) = static_cast<float>(c.y);
            out.at(x, y, 2) = static_cast<float>(c.z);
        }
    });
    return out;
}

}  // namespace anicoat
