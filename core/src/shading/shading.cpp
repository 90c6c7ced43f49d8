#include "anicoat/core/shading/shading.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/common.hpp>

#include "anicoat/core/shading/alignment_field.h"
#include "anicoat/core/shading/halfdiff_lookup.h"
#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/util/enum_names.h"

namespace anicoat {

namespace {

bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// The nearest IEEE half, saturating at ±65504 (atlasHalf): the values the GL atlas holds, so the
// CPU reference samples exactly what the GPU samples.
float toHalfPrecision(float v) { return toFloat(atlasHalf(v)); }

}  // namespace

void Camera::validate() const {
    if (!finite(eye) || !finite(target) || !finite(up)) throw ValueError("camera: eye, target and up must be finite");
    if (glm::length(eye - target) < 1e-9) throw ValueError("camera: eye and target coincide");
    if (glm::length(glm::cross(glm::normalize(target - eye), up)) < 1e-6)
        throw ValueError("camera: up is parallel to the viewing direction");
    if (!(fovYDeg > 0.5 && fovYDeg < 179.0)) throw ValueError("camera: fov must be in (0.5°, 179°)");
}

void PointLight::validate() const {
    if (!finite(position)) throw ValueError("light: position must be finite");
    if (!(intensity >= 0.0) || !std::isfinite(intensity)) throw ValueError("light: intensity must be >= 0");
}

void ShadingSettings::validate() const {
    camera.validate();
    light.validate();
    if (!std::isfinite(alignmentDeg)) throw ValueError("alignment must be finite");
    if (axis == AnisotropyAxis::WorldDirection && !(glm::length(axisDirection) > 1e-9 && finite(axisDirection)))
        throw ValueError("anisotropy axis direction must be a finite non-zero vector");
    if (!(metresPerUnit > 0.0) || !std::isfinite(metresPerUnit)) throw ValueError("metres per scene unit must be > 0");
    if (!finite(background)) throw ValueError("background must be finite");
    for (const DirectionalLight& l : lights)
        if (!finite(l.direction) || !(glm::length(l.direction) > 1e-9) || !finite(l.irradiance) ||
            l.irradiance.x < 0.0 || l.irradiance.y < 0.0 || l.irradiance.z < 0.0)
            throw ValueError("directional light: direction must be finite non-zero, irradiance finite and >= 0");
    if (!std::isfinite(environmentRotationDeg)) throw ValueError("environment rotation must be finite");
    if (!(environmentIntensity >= 0.0) || !std::isfinite(environmentIntensity))
        throw ValueError("environment intensity must be >= 0");
    coat.validate();
    ground.validate();
    if (backgroundMode != BackgroundMode::Colour && !environment)
        throw ValueError("background env/blur needs an environment");
    if (field) field->validate();
}

namespace {
constexpr auto kToneCurves =
    enumNames<ToneCurve>("tone curve", {{ToneCurve::Clip, "clip"}, {ToneCurve::Aces, "aces"}, {ToneCurve::Agx, "agx"}});
static_assert(kToneCurves.unique());
constexpr auto kBackgroundModes = enumNames<BackgroundMode>(
    "background",
    {{BackgroundMode::Colour, "colour"}, {BackgroundMode::Environment, "env"}, {BackgroundMode::Blurred, "blur"}});
static_assert(kBackgroundModes.unique());
}  // namespace

const char* toneCurveName(ToneCurve c) { return kToneCurves.name(c).data(); }
ToneCurve parseToneCurve(const std::string& name) { return kToneCurves.parse(name); }
const char* backgroundModeName(BackgroundMode m) { return kBackgroundModes.name(m).data(); }
BackgroundMode parseBackgroundMode(const std::string& name) { return kBackgroundModes.parse(name); }

glm::dvec3 applyToneCurve(ToneCurve curve, const glm::dvec3& x) {
    auto clamp01 = [](glm::dvec3 v) { return glm::clamp(v, glm::dvec3(0.0), glm::dvec3(1.0)); };
    if (curve == ToneCurve::Clip) return clamp01(x);
    if (curve == ToneCurve::Aces) {
        const glm::dvec3 v = glm::max(x, glm::dvec3(0.0));
        return clamp01((v * (2.51 * v + 0.03)) / (v * (2.43 * v + 0.59) + 0.14));
    }
    // AgX: inset matrix, log2 encoding over [−12.47, 4.03] EV, the sigmoid polynomial, outset
    // matrix, then the 2.2 display decode (so that the sRGB transfer can follow).
    const glm::dmat3 inset(0.842479062253094, 0.0423282422610123, 0.0423756549057051, 0.0784335999999992,
                           0.878468636469772, 0.0784336, 0.0792237451477643, 0.0791661274605434, 0.879142973793104);
    const glm::dmat3 outset(1.19687900512017, -0.0528968517574562, -0.0529716355144438, -0.0980208811401368,
                            1.15190312990417, -0.0980434501171241, -0.0990297440797205, -0.0989611768448433,
                            1.15107367264116);
    const double minEv = -12.47393, maxEv = 4.026069;
    glm::dvec3 v = inset * glm::max(x, glm::dvec3(1e-10));
    for (int c = 0; c < 3; ++c) {
        double e = (std::clamp(std::log2(std::max(v[c], 1e-10)), minEv, maxEv) - minEv) / (maxEv - minEv);
        const double e2 = e * e, e4 = e2 * e2;
        v[c] = 15.5 * e4 * e2 - 40.14 * e4 * e + 31.96 * e4 - 6.868 * e2 * e + 0.4298 * e2 + 0.1191 * e - 0.00232;
    }
    v = outset * v;
    for (int c = 0; c < 3; ++c) v[c] = std::pow(std::clamp(v[c], 0.0, 1.0), 2.2);
    return v;
}

void ClearCoat::validate() const {
    if (!(ior >= 1.0 && ior <= 3.0)) throw ValueError("clear coat: ior must be in [1, 3]");
    if (!(roughness >= 0.0 && roughness <= 1.0)) throw ValueError("clear coat: roughness must be in [0, 1]");
}

void GroundPlane::validate() const {
    if (!(albedo >= 0.0 && albedo <= 1.0)) throw ValueError("ground: albedo must be in [0, 1]");
    if (!std::isfinite(height) || !finite(centre) || !finite(halfExtent) ||
        !(halfExtent.x > 0.0 && halfExtent.y > 0.0 && halfExtent.z > 0.0))
        throw ValueError("ground: height, centre and positive half extents must be finite");
    if (!(fadeRadius > 0.0) || !std::isfinite(fadeRadius)) throw ValueError("ground: fade radius must be > 0");
}

ShadingFrame shadingFrame(const glm::dvec3& normal, const glm::dvec3& uvTangent, const ShadingSettings& s) {
    const glm::dvec3 n = glm::normalize(normal);
    glm::dvec3 raw = uvTangent;
    if (s.axis == AnisotropyAxis::WorldDirection) {
        const glm::dvec3 d = glm::normalize(s.axisDirection);
        const glm::dvec3 p = d - n * glm::dot(n, d);
        if (glm::length(p) > 1e-4) raw = p;
    }
    glm::dvec3 t = raw - n * glm::dot(n, raw);
    const double len = glm::length(t);
    if (len > 1e-12) {
        t /= len;
    } else {
        const glm::dvec3 a = std::fabs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
        t = glm::normalize(glm::cross(n, a));
    }
    glm::dvec3 b = glm::cross(n, t);
    const double a = degToRad(s.alignmentDeg);
    const double c = std::cos(a), sn = std::sin(a);
    const glm::dvec3 tr = c * t + sn * b;
    return {tr, glm::cross(n, tr), n};
}

LookupAngles lookupAngles(const glm::dvec3& wiLocal, const glm::dvec3& woLocal) {
    LookupAngles la;
    const glm::dvec3 wi = glm::normalize(wiLocal), wo = glm::normalize(woLocal);
    la.cosTheta_i = wi.z;
    la.cosTheta_o = wo.z;
    const glm::dvec3 a = halfDiffAngles(wi, wo);  // halfdiff_lookup.h, the GLSL twin's steps
    la.theta_h = a.x;
    la.phi_h = a.y;
    la.theta_d = a.z;
    return la;
}

UniformAxes uniformAxes(const AngularGrid& grid) {
    grid.validate();
    UniformAxes u;
    auto axis = [](const std::vector<double>& v, const char* name, double& start, double& step, int& count) {
        start = v.front();
        count = static_cast<int>(v.size());
        step = count > 1 ? (v.back() - v.front()) / (count - 1) : 1.0;
        for (int i = 0; i < count; ++i)
            if (std::fabs(v[i] - (start + i * step)) > 1e-6)
                throw ValueError(std::string("the renderer needs a uniform grid; axis ") + name + " is not uniform");
    };
    axis(grid.theta_h, "theta_h", u.theta_h0, u.dTheta_h, u.nTheta_h);
    axis(grid.theta_d, "theta_d", u.theta_d0, u.dTheta_d, u.nTheta_d);
    axis(grid.phi_h, "phi_h", u.phi_h0, u.dPhi_h, u.nPhi_h);
    if (u.nPhi_h > 1 && std::fabs(u.nPhi_h * u.dPhi_h - 2.0 * kPi) > 1e-6)
        throw ValueError("the renderer needs phi_h to cover the full circle (n_phi_h * step = 360°)");
    if (u.nPhi_h == 1) u.dPhi_h = 2.0 * kPi;
    return u;
}

std::array<Corner, 8> lookupCorners(const UniformAxes& a, double theta_h, double theta_d, double phi_h) {
    // halfdiff_lookup.h: the segments the shader's shadeLight uses, in double.
    const glm::dvec3 sh = clampedSegment(theta_h, a.theta_h0, a.dTheta_h, a.nTheta_h);
    const glm::dvec3 sd = clampedSegment(theta_d, a.theta_d0, a.dTheta_d, a.nTheta_d);
    const glm::dvec3 sp = wrappedSegment(phi_h, a.phi_h0, a.dPhi_h, a.nPhi_h);
    std::array<Corner, 8> c{};
    int k = 0;
    for (int ih = 0; ih < 2; ++ih)
        for (int id = 0; id < 2; ++id)
            for (int ip = 0; ip < 2; ++ip) {
                const double w = segmentWeight(sh, ih) * segmentWeight(sd, id) * segmentWeight(sp, ip);
                c[k++] = {segmentIndex(sh, ih), segmentIndex(sd, id), segmentIndex(sp, ip), w};
            }
    return c;
}

void RenderTable::validate(const AngularGrid& grid, std::size_t imageCount) const {
    const std::size_t n = grid.nTheta_h() * grid.nTheta_d() * grid.nPhi_h();
    if (source.size() != n || scale.size() != n)
        throw ValueError("render table has " + std::to_string(source.size()) + " entries, the grid needs " +
                         std::to_string(n));
    for (std::size_t i = 0; i < n; ++i) {
        if (source[i] >= imageCount)
            throw ValueError("render table entry " + std::to_string(i) + " refers to image " +
                             std::to_string(source[i]) + " of " + std::to_string(imageCount));
        if (!(scale[i] >= 0.0f) || !std::isfinite(scale[i]))
            throw ValueError("render table entry " + std::to_string(i) + " has scale " + std::to_string(scale[i]));
    }
    if (!channelGain.empty()) {
        if (channelGain.size() != n)
            throw ValueError("render table has " + std::to_string(channelGain.size()) +
                             " channel gains, the grid needs " + std::to_string(n));
        for (std::size_t i = 0; i < n; ++i)
            for (float g : channelGain[i])
                if (!(g >= 0.0f) || !std::isfinite(g))
                    throw ValueError("render table entry " + std::to_string(i) + " has channel gain " +
                                     std::to_string(g));
    }
}

RenderTable referenceTable(const AngularGrid& grid) {
    RenderTable t;
    t.tiles = TileSource::Full;
    const std::size_t n = grid.nTheta_h() * grid.nTheta_d() * grid.nPhi_h();
    t.source.resize(n);
    for (std::size_t i = 0; i < n; ++i) t.source[i] = static_cast<std::uint32_t>(i);
    t.scale.assign(n, 1.0f);
    return t;
}

RenderTable characteristicScaledTable(const AngularGrid& grid, const std::vector<float>& scale) {
    RenderTable t;
    t.tiles = TileSource::Characteristic;
    const std::size_t n = grid.nTheta_h() * grid.nTheta_d() * grid.nPhi_h();
    ANICOAT_CHECK(scale.size() == n, "characteristicScaledTable: scale size");
    t.source.resize(n);
    for (std::size_t ih = 0; ih < grid.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < grid.nTheta_d(); ++id)
            for (std::size_t ip = 0; ip < grid.nPhi_h(); ++ip)
                t.source[grid.fullIndex(ih, id, ip)] = static_cast<std::uint32_t>(grid.charIndex(ih, id));
    t.scale = scale;
    return t;
}

RenderTable isotropicTable(const AngularGrid& grid) {
    return characteristicScaledTable(grid, std::vector<float>(grid.nTheta_h() * grid.nTheta_d() * grid.nPhi_h(), 1.0f));
}

RenderTable shiftRenderTable(const AngularGrid& grid, const std::vector<std::uint16_t>& sourceTheta_h,
                             const std::vector<float>& scale, const std::vector<std::array<float, 3>>& channelGain) {
    const std::size_t n = grid.nTheta_h() * grid.nTheta_d() * grid.nPhi_h();
    if (sourceTheta_h.size() != n || scale.size() != n || (!channelGain.empty() && channelGain.size() != n))
        throw ValueError("shift table size does not match the grid");
    RenderTable t;
    t.tiles = TileSource::Characteristic;
    t.source.resize(n);
    for (std::size_t ih = 0; ih < grid.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < grid.nTheta_d(); ++id)
            for (std::size_t ip = 0; ip < grid.nPhi_h(); ++ip) {
                const std::size_t iT = grid.fullIndex(ih, id, ip);
                if (sourceTheta_h[iT] >= grid.nTheta_h())
                    throw ValueError("shift table entry " + std::to_string(iT) + " has theta_h source " +
                                     std::to_string(sourceTheta_h[iT]) + " outside the grid");
                t.source[iT] = static_cast<std::uint32_t>(grid.charIndex(sourceTheta_h[iT], id));
            }
    t.scale = scale;
    t.channelGain = channelGain;
    return t;
}

std::size_t AtlasLayout::bytesRgba16f() const {
    std::size_t total = 0;
    for (int l = 0; l < levels(); ++l)
        total += static_cast<std::size_t>(levelWidth(l)) * levelHeight(l) * layers * arrays * 8;
    return total;
}

std::size_t AtlasLayout::bytesRgb16f() const { return bytesRgba16f() / 8 * 6; }

std::vector<Half> atlasLevelToRgbHalf(const std::vector<float>& rgba) {
    std::vector<Half> out(rgba.size() / 4 * 3);
    for (std::size_t i = 0, j = 0; i + 3 < rgba.size(); i += 4, j += 3)
        for (int c = 0; c < 3; ++c) out[j + c] = atlasHalf(rgba[i + c]);
    return out;
}

AtlasLayout makeAtlasLayout(std::size_t tiles, int tileW, int tileH, int maxLayers, int maxTextureSize, int maxArrays) {
    if (tiles == 0 || tileW <= 0 || tileH <= 0) throw ValueError("atlas: no tiles to pack");
    AtlasLayout l;
    l.tiles = tiles;
    l.tileW = tileW;
    l.tileH = tileH;
    const std::size_t perArray = static_cast<std::size_t>(std::max(maxLayers, 0));
    if (tiles <= perArray * static_cast<std::size_t>(std::max(maxArrays, 1)) && tileW <= maxTextureSize &&
        tileH <= maxTextureSize) {
        l.oneTilePerLayer = true;
        l.arrays = static_cast<int>((tiles + perArray - 1) / perArray);
        l.pad = 0;
        l.cellW = l.layerW = tileW;
        l.cellH = l.layerH = tileH;
        l.cols = l.rows = 1;
        l.layers = static_cast<int>((tiles + l.arrays - 1) / l.arrays);
        l.levelCount = static_cast<int>(std::floor(std::log2(static_cast<double>(std::max(tileW, tileH))))) + 1;
        return l;
    }
    constexpr int kAlign = 1 << kAtlasMeanLevel;
    l.cellW = (tileW + 2 * kAtlasPad + kAlign - 1) / kAlign * kAlign;
    l.cellH = (tileH + 2 * kAtlasPad + kAlign - 1) / kAlign * kAlign;
    const std::size_t perLayer = (tiles + maxLayers - 1) / static_cast<std::size_t>(std::max(maxLayers, 1));
    l.cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(perLayer))));
    l.rows = static_cast<int>((perLayer + l.cols - 1) / l.cols);
    l.layerW = l.cols * l.cellW;
    l.layerH = l.rows * l.cellH;
    if (l.layerW > maxTextureSize || l.layerH > maxTextureSize)
        throw ValueError("atlas: " + std::to_string(tiles) + " tiles of " + std::to_string(tileW) + "x" +
                         std::to_string(tileH) + " do not fit " + std::to_string(maxLayers) + " layers of " +
                         std::to_string(maxTextureSize) + " texels");
    l.layers = static_cast<int>((tiles + l.tilesPerLayer() - 1) / l.tilesPerLayer());
    return l;
}

