// Tests of the synthetic flake coatings (issue: synthetic effect coatings). Reduced tile sizes
// (24–48 px) keep the suite fast; the properties are those of the full 150 px tiles.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numeric>
#include <string>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/framework/characteristic.h"
#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/synth/synth.h"
#include "anicoat/core/synth/synth_optics.h"
#include "support/temp_dir.h"

using namespace anicoat;

namespace {

std::vector<double> lumValues(const Image& im) {
    std::vector<double> y(im.pixelCount());
    for (std::size_t i = 0; i < y.size(); ++i)
        y[i] = luminance709(im.data()[3 * i], im.data()[3 * i + 1], im.data()[3 * i + 2]);
    return y;
}

// 99th percentile over the median of the pixel luminances.
double sparkleRatio(const Image& im) {
    std::vector<double> y = lumValues(im);
    std::sort(y.begin(), y.end());
    return y[y.size() * 99 / 100] / y[y.size() / 2];
}

std::string readBytes(const std::filesystem::path& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// Directional albedo ∫ f cos θo dωo of every pixel (luminance), integrated on a fine grid of the
// refracted directions inside the binder, where the narrow flake lobes live: cos θo dωo =
// n² cos θo' dωo' (Snell's law in solid-angle form), and the inner cone up to the critical angle
// maps onto the whole outer hemisphere.
std::vector<double> albedoPerPixel(const FlakeCoatingModel& m, const glm::dvec3& wi, int nTheta, int nPhi) {
    const double n = m.params().binderIndex;
    const double thetaC = std::asin(1.0 / n);
    std::vector<double> albedo(std::size_t(m.width()) * m.height(), 0.0);
    for (int it = 0; it < nTheta; ++it) {
        const double t = (it + 0.5) * thetaC / nTheta;
        const double dOmega = std::sin(t) * (thetaC / nTheta) * (2.0 * kPi / nPhi);
        for (int ip = 0; ip < nPhi; ++ip) {
            const glm::dvec3 inner = sphericalDirection(t, (ip + 0.5) * 2.0 * kPi / nPhi);
            const double sx = inner.x * n, sy = inner.y * n;
            const double s2 = sx * sx + sy * sy;
            if (s2 >= 1.0) continue;
            const glm::dvec3 wo(sx, sy, std::sqrt(1.0 - s2));
            const Image im = m.renderImage(wi, wo);
            const double w = n * n * std::cos(t) * dOmega;
            const std::vector<double> y = lumValues(im);
            for (std::size_t k = 0; k < y.size(); ++k) albedo[k] += w * y[k];
        }
    }
    return albedo;
}

struct AzimuthStats {
    double peak = 0, mean = 0, min = 1e300;
    std::size_t argmax = 0;
};

AzimuthStats azimuthStats(const Coating& c, std::size_t ih) {
    AzimuthStats s;
    const auto& g = c.grid;
    for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip) {
        const double v = c.anisotropic->values[g.anisoIndex(ih, ip)];
        s.mean += v / double(g.nPhi_h());
        s.min = std::min(s.min, v);
        if (v > s.peak) {
            s.peak = v;
            s.argmax = ip;
        }
    }
    return s;
}

Coating slices(const std::string& preset, int size, std::uint64_t seed = 1) {
    SynthOptions o;
    o.sizePx = size;
    o.seed = seed;
    return synthesizeCoating(synthPreset(preset), preset, o);
}

}  // namespace

// ---- optics ---------------------------------------------------------------------------------

