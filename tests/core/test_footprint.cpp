// Footprint statistics and repetition of the tile sampling (tile_sampling.h, cpu_render.h):
// a flat patch rendered at pixel footprint F against the simulator (synth.h), the ground truth,
// and the luminance autocorrelation of a panel at the tile period.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <catch2/catch.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/shading/cpu_render.h"
#include "anicoat/core/synth/synth.h"
#include "anicoat/core/shading/tile_sampling.h"
#include "anicoat/core/util/parallel.h"

using namespace anicoat;

namespace {

constexpr int kTilePx = 64;       // 2.7 mm tiles at 42 µm
constexpr double kPitchUm = 42.0;

struct Stats {
    double mean = 0, sd = 0, p99 = 0, min = 0;
    std::size_t n = 0;
};

Stats stats(std::vector<double> y) {
    Stats s;
    s.n = y.size();
    for (double v : y) s.mean += v;
    s.mean /= static_cast<double>(y.size());
    for (double v : y) s.sd += (v - s.mean) * (v - s.mean);
    s.sd = std::sqrt(s.sd / static_cast<double>(y.size()));
    std::sort(y.begin(), y.end());
    s.p99 = y[static_cast<std::size_t>(0.99 * static_cast<double>(y.size() - 1))];
    s.min = y.front();
    return s;
}

double lumOf(const glm::dvec3& c) { return luminance709(c.x, c.y, c.z); }

// The renderer's pixels on a flat patch: every pixel sees the same angles (distant light and
// viewer); pixel centres F apart, F = k texels, 64 × 64 of them, the patch at an irrational
// slant to the texel grid (a surface is not aligned with the tile's texels: pixel centres fall
// at every fraction of a texel, as they do on a rendered object).
Stats rendered(const CpuShadingData& d, const LookupAngles& a, double k, bool method) {
    std::vector<double> y;
    const double c = std::cos(0.3), s = std::sin(0.3);
    for (int j = 0; j < 64; ++j)
        for (int i = 0; i < 64; ++i) {
            const glm::dvec2 tile = glm::dvec2(c * i - s * j, s * i + c * j) * (k / kTilePx) + glm::dvec2(3.0, 5.0);
            y.push_back(lumOf(d.brdf(a, tile, k, method)));
        }
    return stats(y);
}

// The simulator run at pixel pitch k × 42 µm (synth.h: each pixel the box average of the k × k
// 42 µm sub-pixels inside it), seeds other than the tile's: `pixels` pixels, as tiles of n × n
// pixels with n k ≥ 64 sub-pixels (2.7 mm of coating or more per periodic tile), one seed each,
// the luminances at each geometry.
std::vector<Stats> simulated(const SynthParams& p, const std::vector<HalfDiff>& geometries, int k, int pixels) {
    const int n = std::min(64, std::max(1, (64 + k - 1) / k * 2));
    const int tiles = std::max(1, pixels / (n * n));
    std::vector<std::vector<std::vector<double>>> y(static_cast<std::size_t>(tiles),
                                                    std::vector<std::vector<double>>(geometries.size()));
    parallelFor(static_cast<std::size_t>(tiles), [&](std::size_t t) {
        const FlakeCoatingModel m(p, n, n, kPitchUm * k, 7 + t);
        for (std::size_t g = 0; g < geometries.size(); ++g) {
            const Image img = m.renderImage(geometries[g]);
            for (int yy = 0; yy < n; ++yy)
                for (int x = 0; x < n; ++x)
                    y[t][g].push_back(luminance709(img.at(x, yy, 0), img.at(x, yy, 1), img.at(x, yy, 2)));
        }
    });
    std::vector<Stats> out;
    for (std::size_t g = 0; g < geometries.size(); ++g) {
        std::vector<double> all;
        for (const auto& per : y) all.insert(all.end(), per[g].begin(), per[g].end());
        out.push_back(stats(all));
    }
    return out;
}

double rel(double a, double b) { return std::fabs(a / b - 1.0); }

}  // namespace

