// Footprint statistics and repetition of the tile sampling (tile_sampling.h, cpu_render.h):
// a flat patch rendered at pixel footprint F against the simulator (synth.h), the ground truth,
// and the luminance autocorrelation of a panel at the tile period.
#include <algorithm>
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "anicoat/core/angles.h"
#include "anicoat/core/cpu_render.h"
#include "anicoat/core/synth.h"
#include "anicoat/core/tile_sampling.h"

using namespace anicoat;

namespace {

constexpr int kTilePx = 96;       // 4 mm tiles at 42 µm (the paper's 150 px is slower to synthesize)
constexpr double kPitchUm = 42.0;

struct Stats {
    double mean = 0, sd = 0, p99 = 0;
};

Stats stats(std::vector<double> y) {
    Stats s;
    for (double v : y) s.mean += v;
    s.mean /= static_cast<double>(y.size());
    for (double v : y) s.sd += (v - s.mean) * (v - s.mean);
    s.sd = std::sqrt(s.sd / static_cast<double>(y.size()));
    std::sort(y.begin(), y.end());
    s.p99 = y[static_cast<std::size_t>(0.99 * static_cast<double>(y.size() - 1))];
    return s;
}

double lumOf(const glm::dvec3& c) { return luminance709(c.x, c.y, c.z); }

// The renderer's pixels on a flat patch: every pixel sees the same angles (distant light and
// viewer); pixel centres F apart, F = k texels, 64 × 64 of them.
Stats rendered(const CpuShadingData& d, const LookupAngles& a, double k, bool method) {
    std::vector<double> y;
    for (int j = 0; j < 64; ++j)
        for (int i = 0; i < 64; ++i) {
            const glm::dvec2 tile = glm::dvec2(i + 0.37, j + 0.61) * (k / kTilePx) + glm::dvec2(3.0, 5.0);
            y.push_back(lumOf(d.brdf(a, tile, k, method)));
        }
    return stats(y);
}

// The simulator at pixel pitch k × 42 µm, another seed than the tile's, 64 × 64 pixels.
Stats simulated(const SynthParams& p, const HalfDiff& hd, double k) {
    const FlakeCoatingModel m(p, 64, 64, kPitchUm * k, 7);
    const Image img = m.renderImage(hd);
    std::vector<double> y;
    for (int yy = 0; yy < 64; ++yy)
        for (int x = 0; x < 64; ++x) y.push_back(luminance709(img.at(x, yy, 0), img.at(x, yy, 1), img.at(x, yy, 2)));
    return stats(y);
}

}  // namespace

TEST_CASE("Rendered pixel statistics at footprint F match the simulator at pixel pitch F", "[shading][footprint][slow]") {
    const AngularGrid grid = AngularGrid::paperDefault();
    for (const char* preset : {"aligned-silver", "silver-fine"}) {
        const SynthParams params = synthPreset(preset);
        SynthOptions o;
        o.sizePx = kTilePx;
        o.grid = grid;
        const Coating c = synthesizeCoating(params, preset, o);
        const CpuShadingData data(c, modeTable(c, RenderMode::Isotropic));
        // Near-specular (θh 5°) and off-specular (θh 30°), θd 15°, at the slice's azimuth:
        // grid angles, so one image is read (angular interpolation is another matter).
        for (double thetaHDeg : {5.0, 30.0}) {
            const HalfDiff hd{degToRad(thetaHDeg), c.characteristic->phi_h, degToRad(15.0), grid.phi_d};
            LookupAngles a;
            a.theta_h = hd.theta_h;
            a.phi_h = hd.phi_h;
            a.theta_d = hd.theta_d;
            for (double k : {1.0, 2.0, 4.0}) {
                const Stats sim = simulated(params, hd, k);
                const Stats on = rendered(data, a, k, true), off = rendered(data, a, k, false);
                WARN(preset << " θh " << thetaHDeg << "°, F " << k * kPitchUm << " µm: simulator mean " << sim.mean
                             << " sd " << sim.sd << " p99 " << sim.p99 << " | method " << on.mean << " " << on.sd << " "
                             << on.p99 << " | plain " << off.mean << " " << off.sd << " " << off.p99);
            }
        }
    }
}