int atlasArrays(TileSource source, const AngularGrid& grid) {
    return source == TileSource::Full && grid.nPhi_h() % 2 == 0 ? 2 : 1;
}

bool alternatesAlongPhi(const RenderTable& table, const AngularGrid& grid) {
    const std::size_t np = grid.nPhi_h();
    for (std::size_t ih = 0; ih < grid.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < grid.nTheta_d(); ++id)
            for (std::size_t ip = 0; ip < np; ++ip) {
                const std::uint32_t a = table.source[grid.fullIndex(ih, id, ip)];
                const std::uint32_t b = table.source[grid.fullIndex(ih, id, (ip + 1) % np)];
                if (a % 2 == b % 2) return false;
            }
    return true;
}

namespace {

// Area average of an RGBA image onto a smaller size: destination texel x covers source
// [x·n/m, (x+1)·n/m), each source texel weighted by its overlap (separable, rows then columns).
// The destination texels tile the source exactly, so a periodic image stays periodic.
std::vector<float> areaResample(const std::vector<float>& src, int w, int h, int dw, int dh) {
    auto weights = [](int n, int m) {
        // For each destination texel, (source index, weight) pairs summing to 1.
        std::vector<std::vector<std::pair<int, double>>> out(static_cast<std::size_t>(m));
        const double s = static_cast<double>(n) / m;
        for (int x = 0; x < m; ++x) {
            const double a = x * s, b = (x + 1) * s;
            for (int i = static_cast<int>(std::floor(a)); i < b; ++i) {
                const double overlap = std::min<double>(b, i + 1) - std::max<double>(a, i);
                if (overlap > 1e-12) out[static_cast<std::size_t>(x)].push_back({std::min(i, n - 1), overlap / s});
            }
        }
        return out;
    };
    const auto wx = weights(w, dw), wy = weights(h, dh);
    std::vector<double> rows(static_cast<std::size_t>(dw) * h * 4, 0.0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < dw; ++x)
            for (const auto& [i, wt] : wx[static_cast<std::size_t>(x)])
                for (int c = 0; c < 4; ++c)
                    rows[(static_cast<std::size_t>(y) * dw + x) * 4 + c] +=
                        wt * src[(static_cast<std::size_t>(y) * w + i) * 4 + c];
    std::vector<float> out(static_cast<std::size_t>(dw) * dh * 4, 0.0f);
    for (int y = 0; y < dh; ++y)
        for (const auto& [j, wt] : wy[static_cast<std::size_t>(y)])
            for (int x = 0; x < dw; ++x)
                for (int c = 0; c < 4; ++c)
                    out[(static_cast<std::size_t>(y) * dw + x) * 4 + c] +=
                        static_cast<float>(wt * rows[(static_cast<std::size_t>(j) * dw + x) * 4 + c]);
    return out;
}

// Periodic box averages of a w × h RGBA tile onto dw × dh texels: texel x averages the `box`
// source texels starting at round((x + ½) w / dw − box / 2), wrapped (separable, rows then
// columns, in double).
std::vector<float> periodicBoxLevel(const std::vector<float>& src, int w, int h, int dw, int dh, int box) {
    auto start = [box](int x, int n, int m) { return static_cast<int>(std::lround((x + 0.5) * n / m - 0.5 * box)); };
    std::vector<double> rows(static_cast<std::size_t>(dw) * h * 4, 0.0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < dw; ++x) {
            const int s0 = start(x, w, dw);
            double* dst = &rows[(static_cast<std::size_t>(y) * dw + x) * 4];
            for (int k = 0; k < box; ++k) {
                const int i = ((s0 + k) % w + w) % w;
                for (int c = 0; c < 4; ++c) dst[c] += src[(static_cast<std::size_t>(y) * w + i) * 4 + c];
            }
        }
    std::vector<float> out(static_cast<std::size_t>(dw) * dh * 4, 0.0f);
    const double norm = 1.0 / (static_cast<double>(box) * box);
    for (int y = 0; y < dh; ++y) {
        const int s0 = start(y, h, dh);
        for (int x = 0; x < dw; ++x) {
            double acc[4] = {0.0, 0.0, 0.0, 0.0};
            for (int k = 0; k < box; ++k) {
                const int j = ((s0 + k) % h + h) % h;
                for (int c = 0; c < 4; ++c) acc[c] += rows[(static_cast<std::size_t>(j) * dw + x) * 4 + c];
            }
            for (int c = 0; c < 4; ++c)
                out[(static_cast<std::size_t>(y) * dw + x) * 4 + c] = static_cast<float>(acc[c] * norm);
        }
    }
    return out;
}

AtlasLayer buildSingleTileLayer(const AtlasLayout& layout, const Image& img, bool roundHalf) {
    ANICOAT_CHECK(img.width() == layout.tileW && img.height() == layout.tileH, "atlas: tile size differs");
    AtlasLayer out;
    out.levels.resize(static_cast<std::size_t>(layout.levels()));
    auto& l0 = out.levels[0];
    l0.resize(static_cast<std::size_t>(layout.tileW) * layout.tileH * 4);
    const int ch = img.channels();
    for (int y = 0; y < layout.tileH; ++y)
        for (int x = 0; x < layout.tileW; ++x) {
            float* dst = &l0[(static_cast<std::size_t>(y) * layout.tileW + x) * 4];
            for (int i = 0; i < 3; ++i) dst[i] = img.at(x, y, ch >= 3 ? i : 0);
            dst[3] = 1.0f;
        }
    // Each level from level 0, all rounded at the end to what the GPU stores. A texel of level
    // ℓ must be what a pixel of 2^ℓ texels sees, the box average of 2^ℓ × 2^ℓ texels: the tile
    // sampling (tile_sampling.h) reads its spread from these levels. For a tile whose size is
    // not a power of two, cascaded area averages are not that: at 75 → 37 texels, half of a
    // level's texels are a [¼ ½ ¼] filter of the level above, and the blur compounds (a 150 px
    // tile lost 17 % of the spread at level 2, 25 % at level 3). So a level with at least 8
    // texels a side holds periodic 2^ℓ boxes centred on its texels (a power-of-two tile gets
    // exactly the cascade's boxes); the smaller levels, which only fade to the mean, are the
    // exact area average of level 0, the last one the tile's mean.
    for (int lv = 1; lv < layout.levels(); ++lv) {
        const int w = layout.levelWidth(lv), h = layout.levelHeight(lv);
        out.levels[static_cast<std::size_t>(lv)] = std::min(w, h) >= 8
                                                       ? periodicBoxLevel(l0, layout.tileW, layout.tileH, w, h, 1 << lv)
                                                       : areaResample(l0, layout.tileW, layout.tileH, w, h);
    }
    if (roundHalf)
        for (auto& level : out.levels)
            for (float& v : level) v = toHalfPrecision(v);
    return out;
}

}  // namespace

