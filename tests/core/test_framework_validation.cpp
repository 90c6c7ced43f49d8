// Low-frequency removal, the comparison metrics and the one-call reconstruction on hand-made
// tiles.
#include <catch2/catch.hpp>

#include <cmath>
#include <nlohmann/json.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/framework/averaging.h"
#include "anicoat/core/dataset/compare.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/framework/lowfreq.h"
#include "anicoat/core/framework/reconstruct.h"

using namespace anicoat;

namespace {

// mean + a·cos(2π k1 x / N) + b·cos(2π k2 y / N) on an N × N RGB tile.
Image cosineTile(int n, double mean, double a, int k1, double b, int k2) {
    Image im(n, n, 3);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const double v = mean + a * std::cos(2 * kPi * k1 * x / n) + b * std::cos(2 * kPi * k2 * y / n);
            for (int c = 0; c < 3; ++c) im.at(x, y, c) = float(v * (1.0 - 0.1 * c));
        }
    return im;
}

// A deterministic speckle pattern in [0.5, 1.5].
Image speckle(int n, unsigned seed) {
    Image im(n, n, 3);
    unsigned s = seed * 2654435761u + 1u;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            s = s * 1664525u + 1013904223u;
            const float v = 0.5f + float(s >> 8) / float(1u << 24);
            for (int c = 0; c < 3; ++c) im.at(x, y, c) = v;
        }
    return im;
}

}  // namespace

TEST_CASE("low-frequency removal takes out the lowest frequencies and keeps mean and detail", "[framework][lowfreq]") {
    const int n = 32;
    Image im = cosineTile(n, 2.0, 0.5, 1, 0.3, 8);
    const double lowBefore = bandEnergy(im, 0.0, 2.0), highBefore = bandEnergy(im, 2.0, 1e9);
    const auto meanBefore = im.channelMeans();
    removeLowFrequencies(im, 2);
    const auto meanAfter = im.channelMeans();
    for (int c = 0; c < 3; ++c) CHECK(meanAfter[c] == Approx(meanBefore[c]).epsilon(1e-5));
    // The k = 1 cosine (energy a²/2 = 0.125 in luminance units) is gone, the k = 8 one stays.
    CHECK(lowBefore > 0.05);
    CHECK(bandEnergy(im, 0.0, 2.0) < 1e-8 * lowBefore + 1e-10);
    CHECK(bandEnergy(im, 2.0, 1e9) == Approx(highBefore).epsilon(1e-4));
    // Cut-off 0 is the identity; out-of-range cut-offs are errors naming the range.
    Image same = cosineTile(n, 2.0, 0.5, 1, 0.3, 8);
    const Image copy = same;
    removeLowFrequencies(same, 0);
    CHECK(same == copy);
    CHECK_THROWS_WITH(removeLowFrequencies(same, -1), Catch::Contains("must be in [0, 16)"));
    CHECK_THROWS_AS(removeLowFrequencies(same, 16), ValueError);
}

TEST_CASE("low-frequency removal stays non-negative and keeps the mean of a dark tile", "[framework][lowfreq]") {
    // A dark tile under a bright low-frequency cloud: taking the cloud out pushes the dark half
    // below zero, so the removal must clamp and rescale.
    Image im = cosineTile(16, 0.2, 0.19, 1, 0.0, 1);
    Image sp = speckle(16, 3);
    for (std::size_t k = 0; k < im.values().size(); ++k) im.data()[k] *= sp.data()[k];
    const auto before = im.channelMeans();
    removeLowFrequencies(im, 3);
    const auto after = im.channelMeans();
    for (float v : im.values()) CHECK(v >= 0.0f);
    for (int c = 0; c < 3; ++c) CHECK(after[c] == Approx(before[c]).epsilon(1e-5));
}

TEST_CASE("tiling shows less repetition after low-frequency removal", "[framework][lowfreq]") {
    // A speckle tile under a left-to-right cloud: the seam between two copies is a jump of the
    // cloud level. Its step (mean of the last column vs the first) shrinks with the removal.
    const int n = 32;
    Image im = speckle(n, 7);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x)
            for (int c = 0; c < 3; ++c) im.at(x, y, c) *= float(0.6 + 0.8 * x / double(n - 1));
    auto seam = [&](const Image& t) {
        double first = 0, last = 0;
        for (int y = 0; y < n; ++y)
            for (int k = 0; k < 4; ++k) {
                first += t.at(k, y, 1);
                last += t.at(n - 1 - k, y, 1);
            }
        return std::abs(last - first) / (first + last);
    };
    const double before = seam(im);
    removeLowFrequencies(im, 3);
    const double after = seam(im);
    // A ramp is a sawtooth on the periodic tile, harmonics ~1/k: removing k <= 3 takes out
    // (1 + 1/4 + 1/9) / (π²/6) = 83% of its energy, not all of the seam step.
    CHECK(before > 0.3);
    CHECK(after < 0.5 * before);
}