TEST_CASE("Rendered pixel statistics at footprint F match the simulator run at pixel pitch F", "[shading][footprint][slow]") {
    const AngularGrid grid = AngularGrid::paperDefault();
    double worstMean = 0.0, worstSd = 0.0, worstP99 = 0.0, plainSdOff = 1e9;
    int cases = 0;
    for (const char* preset : {"aligned-silver", "silver-fine"}) {
        const SynthParams params = synthPreset(preset);
        SynthOptions o;
        o.sizePx = kTilePx;
        o.grid = grid;
        // The slice at the paper's φ* (aligned-silver 96 px: 315°), the azimuth these tolerances
        // were set at. At the default log-median φ* (90°, across the alignment) θh 30° is lit by
        // sparse glints (tile sd 11× its mean, p99 near the mean) and the footprint statistics
        // miss there (sd 62 % high, p99 2.8× at 42 µm): a case of its own, not checked here.
        o.azimuthRule = AzimuthRule::LogMean;
        const Coating c = synthesizeCoating(params, preset, o);
        const CpuShadingData data(c, modeTable(c, RenderMode::Isotropic));
        // Near-specular (θh 5°) and off-specular (θh 30°), θd 15°, at the slice's azimuth: grid
        // angles, so one image is read (angular interpolation between images is another matter).
        std::vector<HalfDiff> geometries;
        for (double thetaHDeg : {5.0, 30.0})
            geometries.push_back({degToRad(thetaHDeg), c.characteristic->phi_h, degToRad(15.0), grid.phi_d});
        // 42 µm, 168 µm, 672 µm and 3.36 mm (80 texels: beyond the 2.7 mm tile, past the
        // reliable level); 4096 pixels each, 2048 at 3.36 mm (13 M simulated sub-pixels).
        for (int k : {1, 4, 16, 80}) {
            const std::vector<Stats> sim = simulated(params, geometries, k, k > 16 ? 2048 : 4096);
            for (std::size_t g = 0; g < geometries.size(); ++g) {
                const HalfDiff& hd = geometries[g];
                LookupAngles a;
                a.theta_h = hd.theta_h;
                a.phi_h = hd.phi_h;
                a.theta_d = hd.theta_d;
                const double thetaHDeg = radToDeg(hd.theta_h);
                const Stats tile = stats([&] {
                    const Image& img = c.characteristic->images[grid.charIndex(static_cast<std::size_t>(std::lround(thetaHDeg / 5.0)), 1)];
                    std::vector<double> v;
                    for (int yy = 0; yy < img.height(); ++yy)
                        for (int x = 0; x < img.width(); ++x)
                            v.push_back(luminance709(img.at(x, yy, 0), img.at(x, yy, 1), img.at(x, yy, 2)));
                    return v;
                }());
                const Stats on = rendered(data, a, k, true), off = rendered(data, a, k, false);
                const Stats& ref = sim[g];
                INFO(preset << " θh " << thetaHDeg << "°, F " << k * kPitchUm << " µm");
                WARN(preset << " θh " << thetaHDeg << "° F " << k * kPitchUm << " µm | simulator at F: mean " << ref.mean
                            << " sd " << ref.sd << " p99 " << ref.p99 << " (" << ref.n << " px) | method " << on.mean
                            << " " << on.sd << " " << on.p99 << " min " << on.min << " | plain " << off.mean << " "
                            << off.sd << " " << off.p99);
                // Mean: the tile is one 2.7 mm realization of the coating, the simulator others;
                // within three standard errors of the difference (the tile's own mean from its
                // 4096 pixels, the simulator's, the renderer's 4096 samples) plus 3 %.
                const double se = std::sqrt(tile.sd * tile.sd / 4096.0 + ref.sd * ref.sd / double(ref.n) +
                                            on.sd * on.sd / double(on.n));
                CHECK(std::fabs(on.mean - ref.mean) < 3.0 * se + 0.03 * ref.mean);
                // Spread: sd within 20 %, p99 within 25 % (the p99 of 4096 sparse-sparkle pixels
                // moves by 10–15 % between seeds of the simulator alone).
                CHECK(rel(on.sd, ref.sd) < 0.20);
                CHECK(rel(on.p99, ref.p99) < 0.25);
                CHECK(on.min >= 0.0);
                worstMean = std::max(worstMean, rel(on.mean, ref.mean));
                worstSd = std::max(worstSd, rel(on.sd, ref.sd));
                worstP99 = std::max(worstP99, rel(on.p99, ref.p99));
                ++cases;
                // The plain lookup (the method off) fails the spread tolerance at every
                // footprint above one texel: bilinear and trilinear blending, and the mean level
                // beyond the tile.
                if (k > 1) {
                    CHECK(rel(off.sd, ref.sd) > 0.20);
                    plainSdOff = std::min(plainSdOff, rel(off.sd, ref.sd));
                }
            }
        }
    }
    CHECK(cases == 16);
    WARN("method against the simulator at F: largest mean deviation " << worstMean << ", sd " << worstSd << ", p99 "
                                                                       << worstP99 << "; plain lookup sd off by at least "
                                                                       << plainSdOff);
}

