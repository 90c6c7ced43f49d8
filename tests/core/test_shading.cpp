// The shading model shared by the CPU reference and the GLSL renderer (shading.h).
#include <random>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/geometry/halfdiff.h"
#include "anicoat/core/shading/shading.h"

using namespace anicoat;

TEST_CASE("lookupAngles agrees with the Rusinkiewicz half/difference angles", "[shading]") {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < 2000; ++i) {
        auto dir = [&] {
            const double z = 0.05 + 0.95 * u(rng), phi = 2 * kPi * u(rng), r = std::sqrt(1 - z * z);
            return glm::dvec3(r * std::cos(phi), r * std::sin(phi), z);
        };
        const glm::dvec3 wi = dir(), wo = dir();
        const HalfDiff hd = toHalfDiff(wi, wo);
        const LookupAngles la = lookupAngles(wi, wo);
        REQUIRE(la.theta_h == Approx(hd.theta_h).margin(1e-9));
        REQUIRE(la.theta_d == Approx(hd.theta_d).margin(1e-7));
        if (hd.theta_h > 1e-6) REQUIRE(std::fabs(azimuthDifference(la.phi_h, hd.phi_h)) < 1e-9);
        REQUIRE(la.cosTheta_i == Approx(wi.z));
    }
}

TEST_CASE("lookupCorners interpolates, clamps theta and wraps phi_h", "[shading]") {
    const UniformAxes a = uniformAxes(AngularGrid::paperDefault());
    CHECK(a.nTheta_h == 18);
    CHECK(a.dPhi_h == Approx(degToRad(15.0)));
    auto sumWeights = [](const std::array<Corner, 8>& c) {
        double s = 0;
        for (const auto& k : c) s += k.weight;
        return s;
    };
    // Exactly on a node: all weight on (ih 3, id 2, ip 5).
    auto c = lookupCorners(a, degToRad(15.0), degToRad(30.0), degToRad(75.0));
    CHECK(sumWeights(c) == Approx(1.0));
    double w = 0;
    for (const auto& k : c)
        if (k.ih == 3 && k.id == 2 && k.ip == 5) w += k.weight;
    CHECK(w == Approx(1.0));
    // Between 345° and 360° the lookup blends the last and the first azimuth.
    c = lookupCorners(a, degToRad(10.0), 0.0, degToRad(355.0));
    double w23 = 0, w0 = 0;
    for (const auto& k : c) (k.ip == 23 ? w23 : (k.ip == 0 ? w0 : w)) += k.weight;
    CHECK(w23 == Approx(1.0 / 3.0));
    CHECK(w0 == Approx(2.0 / 3.0));
    // θh beyond 85° and θd beyond 60° take the edge values.
    c = lookupCorners(a, degToRad(89.0), degToRad(80.0), 0.0);
    for (const auto& k : c)
        if (k.weight > 0) {
            CHECK(k.ih == 17);
            CHECK(k.id == 4);
        }
    CHECK(sumWeights(c) == Approx(1.0));
}

TEST_CASE("uniformAxes refuses grids the shader cannot index", "[shading]") {
    AngularGrid g = AngularGrid::paperDefault();
    g.theta_h[3] += degToRad(1.0);
    CHECK_THROWS_AS(uniformAxes(g), ValueError);
    AngularGrid half = AngularGrid::uniformDeg(18, 5, 5, 15, 12, 15, 90);  // φh only up to 165°
    CHECK_THROWS_WITH(uniformAxes(half), Catch::Contains("full circle"));
}