TEST_CASE("synth optics: Fresnel, thin film and colour reference values", "[synth]") {
    // Normal incidence on glass: ((n − 1)/(n + 1))² = 0.04 (Born & Wolf Sec. 1.5).
    CHECK(synth::fresnelDielectric(1.0, 1.5) == Approx(0.04).epsilon(1e-12));
    // Brewster angle: only s is reflected; at θB = atan 1.5, Rs = 0.1479, so R = Rs / 2.
    CHECK(synth::fresnelDielectric(std::cos(std::atan(1.5)), 1.5) == Approx(0.5 * 0.147929).epsilon(1e-4));
    // Total internal reflection from inside the binder beyond the critical angle.
    CHECK(synth::fresnelDielectric(std::cos(degToRad(45.0)), 1.0 / 1.5) == 1.0);
    // A conductor with k = 0 is a dielectric.
    for (double c : {1.0, 0.7, 0.3})
        CHECK(synth::fresnelConductor(c, 1.5, 0.0) == Approx(synth::fresnelDielectric(c, 1.5)).epsilon(1e-9));
    // Aluminium in air reflects about 91 % at normal incidence (Rakić 1995), rising to 1 at grazing.
    const glm::dvec3 al = synth::aluminiumReflectance(1.0, 1.0);
    for (int c = 0; c < 3; ++c) CHECK(al[c] == Approx(0.91).margin(0.02));
    CHECK(synth::aluminiumReflectance(0.0, 1.5).g == Approx(1.0).margin(1e-9));
    // A film of zero thickness is the bare binder/mica interface; a quarter-wave film of high
    // index is a reflection maximum, a half-wave film is absent again.
    const double bare = synth::fresnelDielectric(1.0, 1.58 / 1.5);
    CHECK(synth::thinFilmReflectance(1.0, 1.5, 2.6, 0.0, 1.58, 550.0) == Approx(bare).epsilon(1e-9));
    const double quarter = 550.0 / (4.0 * 2.6), half = 550.0 / (2.0 * 2.6);
    CHECK(synth::thinFilmReflectance(1.0, 1.5, 2.6, half, 1.58, 550.0) == Approx(bare).epsilon(1e-9));
    CHECK(synth::thinFilmReflectance(1.0, 1.5, 2.6, quarter, 1.58, 550.0) > 0.2);
    // Equal-energy white stays white.
    const glm::dvec3 white = synth::spectrumToRgb([](double) { return 1.0; });
    for (int c = 0; c < 3; ++c) CHECK(white[c] == Approx(1.0).epsilon(1e-9));
    // Snell: the refracted direction keeps its azimuth and obeys sin θ' = sin θ / n.
    const glm::dvec3 w = sphericalDirection(degToRad(60.0), degToRad(33.0));
    const glm::dvec3 r = synth::refractIntoBinder(w, 1.5);
    CHECK(std::hypot(r.x, r.y) == Approx(std::sin(degToRad(60.0)) / 1.5));
    CHECK(std::atan2(r.y, r.x) == Approx(degToRad(33.0)));
}

TEST_CASE("synth optics: interference colour changes with angle (goniochromatism)", "[synth]") {
    auto rgb = [](double cosTheta) {
        return synth::spectrumToRgb(
            [&](double l) { return synth::thinFilmReflectance(cosTheta, 1.5, 2.6, 260.0, 1.58, l); });
    };
    const glm::dvec3 face = rgb(1.0), flop = rgb(std::cos(degToRad(40.0)));
    // Chromaticity (r, g, b) / sum must move noticeably between face and flop.
    const glm::dvec3 cf = face / (face.r + face.g + face.b), cl = flop / (flop.r + flop.g + flop.b);
    CHECK(glm::length(cf - cl) > 0.05);
}

TEST_CASE("synth optics: the interference coating changes colour from face to flop", "[synth]") {
    // Mean chromaticity at θh = 10°: at θd = 0 the 260 nm film is green, towards θd = 60° the
    // optical path shortens and blue rises (thin-film interference, Born & Wolf Sec. 1.6.4).
    const FlakeCoatingModel m(synthPreset("interference-gonio"), 24, 24, 42.0, 1);
    auto chroma = [&](double td) {
        const DirectionPair d = fromHalfDiff({degToRad(10.0), 0.0, degToRad(td), degToRad(90.0)});
        const glm::dvec3 c = m.meanRgb(d.wi, d.wo);
        return c / (c.r + c.g + c.b);
    };
    const glm::dvec3 face = chroma(0.0), flop = chroma(60.0);
    INFO("face " << face.r << " " << face.g << " " << face.b << ", flop " << flop.r << " " << flop.g << " " << flop.b);
    CHECK(face.g > 0.5);
    CHECK(flop.b - face.b > 0.1);
}

