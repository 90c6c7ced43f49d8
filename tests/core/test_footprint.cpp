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

constexpr double kPitchUm = 42.0;

struct Stats {
    double mean = 0, sd = 0, p99 = 0, min = 0, kurtosis = 3;
    std::size_t n = 0;
    std::vector<double> sorted;
    // The value at quantile p of the sample (clamped to its ends).
    double quantile(double p) const {
        const double i = std::clamp(p, 0.0, 1.0) * static_cast<double>(sorted.size() - 1);
        return sorted[static_cast<std::size_t>(i)];
    }
};

// Mean, sd and kurtosis only (no sorted sample, no quantiles).
Stats moments(const std::vector<double>& y) {
    Stats s;
    s.n = y.size();
    for (double v : y) s.mean += v;
    s.mean /= static_cast<double>(y.size());
    double m4 = 0.0;
    for (double v : y) {
        const double d2 = (v - s.mean) * (v - s.mean);
        s.sd += d2;
        m4 += d2 * d2;
    }
    s.sd /= static_cast<double>(y.size());
    s.kurtosis = s.sd > 0.0 ? m4 / static_cast<double>(y.size()) / (s.sd * s.sd) : 3.0;
    s.sd = std::sqrt(s.sd);
    return s;
}

Stats stats(std::vector<double> y) {
    Stats s = moments(y);
    std::sort(y.begin(), y.end());
    s.sorted = std::move(y);
    s.p99 = s.quantile(0.99);
    s.min = s.sorted.front();
    return s;
}

double lumOf(const glm::dvec3& c) { return luminance709(c.x, c.y, c.z); }

// The renderer's pixels on a flat patch: every pixel sees the same angles (distant light and
// viewer); pixel centres F apart, F = k texels, 64 × 64 of them, the patch at an irrational
// slant to the texel grid (a surface is not aligned with the tile's texels: pixel centres fall
// at every fraction of a texel, as they do on a rendered object).
Stats rendered(const CpuShadingData& d, const LookupAngles& a, double k, int tilePx, bool method) {
    std::vector<double> y;
    const double c = std::cos(0.3), s = std::sin(0.3);
    for (int j = 0; j < 64; ++j)
        for (int i = 0; i < 64; ++i) {
            const glm::dvec2 tile = glm::dvec2(c * i - s * j, s * i + c * j) * (k / tilePx) + glm::dvec2(3.0, 5.0);
            y.push_back(lumOf(d.brdf(a, tile, k, method)));
        }
    return stats(y);
}

// The simulator's luminance at 42 µm on `seeds` periodic tiles of n × n pixels (seeds other than
// the rendered tile's), one image per geometry: [geometry][seed], row-major.
std::vector<std::vector<std::vector<double>>> simulateFine(const SynthParams& p,
                                                           const std::vector<HalfDiff>& geometries, int n, int seeds) {
    std::vector<std::vector<std::vector<double>>> y(geometries.size(),
                                                    std::vector<std::vector<double>>(static_cast<std::size_t>(seeds)));
    parallelFor(static_cast<std::size_t>(seeds), [&](std::size_t t) {
        const FlakeCoatingModel m(p, n, n, kPitchUm, 7 + t);
        for (std::size_t g = 0; g < geometries.size(); ++g) {
            const Image img = m.renderImage(geometries[g]);
            auto& v = y[g][t];
            v.reserve(static_cast<std::size_t>(n) * n);
            for (int yy = 0; yy < n; ++yy)
                for (int x = 0; x < n; ++x)
                    v.push_back(luminance709(img.at(x, yy, 0), img.at(x, yy, 1), img.at(x, yy, 2)));
        }
    });
    return y;
}