TEST_CASE("shadingFrame is orthonormal, follows the alignment and the world axis", "[shading]") {
    ShadingSettings s;
    const glm::dvec3 n = glm::normalize(glm::dvec3(0.3, 0.9, 0.2)), t0{1.0, 0.0, 0.0};
    for (double deg : {0.0, 37.0, 90.0, 360.0, -725.0}) {
        s.alignmentDeg = deg;
        const ShadingFrame f = shadingFrame(n, t0, s);
        CHECK(glm::length(f.t) == Approx(1.0));
        CHECK(glm::dot(f.t, f.n) == Approx(0.0).margin(1e-12));
        CHECK(glm::dot(f.b, glm::cross(f.n, f.t)) == Approx(1.0));
    }
    s.alignmentDeg = 0.0;
    const ShadingFrame a = shadingFrame(n, t0, s);
    s.alignmentDeg = 360.0;
    const ShadingFrame b = shadingFrame(n, t0, s);
    CHECK(glm::length(a.t - b.t) < 1e-12);
    s.alignmentDeg = 90.0;
    const ShadingFrame c = shadingFrame(n, t0, s);
    CHECK(glm::length(c.t - a.b) < 1e-12);  // +90°: the tangent turns onto the bitangent
    // World direction: projected onto the tangent plane; parallel to n falls back to the uv tangent.
    s.alignmentDeg = 0.0;
    s.axis = AnisotropyAxis::WorldDirection;
    s.axisDirection = {0.0, 0.0, 1.0};
    const ShadingFrame d = shadingFrame({0, 1, 0}, t0, s);
    CHECK(glm::length(d.t - glm::dvec3(0, 0, 1)) < 1e-12);
    const ShadingFrame e = shadingFrame({0, 0, 1}, t0, s);
    CHECK(glm::length(e.t - glm::dvec3(1, 0, 0)) < 1e-12);
}

TEST_CASE("Render tables of the table-driven modes", "[shading]") {
    const AngularGrid g = AngularGrid::paperDefault();
    const RenderTable ref = referenceTable(g), iso = isotropicTable(g);
    CHECK(ref.tiles == TileSource::Full);
    CHECK(ref.source[g.fullIndex(4, 2, 7)] == g.fullIndex(4, 2, 7));
    CHECK(iso.source[g.fullIndex(4, 2, 7)] == g.charIndex(4, 2));
    CHECK(iso.scale[100] == 1.0f);
    CHECK_NOTHROW(iso.validate(g, 90));
    CHECK_THROWS_AS(iso.validate(g, 89), ValueError);
    std::vector<std::uint16_t> src(g.nTheta_h() * g.nTheta_d() * g.nPhi_h(), 2);
    std::vector<float> scale(src.size(), 0.5f);
    const RenderTable sh = shiftRenderTable(g, src, scale);
    CHECK(sh.source[g.fullIndex(9, 3, 11)] == g.charIndex(2, 3));
    src[5] = 18;
    CHECK_THROWS_AS(shiftRenderTable(g, src, scale), ValueError);
    CHECK(parseRenderMode("weight") == RenderMode::Weighting);
    CHECK_THROWS_WITH(parseRenderMode("bogus"), Catch::Contains("reference, shift, iso"));
}