// ---- parameters -----------------------------------------------------------------------------

TEST_CASE("synth presets: at least four aligned and four isotropic, all valid", "[synth]") {
    int aligned = 0, isotropic = 0;
    for (const auto& info : synthPresets()) {
        const SynthParams p = synthPreset(info.name);
        CHECK_NOTHROW(p.validate());
        CHECK(!info.description.empty());
        CHECK((p.alignedFraction > 0.0) == info.aligned);
        (info.aligned ? aligned : isotropic)++;
    }
    CHECK(aligned >= 4);
    CHECK(isotropic >= 4);
    try {
        synthPreset("no-such-coating");
        FAIL("no exception");
    } catch (const ValueError& e) {
        CHECK(std::string(e.what()).find("aligned-silver") != std::string::npos);
        CHECK(std::string(e.what()).find("no-such-coating") != std::string::npos);
    }
}

TEST_CASE("synth params: JSON round trip, unknown keys and bad values are named", "[synth]") {
    for (const auto& info : synthPresets()) {
        const SynthParams p = synthPreset(info.name);
        const nlohmann::json j = p.toJson();
        CHECK(SynthParams::fromJson(j).toJson() == j);
    }
    auto message = [](const nlohmann::json& j) {
        try {
            SynthParams::fromJson(j);
        } catch (const ValueError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    CHECK(message({{"covrage", 0.3}}).find("covrage") != std::string::npos);
    CHECK(message({{"coverage", 0.9}}).find("coverage") != std::string::npos);
    CHECK(message({{"binderIndex", "thick"}}).find("binderIndex") != std::string::npos);
    CHECK(message({{"flakes", {{{"kind", "glitter"}}}}}).find("glitter") != std::string::npos);
    CHECK(message({{"flakes", {{{"kind", "interference"}}}}}).find("filmThicknessNm") != std::string::npos);
    CHECK(message({{"flakes", {{{"tint", {1, 2}}}}}}).find("flakes[0].tint") != std::string::npos);
    CHECK(message({{"symmetry", "three-sided"}}).find("symmetry") != std::string::npos);
    SynthParams bad;
    bad.alignmentConcentration = -1.0;
    CHECK_THROWS_WITH(bad.validate(), Catch::Contains("alignmentConcentration"));
    CHECK_THROWS_AS(FlakeCoatingModel(SynthParams{}, 0, 8, 42.0, 1), ValueError);
    SynthOptions o;
    o.sizePx = -3;
    CHECK_THROWS_WITH(synthesizeCoating(SynthParams{}, "x", o), Catch::Contains("size"));
}

// ---- model ----------------------------------------------------------------------------------

TEST_CASE("synth model: same seed gives the same bytes, another seed other bytes", "[synth]") {
    const SynthParams p = synthPreset("aligned-silver");
    const FlakeCoatingModel a(p, 24, 24, 42.0, 7), b(p, 24, 24, 42.0, 7), c(p, 24, 24, 42.0, 8);
    const HalfDiff hd{degToRad(10.0), degToRad(30.0), degToRad(15.0), degToRad(90.0)};
    const Image ia = a.renderImage(hd), ib = b.renderImage(hd), ic = c.renderImage(hd);
    CHECK(ia == ib);
    CHECK(!(ia == ic));

    // And the written datasets are byte-identical.
    test::TempDir dir("synth");
    SynthOptions o;
    o.sizePx = 16;
    o.grid = AngularGrid::uniformDeg(4, 10, 2, 30, 6, 60, 90);
    o.full = true;
    saveCoating(synthesizeCoating(p, "s", o), dir / "one");
    saveCoating(synthesizeCoating(p, "s", o), dir / "two");
    std::size_t files = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir / "one")) {
        if (!e.is_regular_file()) continue;
        const auto rel = std::filesystem::relative(e.path(), dir / "one");
        CHECK(readBytes(e.path()) == readBytes(dir / "two" / rel));
        ++files;
    }
    CHECK(files > 4 * 2 * 6);
}