// The simulator at pixel pitch k × 42 µm: each pixel the box average of k × k of its 42 µm
// pixels, which is what FlakeCoatingModel computes at that pitch (synth.h: the same flakes,
// binder patches and sub-pixels; the test "The simulator at pitch k × 42 µm is the box average
// of its 42 µm pixels" checks it), so one fine render serves every pitch.
std::vector<double> boxed(const std::vector<std::vector<double>>& fine, int n, int k) {
    std::vector<double> out;
    const int m = n / k;
    for (const auto& img : fine)
        for (int by = 0; by < m; ++by)
            for (int bx = 0; bx < m; ++bx) {
                double s = 0.0;
                for (int j = 0; j < k; ++j)
                    for (int i = 0; i < k; ++i) s += img[static_cast<std::size_t>(by * k + j) * n + bx * k + i];
                out.push_back(s / (k * k));
            }
    return out;
}

double rel(double a, double b) { return std::fabs(a / b - 1.0); }

// Relative standard error of a standard deviation from n values of kurtosis κ:
// Var(s²) ≈ (μ4 − σ⁴) / n, so SE(s) / s ≈ √((κ − 1) / n) / 2.
double sdRelSe(double kurtosis, double n) { return 0.5 * std::sqrt(std::max(0.0, kurtosis - 1.0) / n); }

}  // namespace

TEST_CASE("The simulator at pitch k × 42 µm is the box average of its 42 µm pixels", "[shading][footprint]") {
    // What lets the statistics test below render the simulator once at 42 µm and box-filter it
    // to every pitch: a tile of n pixels at pitch k × 42 µm is built on the same n k sub-pixels
    // of 42 µm (same flakes, placement and binder patches) and each pixel averages k × k of them.
    const SynthParams p = synthPreset("aligned-silver");
    const HalfDiff hd{degToRad(10.0), degToRad(90.0), degToRad(15.0), degToRad(90.0)};
    const FlakeCoatingModel fine(p, 48, 48, kPitchUm, 3), coarse(p, 8, 8, 6.0 * kPitchUm, 3);
    const Image f = fine.renderImage(hd), c = coarse.renderImage(hd);
    double worst = 0.0, scale = 0.0;
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x)
            for (int ch = 0; ch < 3; ++ch) {
                double s = 0.0;
                for (int j = 0; j < 6; ++j)
                    for (int i = 0; i < 6; ++i) s += f.at(6 * x + i, 6 * y + j, ch);
                worst = std::max(worst, std::fabs(s / 36.0 - c.at(x, y, ch)));
                scale = std::max(scale, double(c.at(x, y, ch)));
            }
    INFO("largest difference " << worst << " of values up to " << scale);
    CHECK(worst <= 1e-5 * scale);  // float sums in another order
}