AtlasLayer buildAtlasLayer(const AtlasLayout& layout, const std::vector<const Image*>& tiles, int layer,
                           bool roundHalf) {
    if (layout.oneTilePerLayer) {
        ANICOAT_CHECK(layer >= 0 && static_cast<std::size_t>(layer) < tiles.size(), "atlas: layer out of range");
        return buildSingleTileLayer(layout, *tiles[static_cast<std::size_t>(layer)], roundHalf);
    }
    AtlasLayer out;
    out.levels.resize(layout.levels());
    auto& l0 = out.levels[0];
    l0.assign(static_cast<std::size_t>(layout.layerW) * layout.layerH * 4, 0.0f);
    for (int c = 0; c < layout.tilesPerLayer(); ++c) {
        const std::size_t k = static_cast<std::size_t>(layer) * layout.tilesPerLayer() + c;
        if (k >= tiles.size()) break;
        const Image& img = *tiles[k];
        ANICOAT_CHECK(img.width() == layout.tileW && img.height() == layout.tileH, "atlas: tile size differs");
        const int ch = img.channels();
        const int x0 = (c % layout.cols) * layout.cellW, y0 = (c / layout.cols) * layout.cellH;
        for (int y = 0; y < layout.cellH; ++y) {
            const int ty = ((y - kAtlasPad) % layout.tileH + layout.tileH) % layout.tileH;
            for (int x = 0; x < layout.cellW; ++x) {
                const int tx = ((x - kAtlasPad) % layout.tileW + layout.tileW) % layout.tileW;
                float* dst = &l0[(static_cast<std::size_t>(y0 + y) * layout.layerW + (x0 + x)) * 4];
                for (int i = 0; i < 3; ++i) {
                    const float v = img.at(tx, ty, ch >= 3 ? i : 0);
                    dst[i] = roundHalf ? toHalfPrecision(v) : v;
                }
                dst[3] = 1.0f;
            }
        }
    }
    for (int lv = 1; lv <= kAtlasMaxLod; ++lv) {
        const int pw = layout.layerW >> (lv - 1), w = layout.layerW >> lv, h = layout.layerH >> lv;
        const auto& prev = out.levels[lv - 1];
        auto& cur = out.levels[lv];
        cur.resize(static_cast<std::size_t>(w) * h * 4);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int i = 0; i < 4; ++i) {
                    auto at = [&](int xx, int yy) { return prev[(static_cast<std::size_t>(yy) * pw + xx) * 4 + i]; };
                    const float v = 0.25f * (at(2 * x, 2 * y) + at(2 * x + 1, 2 * y) + at(2 * x, 2 * y + 1) +
                                             at(2 * x + 1, 2 * y + 1));
                    cur[(static_cast<std::size_t>(y) * w + x) * 4 + i] = roundHalf ? toHalfPrecision(v) : v;
                }
    }
    // The mean level: each cell one constant, its tile's mean.
    {
        const int w = layout.layerW >> kAtlasMeanLevel, h = layout.layerH >> kAtlasMeanLevel;
        const int cw = layout.cellW >> kAtlasMeanLevel, chh = layout.cellH >> kAtlasMeanLevel;
        auto& cur = out.levels[kAtlasMeanLevel];
        cur.assign(static_cast<std::size_t>(w) * h * 4, 0.0f);
        for (int c = 0; c < layout.tilesPerLayer(); ++c) {
            const std::size_t k = static_cast<std::size_t>(layer) * layout.tilesPerLayer() + c;
            if (k >= tiles.size()) break;
            const glm::vec3 m = tileMeans({tiles[k]})[0];
            const int x0 = (c % layout.cols) * cw, y0 = (c / layout.cols) * chh;
            for (int y = 0; y < chh; ++y)
                for (int x = 0; x < cw; ++x) {
                    float* dst = &cur[(static_cast<std::size_t>(y0 + y) * w + (x0 + x)) * 4];
                    for (int i = 0; i < 3; ++i) dst[i] = roundHalf ? toHalfPrecision(m[i]) : m[i];
                    dst[3] = 1.0f;
                }
        }
    }
    return out;
}