TEST_CASE("synth model: evalPixel equals the rendered image and is zero below the surface", "[synth]") {
    const FlakeCoatingModel m(synthPreset("pearl-red"), 12, 10, 42.0, 2);
    const glm::dvec3 wi = sphericalDirection(degToRad(25.0), degToRad(40.0));
    const glm::dvec3 wo = sphericalDirection(degToRad(20.0), degToRad(230.0));
    const Image im = m.renderImage(wi, wo);
    REQUIRE(im.width() == 12);
    REQUIRE(im.height() == 10);
    for (int y = 0; y < 10; ++y)
        for (int x = 0; x < 12; ++x) {
            const glm::dvec3 f = m.evalPixel(x, y, wi, wo);
            for (int c = 0; c < 3; ++c) CHECK(float(f[c]) == im.at(x, y, c));
        }
    CHECK(m.evalPixel(3, 3, glm::dvec3(0.3, 0.0, -0.9), wo) == glm::dvec3(0.0));
    CHECK_THROWS_AS(m.evalPixel(12, 0, wi, wo), ValueError);
}

TEST_CASE("synth model: per-pixel reciprocity", "[synth]") {
    for (const char* preset : {"aligned-violet-interference", "pearl-red", "aligned-bronze-coarse"}) {
        const FlakeCoatingModel m(synthPreset(preset), 16, 16, 42.0, 3);
        const glm::dvec3 pairs[][2] = {
            {sphericalDirection(degToRad(35.0), degToRad(20.0)), sphericalDirection(degToRad(12.0), degToRad(170.0))},
            {sphericalDirection(degToRad(70.0), degToRad(90.0)), sphericalDirection(degToRad(5.0), degToRad(300.0))},
            {sphericalDirection(degToRad(20.0), degToRad(0.0)), sphericalDirection(degToRad(22.0), degToRad(180.0))},
        };
        double maxRel = 0.0;
        for (const auto& pr : pairs)
            for (int y = 0; y < 16; ++y)
                for (int x = 0; x < 16; ++x) {
                    const glm::dvec3 f = m.evalPixel(x, y, pr[0], pr[1]), r = m.evalPixel(x, y, pr[1], pr[0]);
                    for (int c = 0; c < 3; ++c) maxRel = std::max(maxRel, std::abs(f[c] - r[c]) / (1e-9 + f[c]));
                }
        INFO(preset << ": max relative difference " << maxRel);
        CHECK(maxRel < 1e-5);  // float storage of the flakes
    }
}

TEST_CASE("synth model: directional albedo at most 1 at every incidence", "[synth][slow]") {
    // The presets, and an extreme coating: densest flakes, all face-up, brightest base.
    std::vector<SynthParams> cases = {synthPreset("silver-coarse"), synthPreset("aligned-silver"),
                                      synthPreset("pearl-red")};
    SynthParams extreme;
    extreme.coverage = 0.6;
    extreme.tiltSigmaDeg = 0.0;
    extreme.baseColor = {0.5, 0.5, 0.5};
    extreme.flakes[0].tint = {1.0, 1.0, 1.0};
    cases.push_back(extreme);
    for (std::size_t i = 0; i < cases.size(); ++i) {
        const FlakeCoatingModel m(cases[i], 6, 6, 42.0, 11);
        for (double thetaDeg : {0.0, 30.0, 60.0, 85.0}) {
            const glm::dvec3 wi = sphericalDirection(degToRad(thetaDeg), degToRad(10.0));
            const std::vector<double> a = albedoPerPixel(m, wi, 160, 1080);
            const double hi = *std::max_element(a.begin(), a.end()), lo = *std::min_element(a.begin(), a.end());
            INFO("case " << i << " at theta_i " << thetaDeg << ": albedo " << lo << " .. " << hi);
            CHECK(hi <= 1.0);
            CHECK(lo > 0.01);
        }
    }
}

// ---- texture --------------------------------------------------------------------------------