TEST_CASE("comparison metrics: identical, scaled and smoothed sets", "[framework][compare]") {
    const AngularGrid g = AngularGrid::uniformDeg(3, 10, 1, 15, 2, 180, 90);
    FullSet ref, same, scaled, smooth;
    for (std::size_t i = 0; i < 6; ++i) {
        Image a = speckle(16, unsigned(i));
        for (float& v : a.values()) v *= float(1 + i);
        ref.images.push_back(a);
        same.images.push_back(a);
        Image s = a;
        for (float& v : s.values()) v *= 1.1f;
        scaled.images.push_back(s);
        const double m = meanLuminance(a);
        smooth.images.push_back(Image(16, 16, 3, float(m)));
    }
    const ComparisonReport r0 = compareSets(g, same, ref);
    CHECK(r0.overall.meanRmse == 0.0);
    CHECK(r0.overall.meanRelativeBrdfError == 0.0);
    CHECK(r0.overall.medianSparkleFidelity == Approx(1.0));
    CHECK(r0.overall.fractionFidelityInBand == 1.0);
    const ComparisonReport r1 = compareSets(g, scaled, ref);
    CHECK(r1.overall.meanRelativeBrdfError == Approx(0.1).epsilon(1e-5));
    CHECK(r1.overall.medianSparkleFidelity == Approx(1.21).epsilon(1e-4));  // energy scales with s²
    const ComparisonReport r2 = compareSets(g, smooth, ref);
    CHECK(r2.overall.meanRelativeBrdfError < 1e-6);  // right BRDF ...
    CHECK(r2.overall.medianSparkleFidelity < 1e-6);  // ... but no sparkle at all
    CHECK(r2.overall.fractionFidelityInBand == 0.0);
    REQUIRE(r2.perTheta_h.size() == 3);
    CHECK(r2.perTheta_h[0].images == 2);
    CHECK(r2.nearSpecular.images == 4);  // θh 0 and 10
    CHECK(r2.offSpecular.images == 2);
    const nlohmann::json j = r1.toJson();
    CHECK(j["images"].size() == 6);
    CHECK(j["overall"]["mean_relative_brdf_error"].get<double>() == Approx(0.1).epsilon(1e-5));
    CHECK(j["per_theta_h"][2]["theta_h_deg"].get<double>() == Approx(20.0));
    // Mismatched sets are errors.
    FullSet shortSet = ref;
    shortSet.images.pop_back();
    CHECK_THROWS_WITH(compareSets(g, shortSet, ref), Catch::Contains("holds 5 images"));
    FullSet otherSize = ref;
    otherSize.images[2] = speckle(8, 1);
    CHECK_THROWS_WITH(compareSets(g, otherSize, ref), Catch::Contains("image 2 differs"));
}

TEST_CASE("difference images are 3x the absolute difference at the reference's exposure", "[framework][compare]") {
    Image ref(4, 4, 3, 2.0f), rec(4, 4, 3, 2.2f);
    const Image d = differenceImage(rec, ref);
    // Exposure 0.5 / 2 = 0.25: 3 · 0.2 · 0.25 = 0.15.
    CHECK(d.at(1, 1, 0) == Approx(0.15f));
    CHECK_THROWS_AS(differenceImage(Image(2, 2, 3), ref), FormatError);
}

TEST_CASE("reconstructCoating runs each method and records what it did", "[framework][reconstruct]") {
    Coating c;
    c.name = "r";
    c.grid = AngularGrid::uniformDeg(3, 10, 2, 30, 4, 90, 90);
    c.tileWidthPx = c.tileHeightPx = 16;
    CharacteristicSlice s;
    s.phi_h = c.grid.phi_h[2];
    for (std::size_t ih = 0; ih < 3; ++ih)
        for (std::size_t id = 0; id < 2; ++id) {
            Image im = speckle(16, unsigned(ih * 2 + id));
            for (float& v : im.values()) v *= float(4.0 / double(1 + ih) / double(1 + id));
            s.images.push_back(im);
        }
    c.characteristic = s;
    AnisotropicSlice a;
    const auto bc = characteristicBrdf(c);
    for (std::size_t ih = 0; ih < 3; ++ih)
        for (std::size_t ip = 0; ip < 4; ++ip) a.values.push_back(bc[c.grid.charIndex(ih, 0)] * (ip == 0 ? 1.8 : 1.0));
    c.anisotropic = a;

    for (const char* m : {"shift", "weight", "iso"}) {
        ReconstructOptions o;
        o.method = parseReconstructMethod(m);
        ReconstructSummary sum;
        const Coating r = reconstructCoating(c, o, &sum);
        REQUIRE(r.full);
        CHECK(r.full->images.size() == 24);
        CHECK(sum.phiStarIndex == 2);
        CHECK(r.provenance["reconstruction"]["method"] == m);
        CHECK_NOTHROW(r.validate());
        // Every method reproduces the characteristic slice at φ*.
        for (std::size_t ih = 0; ih < 3; ++ih)
            CHECK(r.full->images[c.grid.fullIndex(ih, 1, 2)] == c.characteristic->images[c.grid.charIndex(ih, 1)]);
    }
    ReconstructOptions lf;
    lf.lowFreqCutoff = 2;
    const Coating filtered = reconstructCoating(c, lf);
    CHECK(filtered.provenance["reconstruction"]["lowfreq_cutoff"] == 2);
    CHECK(characteristicBrdf(filtered)[3] == Approx(bc[3]).epsilon(1e-5));
    CHECK_FALSE(filtered.characteristic->images[3] == c.characteristic->images[3]);

    CHECK_THROWS_WITH(parseReconstructMethod("warp"), Catch::Contains("not one of shift, iso, weight"));
    CHECK_THROWS_WITH(parseShiftSearch("up"), Catch::Contains("not one of nearest, below"));

    // Another source's anisotropic slice: the θh and φh axes must agree.
    const AngularGrid other = AngularGrid::uniformDeg(3, 10, 5, 15, 8, 45, 90);
    CHECK_THROWS_WITH(withAnisotropy(c, a, other), Catch::Contains("phi_h axis"));
    const Coating moved = withAnisotropy(c, a, AngularGrid::uniformDeg(3, 10, 5, 15, 4, 90, 90));
    CHECK(moved.anisotropic->values == a.values);
}