TEST_CASE("The atlas packs a full paper set into 2048 layers with wrapped padding", "[shading]") {
    const AtlasLayout l = makeAtlasLayout(2160, 150, 150, 2048, 16384);
    CHECK(l.layers <= 2048);
    CHECK(static_cast<std::size_t>(l.layers) * l.tilesPerLayer() >= 2160);
    CHECK(l.cellW % (1 << kAtlasMeanLevel) == 0);
    CHECK(l.cellW >= 150 + 2 * kAtlasPad);
    CHECK_THROWS_AS(makeAtlasLayout(2160, 150, 150, 8, 512), ValueError);

    // Tiles 5×3 with distinct values: every padded texel is the wrapped tile texel.
    std::vector<Image> imgs(3, Image(5, 3, 3));
    for (int k = 0; k < 3; ++k)
        for (int y = 0; y < 3; ++y)
            for (int x = 0; x < 5; ++x)
                for (int c = 0; c < 3; ++c) imgs[k].at(x, y, c) = static_cast<float>(100 * k + 10 * y + x);
    std::vector<const Image*> ptrs{&imgs[0], &imgs[1], &imgs[2]};
    const AtlasLayout s = makeAtlasLayout(3, 5, 3, 2, 4096);
    CHECK(s.layers == 2);
    const AtlasLayer layer = buildAtlasLayer(s, ptrs, 0, false);
    for (int cell = 0; cell < s.tilesPerLayer(); ++cell) {
        const int x0 = (cell % s.cols) * s.cellW, y0 = (cell / s.cols) * s.cellH;
        for (int y = 0; y < s.cellH; ++y)
            for (int x = 0; x < s.cellW; ++x) {
                const int tx = ((x - kAtlasPad) % 5 + 5) % 5, ty = ((y - kAtlasPad) % 3 + 3) % 3;
                const float v = layer.levels[0][((y0 + y) * s.layerW + x0 + x) * 4];
                REQUIRE(v == static_cast<float>(100 * cell + 10 * ty + tx));
            }
    }
    // Level 1 is the 2×2 box average of level 0.
    const auto& l0 = layer.levels[0];
    const auto& l1 = layer.levels[1];
    CHECK(l1[0] == Approx(0.25 * (l0[0] + l0[4] + l0[s.layerW * 4] + l0[s.layerW * 4 + 4])));
    // The mean level: every texel of a cell is its tile's mean (tile k: 100 k + 10 + 2), so
    // trilinear filtering towards it fades the image to the mean.
    const auto& lm = layer.levels[kAtlasMeanLevel];
    const int wm = s.layerW >> kAtlasMeanLevel, cw = s.cellW >> kAtlasMeanLevel, chm = s.cellH >> kAtlasMeanLevel;
    REQUIRE(lm.size() == static_cast<std::size_t>(wm) * (s.layerH >> kAtlasMeanLevel) * 4);
    for (int cell = 0; cell < s.tilesPerLayer(); ++cell)
        for (int y = 0; y < chm; ++y)
            for (int x = 0; x < cw; ++x) {
                const int px = (cell % s.cols) * cw + x, py = (cell / s.cols) * chm + y;
                REQUIRE(lm[(static_cast<std::size_t>(py) * wm + px) * 4] == Approx(100.0 * cell + 12.0));
            }
    // The sampled level follows the footprint up to the image levels, then fades over the span.
    const double span = atlasFadeSpan(150, 150);
    CHECK(span == Approx(std::log2(150.0) - kAtlasMaxLod));
    CHECK(atlasLevel(-1.0, span) == 0.0);
    CHECK(atlasLevel(2.5, span) == 2.5);
    CHECK(atlasLevel(kAtlasMaxLod + 0.5 * span, span) == Approx(kAtlasMaxLod + 0.5));
    CHECK(atlasLevel(20.0, span) == kAtlasMeanLevel);
    CHECK(atlasFadeSpan(8, 8) == 1.0);
}

TEST_CASE("Mip levels of a non-power-of-two tile are box pixels of 2^L texels", "[shading]") {
    // White noise on a 150 px tile: a box of 2^L × 2^L independent texels has 1/4^L of the
    // texel variance, which is what the tile sampling reads a level's spread as (tile_sampling.h).
    // Cascaded area averages (75 → 37 → 18) blurred it away: 0.67× that at level 2, 0.53× at 3.
    constexpr int kTile = 150;
    Image img(kTile, kTile, 3);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (float& v : img.values()) v = u(rng);
    const AtlasLayout layout = makeAtlasLayout(1, kTile, kTile, 1, 1 << 15, 1);
    REQUIRE(layout.oneTilePerLayer);
    const AtlasLayer layer = buildAtlasLayer(layout, {&img}, 0, false);
    auto moments = [&](int level) {
        const auto& d = layer.levels[static_cast<std::size_t>(level)];
        double s = 0.0, s2 = 0.0;
        const std::size_t n = d.size() / 4;
        for (std::size_t i = 0; i < n; ++i) {
            s += d[4 * i];
            s2 += double(d[4 * i]) * d[4 * i];
        }
        return std::pair<double, double>(s / n, s2 / n - (s / n) * (s / n));
    };
    const auto [mean0, var0] = moments(0);
    for (int level = 1; level <= 4; ++level) {
        const auto [mean, var] = moments(level);
        const double n = double(layout.levelWidth(level)) * layout.levelHeight(level);
        const double expected = var0 / std::pow(4.0, level);
        INFO("level " << level << " (" << layout.levelWidth(level) << " texels a side): variance " << var << ", 4^-L × "
                      << "level 0 " << expected);
        // The variance of n box means, each of 4^L values: relative standard error √(2 / n)
        // (normal means); three of them, at least 5 % (level 1: n = 5625).
        CHECK(std::fabs(var / expected - 1.0) < std::max(0.05, 3.0 * std::sqrt(2.0 / n)));
        CHECK(std::fabs(mean - mean0) < 3.0 * std::sqrt(expected / n) + 1e-6);
    }
    // The last level is the tile's mean exactly (float sums).
    CHECK(std::fabs(layer.levels.back()[0] - mean0) < 1e-5);
}