TEST_CASE("synth sparkle: near-specular images sparkle, far ones are smooth", "[synth]") {
    const AngularGrid g = AngularGrid::paperDefault();
    for (const auto& info : synthPresets()) {
        const FlakeCoatingModel m(synthPreset(info.name), 48, 48, 42.0, 1);
        // θh = 0 included: each pixel's patch of binder surface has its own mean normal, so the
        // gloss of the top interface is a texture too, not a constant under the sparkle.
        for (double th : {0.0, 5.0, 10.0})
            for (double td : {0.0, 15.0}) {
                const double r = sparkleRatio(m.renderImage(HalfDiff{degToRad(th), 0.0, degToRad(td), g.phi_d}));
                INFO(info.name << " theta_h " << th << " theta_d " << td << ": p99/median " << r);
                CHECK(r >= 5.0);
            }
        // Far from any flake's mirror direction (retro-reflection at θh = 70°, inside the binder
        // 39°, where no flake leans) only the base and a few flakes are left.
        // For aligned coatings the tail of the tilt distribution still reaches 39° towards φ0, so
        // look across and against the alignment.
        const double phi0 = synthPreset(info.name).alignmentAzimuthDeg;
        for (double phi : {phi0 + 90.0, phi0 + 180.0, phi0 + 270.0}) {
            const double r =
                sparkleRatio(m.renderImage(HalfDiff{degToRad(70.0), wrapAzimuth(degToRad(phi)), 0.0, 0.0}));
            INFO(info.name << " theta_h 70 phi_h " << phi << ": p99/median " << r);
            CHECK(r < 2.5);
        }
    }
}

TEST_CASE("synth sparkle: a pixel's values over angle are not a smooth function", "[synth]") {
    // Filip et al. 2021, Fig. 8: the per-pixel reflectance along θh scatters, while the tile
    // mean is smooth. Compare the relative second differences of both along θh (θd = 0, φh = 0).
    const FlakeCoatingModel m(synthPreset("aligned-gold"), 32, 32, 42.0, 4);
    std::vector<Image> images;
    // θh 10°–60° in 2.5° steps, away from the gloss of the top interface near θh = 0.
    for (int k = 0; k <= 20; ++k)
        images.push_back(m.renderImage(HalfDiff{degToRad(10.0 + 2.5 * k), degToRad(90.0), 0.0, 0.0}));
    auto roughness = [](const std::vector<double>& s) {
        double num = 0.0, den = 0.0;
        for (std::size_t i = 1; i + 1 < s.size(); ++i) {
            num += std::abs(s[i + 1] - 2.0 * s[i] + s[i - 1]);
            den += std::abs(s[i]);
        }
        return num / den;
    };
    std::vector<double> mean;
    for (const Image& im : images) mean.push_back(meanLuminance(im));
    std::vector<double> perPixel;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            std::vector<double> s;
            for (const Image& im : images) s.push_back(luminance709(im.at(x, y, 0), im.at(x, y, 1), im.at(x, y, 2)));
            perPixel.push_back(roughness(s));
        }
    std::sort(perPixel.begin(), perPixel.end());
    const double medianPixel = perPixel[perPixel.size() / 2], meanSeries = roughness(mean);
    INFO("roughness of the median pixel " << medianPixel << ", of the mean " << meanSeries);
    CHECK(medianPixel > 3.0 * meanSeries);
}