std::vector<glm::vec3> tileMeans(const std::vector<const Image*>& tiles) {
    std::vector<glm::vec3> means;
    means.reserve(tiles.size());
    for (const Image* img : tiles) {
        const auto m = img->channelMeans();
        means.emplace_back(m[0], m.size() >= 3 ? m[1] : m[0], m.size() >= 3 ? m[2] : m[0]);
    }
    return means;
}

std::vector<const Image*> tileImages(const Coating& coating, TileSource source) {
    std::vector<const Image*> out;
    if (source == TileSource::Full) {
        if (!coating.full) throw ValueError("coating '" + coating.name + "' has no full reference set");
        for (const auto& i : coating.full->images) out.push_back(&i);
    } else {
        if (!coating.characteristic) throw ValueError("coating '" + coating.name + "' has no characteristic slice");
        for (const auto& i : coating.characteristic->images) out.push_back(&i);
    }
    return out;
}

std::vector<glm::vec3> tableAlbedo(const AngularGrid& grid, const RenderTable& table,
                                   const std::vector<glm::vec3>& means) {
    const UniformAxes axes = uniformAxes(grid);
    // Cosine-weighted stratified directions (Malley's method): albedo = π × the mean BRDF.
    constexpr int kRings = 24, kSectors = 48, kAzimuths = 4;
    std::vector<glm::vec3> out(kAlbedoSamples);
    for (int k = 0; k < kAlbedoSamples; ++k) {
        const double cosO = (k + 0.5) / kAlbedoSamples, sinO = std::sqrt(1.0 - cosO * cosO);
        glm::dvec3 sum(0.0);
        for (int a = 0; a < kAzimuths; ++a) {
            const double phiO = 2.0 * kPi * (a + 0.5) / kAzimuths;
            const glm::dvec3 wo{sinO * std::cos(phiO), sinO * std::sin(phiO), cosO};
            for (int i = 0; i < kRings; ++i)
                for (int j = 0; j < kSectors; ++j) {
                    const double r = std::sqrt((i + 0.5) / kRings), phi = 2.0 * kPi * (j + 0.5) / kSectors;
                    const glm::dvec3 wi{r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0, 1.0 - r * r))};
                    const LookupAngles la = lookupAngles(wi, wo);
                    for (const Corner& c : lookupCorners(axes, la.theta_h, la.theta_d, la.phi_h)) {
                        if (c.weight <= 0.0) continue;
                        const std::size_t iT = grid.fullIndex(c.ih, c.id, c.ip);
                        sum += c.weight * static_cast<double>(table.scale[iT]) * glm::dvec3(means[table.source[iT]]);
                    }
                }
        }
        out[static_cast<std::size_t>(k)] = glm::vec3(sum * (kPi / (kRings * kSectors * kAzimuths)));
    }
    return out;
}

glm::dvec3 albedoAt(const std::vector<glm::vec3>& albedo, double cosTheta_o) {
    if (albedo.empty()) return glm::dvec3(0.0);
    const double x = std::clamp(cosTheta_o * kAlbedoSamples - 0.5, 0.0, kAlbedoSamples - 1.0);
    const int i = std::min(static_cast<int>(x), kAlbedoSamples - 2);
    const double f = x - i;
    return glm::dvec3(albedo[static_cast<std::size_t>(i)]) * (1.0 - f) +
           glm::dvec3(albedo[static_cast<std::size_t>(i + 1)]) * f;
}

}  // namespace anicoat