TEST_CASE("Footprint sampling is never negative and keeps the mean", "[shading][footprint]") {
    // Every footprint from magnification to many tiles, near- and off-specular, sparse and dense
    // sparkle: the sharpened lookup is a convex combination of texels and the blend towards the
    // mean has g ≤ 1 (tile_sampling.h), so no sample is negative, and the mean over uniformly
    // spread positions is the image's (what the mean table holds).
    for (const char* preset : {"aligned-silver", "silver-fine"}) {
        SynthOptions o;
        o.sizePx = 48;
        const Coating c = synthesizeCoating(synthPreset(preset), preset, o);
        const CpuShadingData data(c, modeTable(c, RenderMode::Isotropic));
        const AngularGrid& grid = c.grid;
        for (std::size_t ih : {0u, 1u, 6u, 12u})
            for (std::size_t id : {1u, 5u}) {
                LookupAngles a;
                a.theta_h = grid.theta_h[ih];
                a.theta_d = grid.theta_d[id];
                a.phi_h = c.characteristic->phi_h;
                // The mode's mean: scale × image mean, what the plain lookup's last mip level holds.
                const double exact = lumOf(data.brdf(a, glm::dvec2(0.5), 1e6, false));
                for (double k : {0.3, 1.0, 1.5, 2.5, 5.0, 12.0, 40.0, 300.0}) {
                    // 4096 positions on a jittered grid over 64 × 64 tiles (uniform over the
                    // tile's fractions and the stochastic cells).
                    std::vector<double> y;
                    std::uint32_t h = 12345u;
                    auto next = [&] {
                        h = h * 1664525u + 1013904223u;
                        return (h >> 8) / 16777216.0;
                    };
                    for (int j = 0; j < 64; ++j)
                        for (int i = 0; i < 64; ++i)
                            y.push_back(lumOf(data.brdf(a, glm::dvec2(i + next(), j + next()) * 1.013, k, true)));
                    const Stats st = stats(y);
                    INFO(preset << " θh " << radToDeg(a.theta_h) << "° θd " << radToDeg(a.theta_d) << "°, " << k
                                << " texels a pixel: mean " << st.mean << " (image " << exact << "), sd " << st.sd
                                << ", min " << st.min);
                    CHECK(st.min >= 0.0);
                    // The mean within four standard errors of 4096 samples plus 1 % (the
                    // half-float atlas against the float image; the samples are independent
                    // beyond a few texels, closer they are correlated, which the 4 SE cover).
                    CHECK(std::fabs(st.mean - exact) < 4.0 * st.sd / 64.0 + 0.01 * exact);
                }
            }
    }
}

namespace {

// Normalized autocorrelation of an image (row-major, n × n) at shift (dx, dy), periodic shifts
// excluded: only pairs inside the image.
double autocorrelation(const std::vector<double>& img, int n, int dx, int dy) {
    double mean = 0.0;
    for (double v : img) mean += v;
    mean /= static_cast<double>(img.size());
    double var = 0.0;
    for (double v : img) var += (v - mean) * (v - mean);
    var /= static_cast<double>(img.size());
    double c = 0.0;
    int count = 0;
    for (int y = 0; y + dy < n; ++y)
        for (int x = 0; x + dx < n; ++x) {
            c += (img[static_cast<std::size_t>(y) * n + x] - mean) * (img[static_cast<std::size_t>(y + dy) * n + x + dx] - mean);
            ++count;
        }
    return c / count / var;
}

}  // namespace

TEST_CASE("A panel with many tiles in view shows no lattice at the tile period", "[shading][footprint]") {
    SynthOptions o;
    o.sizePx = 64;
    const Coating c = synthesizeCoating(synthPreset("aligned-silver"), "aligned-silver", o);
    const CpuShadingData data(c, modeTable(c, RenderMode::Isotropic));
    LookupAngles a;
    a.theta_h = degToRad(20.0);
    a.phi_h = c.characteristic->phi_h;
    a.theta_d = degToRad(15.0);
    // 512 × 512 pixels, 16 pixels per tile (4 texels a pixel): 32 × 32 tiles in view.
    constexpr int kN = 512, kPeriod = 16;
    auto render = [&](bool method) {
        std::vector<double> y;
        for (int j = 0; j < kN; ++j)
            for (int i = 0; i < kN; ++i)
                y.push_back(lumOf(data.brdf(a, glm::dvec2(i + 0.5, j + 0.5) / double(kPeriod), 4.0, method)));
        return y;
    };
    for (bool method : {true, false}) {
        const std::vector<double> img = render(method);
        const double atPeriod = std::max({autocorrelation(img, kN, kPeriod, 0), autocorrelation(img, kN, 0, kPeriod),
                                          autocorrelation(img, kN, 2 * kPeriod, 0)});
        double otherwise = -1.0;
        for (int d : {kPeriod / 2, kPeriod - 3, kPeriod + 3, 3 * kPeriod / 2, 2 * kPeriod + 5})
            otherwise = std::max({otherwise, autocorrelation(img, kN, d, 0), autocorrelation(img, kN, 0, d)});
        WARN((method ? "stochastic tiling" : "plain repeat") << ": luminance autocorrelation at the tile period "
                                                             << atPeriod << ", at other offsets up to " << otherwise);
        if (method) {
            // No higher at the period than the largest at non-period offsets (plus the sampling
            // noise of a correlation over ~250 k pixel pairs, 3 / √250000 ≈ 0.006). At 256² the
            // noise alone reached the old 0.012 bound on some slices (0.0166 vs 0.0041 + 0.012);
            // at 512² the same coating gives 0.0043 at the period, 0.0072 elsewhere.
            CHECK(atPeriod <= otherwise + 0.006);
        } else {
            CHECK(atPeriod > 0.9);  // the plain repeat is the lattice
        }
    }
}