TEST_CASE("synth non-uniformity: clouds and flow lines add low spatial frequencies", "[synth]") {
    // The mean of 24 off-specular images averages the sparkle out; what is left varies between
    // 16 × 16 px blocks (0.67 mm) much more with clouds and flow lines on.
    const SynthParams cloudy = synthPreset("silver-cloudy");
    SynthParams plain = cloudy;
    plain.cloudiness = 0.0;
    plain.flowLines = 0.0;
    auto blockSpread = [](const SynthParams& p) {
        const int n = 64, b = 16;
        const FlakeCoatingModel m(p, n, n, 42.0, 9);
        Image acc(n, n, 3);
        for (double th : {10.0, 20.0, 30.0})
            for (int k = 0; k < 8; ++k) {
                const Image im =
                    m.renderImage(HalfDiff{degToRad(th), degToRad(45.0 * k), degToRad(15.0), degToRad(90.0)});
                for (std::size_t i = 0; i < im.values().size(); ++i) acc.values()[i] += im.values()[i];
            }
        std::vector<double> blocks;
        for (int by = 0; by < n / b; ++by)
            for (int bx = 0; bx < n / b; ++bx) {
                double s = 0.0;
                for (int y = 0; y < b; ++y)
                    for (int x = 0; x < b; ++x) s += acc.at(bx * b + x, by * b + y, 1);
                blocks.push_back(s);
            }
        const double mean = std::accumulate(blocks.begin(), blocks.end(), 0.0) / double(blocks.size());
        double var = 0.0;
        for (double v : blocks) var += (v - mean) * (v - mean);
        return std::sqrt(var / double(blocks.size())) / mean;
    };
    const double a = blockSpread(plain), b = blockSpread(cloudy);
    INFO("block CV without " << a << ", with clouds and flow lines " << b);
    CHECK(b > 2.0 * a);
}

// ---- anisotropy -----------------------------------------------------------------------------

TEST_CASE("synth anisotropy: aligned presets peak at the alignment azimuth", "[synth]") {
    for (const auto& info : synthPresets()) {
        if (!info.aligned) continue;
        const SynthParams p = synthPreset(info.name);
        const Coating c = slices(info.name, 32);
        const auto& g = c.grid;
        for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih) {
            const double th = radToDeg(g.theta_h[ih]);
            if (th < 15.0 - 1e-9 || th > 45.0 + 1e-9) continue;
            const AzimuthStats s = azimuthStats(c, ih);
            const double off =
                std::abs(radToDeg(azimuthDifference(g.phi_h[s.argmax], degToRad(p.alignmentAzimuthDeg))));
            INFO(info.name << " theta_h " << th << ": peak at " << radToDeg(g.phi_h[s.argmax]) << " deg, peak/mean "
                           << s.peak / s.mean);
            CHECK(off <= 15.0 + 1e-9);
            CHECK(s.peak / s.mean >= 2.0);
            // One-sided (Filip et al. 2021, Fig. 10): nothing comparable at φ0 + 180°.
            const std::size_t opposite = (s.argmax + g.nPhi_h() / 2) % g.nPhi_h();
            CHECK(s.peak >= 2.0 * c.anisotropic->values[g.anisoIndex(ih, opposite)]);
        }
    }
}

TEST_CASE("synth anisotropy: isotropic presets are azimuthally flat", "[synth]") {
    for (const auto& info : synthPresets()) {
        if (info.aligned) continue;
        for (std::uint64_t seed : {1u, 2u}) {
            const Coating c = slices(info.name, 32, seed);
            double worst = 1.0;
            for (std::size_t ih = 0; ih < c.grid.nTheta_h(); ++ih) {
                const AzimuthStats s = azimuthStats(c, ih);
                worst = std::max(worst, s.peak / s.min);
            }
            INFO(info.name << " seed " << seed << ": worst max/min over phi_h " << worst);
            CHECK(worst < 1.25);
        }
    }
}

TEST_CASE("synth anisotropy: two-sided alignment lights both azimuths", "[synth]") {
    SynthParams p = synthPreset("aligned-silver");
    p.symmetry = AlignmentSymmetry::TwoSided;
    p.alignmentAzimuthDeg = 60.0;
    SynthOptions o;
    o.sizePx = 32;
    const Coating c = synthesizeCoating(p, "axial", o);
    const auto& g = c.grid;
    const std::size_t ia = 4, i0 = 4, i1 = 16;  // θh 20°; φh 60° and 240°
    const double a = c.anisotropic->values[g.anisoIndex(ia, i0)], b = c.anisotropic->values[g.anisoIndex(ia, i1)];
    const AzimuthStats s = azimuthStats(c, ia);
    INFO("phi 60: " << a << ", phi 240: " << b << ", mean " << s.mean);
    CHECK(std::min(a, b) / std::max(a, b) > 0.7);
    CHECK(std::min(a, b) > 2.0 * s.mean * 0.75);
}