TEST_CASE("Rendered pixel statistics at footprint F match the simulator run at pixel pitch F",
          "[shading][footprint][slow]") {
    // The project's tile size (150 px, 6.3 mm: what a synthesized or measured coating has).
    constexpr int kTilePx = 150;
    // Footprints 42 µm, 168 µm, 672 µm and 6.72 mm (160 texels: beyond the 6.3 mm tile and the
    // reliable level, where the spread is extrapolated). The simulator: 12 periodic 480 × 480
    // tiles at 42 µm (20 mm of coating each, 2.8 M pixels) box-filtered to each pitch: 2.8 M,
    // 173 k, 10.8 k and 108 pixels. At 6.72 mm a pixel averages some 10⁵ flakes and its values
    // are nearly normal (kurtosis printed below), so 108 of them give the sd to about 7 % (one
    // SE) and the tolerances below carry that.
    constexpr int kFinePx = 480, kSeeds = 12;
    const std::vector<int> footprints = {1, 4, 16, 160};
    const AngularGrid grid = AngularGrid::paperDefault();
    double worstMean = 0.0, worstSd = 0.0, worstP99 = 0.0, plainSdOff = 1e9;
    int cases = 0;
    for (const char* preset : {"aligned-silver", "silver-fine"}) {
        const SynthParams params = synthPreset(preset);
        // The project's default φ* rule (log-median) and the paper's (log-mean): for
        // aligned-silver 270° and 315°, the first across the alignment, where θh 30° is lit
        // by sparse glints (sd about 11× the mean at 42 µm).
        struct Config {
            AzimuthRule rule;
            Coating coating;
        };
        std::vector<Config> configs;
        std::vector<HalfDiff> geometries;
        for (AzimuthRule rule : {AzimuthRule::LogMedian, AzimuthRule::LogMean}) {
            SynthOptions o;
            o.sizePx = kTilePx;
            o.grid = grid;
            o.azimuthRule = rule;
            configs.push_back({rule, synthesizeCoating(params, preset, o)});
            // Near-specular (θh 5°) and off-specular (θh 30°), θd 15°, at the slice's azimuth:
            // grid angles, so one image is read (angular interpolation is another matter).
            for (double thetaHDeg : {5.0, 30.0})
                geometries.push_back(
                    {degToRad(thetaHDeg), configs.back().coating.characteristic->phi_h, degToRad(15.0), grid.phi_d});
            // Where both rules pick the same φ* (silver-fine: 240°) the tile is the same.
            if (configs.size() == 2 && geometries[0].phi_h == geometries[2].phi_h) {
                configs.pop_back();
                geometries.resize(2);
            }
        }
        const auto fine = simulateFine(params, geometries, kFinePx, kSeeds);
        for (std::size_t ci = 0; ci < configs.size(); ++ci) {
            const Coating& c = configs[ci].coating;
            const CpuShadingData data(c, modeTable(c, RenderMode::Isotropic));
            const int top = static_cast<int>(data.footprintModel().reliableLod);
            for (std::size_t gi = 0; gi < 2; ++gi) {
                const HalfDiff& hd = geometries[2 * ci + gi];
                const auto& sim = fine[2 * ci + gi];
                LookupAngles a;
                a.theta_h = hd.theta_h;
                a.phi_h = hd.phi_h;
                a.theta_d = hd.theta_d;
                const double thetaHDeg = radToDeg(hd.theta_h);
                const Image& img =
                    c.characteristic->images[grid.charIndex(static_cast<std::size_t>(std::lround(thetaHDeg / 5.0)), 1)];
                double tileSd = 0.0;
                {
                    std::vector<double> v;
                    for (int yy = 0; yy < img.height(); ++yy)
                        for (int x = 0; x < img.width(); ++x)
                            v.push_back(luminance709(img.at(x, yy, 0), img.at(x, yy, 1), img.at(x, yy, 2)));
                    tileSd = moments(v).sd;
                }
                for (int k : footprints) {
                    const Stats ref = stats(boxed(sim, kFinePx, k));
                    const Stats on = rendered(data, a, k, kTilePx, true), off = rendered(data, a, k, kTilePx, false);
                    // The tile is one 6.3 mm realization of the coating and the method draws its
                    // spread from the tile's level ⌊log2 k⌋, at most the reliable one: that level's
                    // texels are the independent values behind the rendered distribution.
                    const int level = std::min(top, static_cast<int>(std::floor(std::log2(double(k)))));
                    const double tileValues = std::pow(kTilePx / std::exp2(level), 2.0);
                    // The kurtosis of those values: the simulator's at the level's pitch.
                    const double levelKurtosis = moments(boxed(sim, kFinePx, std::min(k, 1 << level))).kurtosis;
                    // Mean: within three standard errors of the difference (the tile's mean from
                    // its 22 500 texels, the simulator's, the renderer's 4096 samples) plus 3 %.
                    const double seMean = std::sqrt(tileSd * tileSd / (kTilePx * kTilePx) +
                                                    ref.sd * ref.sd / double(ref.n) + on.sd * on.sd / double(on.n));
                    const bool meanOk = std::fabs(on.mean - ref.mean) < 3.0 * seMean + 0.03 * ref.mean;
                    // Spread: sd within three relative standard errors (the simulator's pixels,
                    // the renderer's samples, the tile's values) plus 10 % for the model (ramp and
                    // gain tabulated at quarter lods, half-float texels).
                    const double seSd = std::sqrt(std::pow(sdRelSe(ref.kurtosis, double(ref.n)), 2.0) +
                                                  std::pow(sdRelSe(on.kurtosis, double(on.n)), 2.0) +
                                                  std::pow(sdRelSe(levelKurtosis, tileValues), 2.0));
                    const double sdTol = 3.0 * seSd + 0.10;
                    // p99: a quantile of the simulator's pixels within three binomial standard
                    // errors of 0.99 (of the same three counts), ±10 % of the value: the p99 of
                    // sparse glints sits where the glints begin and moves with their number. At
                    // and beyond the reliable level the tile has 81 values, too few for the
                    // binomial's normal form (0.8 expected above the p99), and the paper rule's
                    // θh 30° tile holds a 700 µm patch brighter than any of 10 800 simulated ones:
                    // 1.02× the simulator's largest at 672 µm, 1.02× its 3-SE quantile at 6.72 mm.
                    const double seP =
                        std::sqrt(0.99 * 0.01 * (1.0 / double(ref.n) + 1.0 / double(on.n) + 1.0 / tileValues));
                    const double p99Lo = 0.90 * ref.quantile(0.99 - 3.0 * seP),
                                 p99Hi = 1.10 * ref.quantile(0.99 + 3.0 * seP);
                    INFO(preset << " φ* " << radToDeg(hd.phi_h) << "° θh " << thetaHDeg << "°, F " << k * kPitchUm
                                << " µm");
                    WARN(preset << " φ* " << radToDeg(hd.phi_h) << "° θh " << thetaHDeg << "° F " << k * kPitchUm
                                << " µm | simulator at F: mean " << ref.mean << " sd " << ref.sd << " p99 " << ref.p99
                                << " (" << ref.n << " px, kurtosis " << ref.kurtosis << ") | method " << on.mean << " "
                                << on.sd << " (" << (on.sd / ref.sd - 1.0) * 100.0 << " %, tol " << sdTol * 100.0
                                << " %) " << on.p99 << " in [" << p99Lo << ", " << p99Hi << "] min " << on.min
                                << " | plain " << off.mean << " " << off.sd << " " << off.p99);
                    CHECK(meanOk);
                    CHECK(rel(on.sd, ref.sd) < sdTol);
                    CHECK(on.p99 >= p99Lo);
                    CHECK(on.p99 <= p99Hi);
                    CHECK(on.min >= 0.0);
                    worstMean = std::max(worstMean, rel(on.mean, ref.mean));
                    worstSd = std::max(worstSd, rel(on.sd, ref.sd));
                    worstP99 = std::max(worstP99, rel(on.p99, ref.p99));
                    ++cases;
                    // The plain lookup (the method off): beyond the tile it returns the mean
                    // level (no spread) and fails the tolerance; at every footprint above one
                    // texel bilinear and trilinear blending leave its sd further off than the
                    // method's by 5 points or more (25–38 % off against 0–15 %; the tile-value
                    // term makes the tolerance wider than that where glints are sparse).
                    if (k > kTilePx) CHECK(rel(off.sd, ref.sd) > sdTol);
                    if (k > 1) {
                        CHECK(rel(off.sd, ref.sd) > rel(on.sd, ref.sd) + 0.05);
                        plainSdOff = std::min(plainSdOff, rel(off.sd, ref.sd));
                    }
                }
            }
        }
    }
    CHECK(cases == 24);  // aligned-silver at two φ*, silver-fine at one; 2 geometries, 4 footprints
    WARN("method against the simulator at F: largest mean deviation "
         << worstMean << ", sd " << worstSd << ", p99 " << worstP99 << "; plain lookup sd off by at least "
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
            c += (img[static_cast<std::size_t>(y) * n + x] - mean) *
                 (img[static_cast<std::size_t>(y + dy) * n + x + dx] - mean);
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