// ---- slices ---------------------------------------------------------------------------------

TEST_CASE("synth slices: characteristic slice at phi*, agreement with the full set", "[synth]") {
    SynthOptions o;
    o.sizePx = 24;
    o.full = true;
    o.grid = AngularGrid::uniformDeg(8, 10, 3, 30, 12, 30, 90);
    const Coating c = synthesizeCoating(synthPreset("aligned-gold"), "gold", o);
    REQUIRE(c.anisotropic);
    REQUIRE(c.characteristic);
    REQUIRE(c.full);
    CHECK_NOTHROW(c.validate());
    const AngularGrid& g = c.grid;
    CHECK(c.full->images.size() == 8 * 3 * 12);
    CHECK(c.tileWidthPx == 24);
    CHECK(c.provenance.at("seed") == 1);
    CHECK(c.provenance.at("params") == synthPreset("aligned-gold").toJson());

    // φ* is the framework's default rule (log-median) applied to the anisotropic slice.
    const std::size_t star = characteristicAzimuthIndex(g, c.anisotropic->values, AzimuthRule::LogMedian);
    CHECK(c.characteristic->phi_h == g.phi_h[star]);
    CHECK(c.provenance.at("phiStarRule") == "log-median");
    // The paper's rule stays selectable; on this aligned coating it picks another azimuth.
    SynthOptions paper = o;
    paper.full = false;
    paper.azimuthRule = AzimuthRule::LogMean;
    const Coating cp = synthesizeCoating(synthPreset("aligned-gold"), "gold", paper);
    const std::size_t starPaper = characteristicAzimuthIndex(g, cp.anisotropic->values, AzimuthRule::LogMean);
    CHECK(cp.characteristic->phi_h == g.phi_h[starPaper]);
    CHECK(cp.provenance.at("phiStarRule") == "log-mean");
    CHECK(cp.anisotropic->values == c.anisotropic->values);  // phase 1 does not depend on the rule
    INFO("log-median " << radToDeg(g.phi_h[star]) << " deg, log-mean " << radToDeg(g.phi_h[starPaper]) << " deg");
    CHECK(starPaper != star);
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < g.nTheta_d(); ++id) {
            // The full set at φ* is the characteristic slice, so are its spatial averages.
            const Image& ch = c.characteristic->images[g.charIndex(ih, id)];
            const Image& fu = c.full->images[g.fullIndex(ih, id, star)];
            CHECK(ch == fu);
            CHECK(meanLuminance(ch) == meanLuminance(fu));
        }
    // The anisotropic slice is the mean luminance of the full set at θd = 0.
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip)
            CHECK(c.anisotropic->values[g.anisoIndex(ih, ip)] == meanLuminance(c.full->images[g.fullIndex(ih, 0, ip)]));
    // And a full-set image equals a fresh evaluation of the model at its angles.
    const FlakeCoatingModel m(synthPreset("aligned-gold"), 24, 24, 42.0, 1);
    CHECK(c.full->images[g.fullIndex(5, 2, 7)] ==
          m.renderImage(HalfDiff{g.theta_h[5], g.phi_h[7], g.theta_d[2], g.phi_d}));
}

TEST_CASE("synth slices: saved coating loads back and validates", "[synth]") {
    test::TempDir dir("synth");
    SynthOptions o;
    o.sizePx = 16;
    const Coating c = synthesizeCoating(synthPreset("silver-fine"), "silver-fine", o);
    saveCoating(c, dir / "c");
    CHECK(validateDataset(dir / "c").empty());
    const Coating back = loadCoating(dir / "c");
    CHECK(back.characteristic->images.size() == 18 * 5);
    CHECK(back.anisotropic->values.size() == 18 * 24);
    CHECK(back.characteristic->phi_h == Approx(c.characteristic->phi_h));
}
