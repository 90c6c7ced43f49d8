// Framework steps on small hand-made data: averaging, composition identities, shift table
// (exactness at φ*, ties, capped cells, the literal variant), baselines and bad inputs.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/framework/averaging.h"
#include "anicoat/core/framework/baselines.h"
#include "anicoat/core/framework/composition.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/framework/shift_table.h"

using namespace anicoat;

namespace {

// A tiny coating: 4 θh × 2 θd × 3 φh, 4×4 px tiles. Characteristic image (ih, id) is a fixed
// sparkle pattern times a gain that falls with θh; the slice sits at φh index 1.
Coating tinyCoating() {
    Coating c;
    c.name = "tiny";
    c.grid = AngularGrid::uniformDeg(4, 10, 2, 30, 3, 120, 90);
    c.tileWidthPx = c.tileHeightPx = 4;
    CharacteristicSlice s;
    s.phi_h = c.grid.phi_h[1];
    const double gains[4][2] = {{8.0, 6.0}, {4.0, 3.0}, {2.0, 1.5}, {1.0, 0.75}};
    for (std::size_t ih = 0; ih < 4; ++ih)
        for (std::size_t id = 0; id < 2; ++id) {
            Image im(4, 4, 3);
            for (int y = 0; y < 4; ++y)
                for (int x = 0; x < 4; ++x) {
                    const float p = ((x + y + int(ih)) % 4 == 0) ? 4.0f : 0.5f;  // 4 sparkles, moving with θh
                    im.at(x, y, 0) = float(gains[ih][id]) * p;
                    im.at(x, y, 1) = float(gains[ih][id]) * p * 0.9f;
                    im.at(x, y, 2) = float(gains[ih][id]) * p * 0.8f;
                }
            s.images.push_back(im);
        }
    c.characteristic = s;
    // B_A consistent with B_C at φ* = index 1: B_A(θh, φ*) = B_C(θh, θd = 0).
    std::vector<double> bc = characteristicBrdf(c);
    AnisotropicSlice a;
    a.values.resize(c.grid.nTheta_h() * c.grid.nPhi_h());
    const double mod[3] = {2.5, 1.0, 0.5};  // φh 0 brighter, φh 240 dimmer than φ*
    for (std::size_t ih = 0; ih < 4; ++ih)
        for (std::size_t ip = 0; ip < 3; ++ip)
            a.values[c.grid.anisoIndex(ih, ip)] = bc[c.grid.charIndex(ih, 0)] * mod[ip];
    c.anisotropic = a;
    return c;
}

}  // namespace

TEST_CASE("averaging gives the Rec.709 luminance of the mean RGB", "[framework]") {
    const Coating c = tinyCoating();
    const auto bc = characteristicBrdf(c);
    const auto rgb = characteristicBrdfRgb(c);
    REQUIRE(bc.size() == 8);
    for (std::size_t i = 0; i < bc.size(); ++i) {
        CHECK(bc[i] == Approx(luminance709(rgb[i][0], rgb[i][1], rgb[i][2])).epsilon(1e-12));
        CHECK(rgb[i][1] == Approx(0.9 * rgb[i][0]).epsilon(1e-6));
    }
    CHECK(bc[c.grid.charIndex(0, 0)] == Approx(8.0 * bc[c.grid.charIndex(3, 0)]).epsilon(1e-6));
    CHECK(characteristicPhiIndex(c) == 1);
    CHECK(anisotropicBrdf(c) == c.anisotropic->values);
}

TEST_CASE("missing slices and mismatched grids are clear errors", "[framework][errors]") {
    Coating c = tinyCoating();
    Coating noChar = c;
    noChar.characteristic.reset();
    CHECK_THROWS_WITH(characteristicBrdf(noChar), Catch::Contains("no characteristic slice"));
    CHECK_THROWS_AS(isotropicBaseline(noChar), FormatError);
    Coating noAniso = c;
    noAniso.anisotropic.reset();
    CHECK_THROWS_WITH(anisotropicBrdf(noAniso), Catch::Contains("no anisotropic slice"));
    CHECK_THROWS_WITH(fullBrdf(c), Catch::Contains("no full reference set"));
    Coating shortChar = c;
    shortChar.characteristic->images.pop_back();
    CHECK_THROWS_WITH(characteristicBrdf(shortChar), Catch::Contains("holds 7 images, its grid needs 8"));
    Coating offGrid = c;
    offGrid.characteristic->phi_h = degToRad(7.0);
    CHECK_THROWS_WITH(characteristicPhiIndex(offGrid), Catch::Contains("not a phi_h value"));

    const auto bc = characteristicBrdf(c);
    const auto ba = anisotropicBrdf(c);
    const AngularGrid other = AngularGrid::uniformDeg(4, 10, 2, 30, 4, 90, 90);
    CHECK_THROWS_WITH(composeBrdf(other, bc, ba, 1), Catch::Contains("B_A has 12 values, the grid needs 16"));
    CHECK_THROWS_WITH(composeBrdf(c.grid, bc, ba, 3), Catch::Contains("outside the 3 phi_h values"));
    const auto b = composeBrdf(c.grid, bc, ba, 1);
    CHECK_THROWS_WITH(buildShiftTable(other, bc, b), Catch::Contains("the grid needs 32"));
}

TEST_CASE("NaN, negative and zero BRDF values are clear errors", "[framework][errors]") {
    const Coating c = tinyCoating();
    auto bc = characteristicBrdf(c);
    auto ba = anisotropicBrdf(c);
    auto nanBa = ba;
    nanBa[5] = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_WITH(composeBrdf(c.grid, bc, nanBa, 1), Catch::Contains("at index 5 is NaN, infinite or negative"));
    auto negBc = bc;
    negBc[2] = -1.0;
    CHECK_THROWS_AS(composeBrdf(c.grid, negBc, ba, 1), ValueError);
    std::vector<double> zeroBa(ba.size(), 0.0);
    CHECK_THROWS_WITH(composeBrdf(c.grid, bc, zeroBa, 1), Catch::Contains("zero everywhere"));
    // A black θd column of B_C cannot supply a positive target.
    auto b = composeBrdf(c.grid, bc, ba, 1);
    auto blackBc = bc;
    for (std::size_t ih = 0; ih < 4; ++ih) blackBc[c.grid.charIndex(ih, 1)] = 0.0;
    CHECK_THROWS_WITH(buildShiftTable(c.grid, blackBc, b), Catch::Contains("black at theta_d = 30"));
    auto nanB = b;
    nanB[7] = std::numeric_limits<double>::infinity();
    CHECK_THROWS_WITH(buildShiftTable(c.grid, bc, nanB), Catch::Contains("composed BRDF B: value inf at index 7"));
    Coating nanImage = c;
    nanImage.characteristic->images[3].at(0, 0, 1) = std::numeric_limits<float>::quiet_NaN();
    CHECK_THROWS_WITH(characteristicBrdf(nanImage), Catch::Contains("characteristic image 3"));
    ShiftOptions bad;
    bad.maxGain = 0.5;
    CHECK_THROWS_WITH(buildShiftTable(c.grid, bc, b, bad), Catch::Contains("maxGain"));
}

TEST_CASE("composition identities: B_C at phi*, B_A at theta_d = 0", "[framework][composition]") {
    const Coating c = tinyCoating();
    const auto bc = characteristicBrdf(c);
    const auto ba = anisotropicBrdf(c);
    const auto b = composeBrdf(c.grid, bc, ba, 1);
    const AngularGrid& g = c.grid;
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih) {
        for (std::size_t id = 0; id < g.nTheta_d(); ++id) CHECK(b[g.fullIndex(ih, id, 1)] == bc[g.charIndex(ih, id)]);
        for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip)
            CHECK(b[g.fullIndex(ih, 0, ip)] == Approx(ba[g.anisoIndex(ih, ip)]).epsilon(1e-12));
        // The row ratio carries over to every θd.
        CHECK(b[g.fullIndex(ih, 1, 0)] / b[g.fullIndex(ih, 1, 1)] == Approx(2.5));
    }
    CHECK(guardedCompositionRows(g, ba, 1) == 0);
    // A black φ* cell is guarded: finite values, and the row counts as guarded.
    auto ba0 = ba;
    ba0[g.anisoIndex(2, 1)] = 0.0;
    const auto bg = composeBrdf(g, bc, ba0, 1);
    for (double v : bg) CHECK(std::isfinite(v));
    CHECK(guardedCompositionRows(g, ba0, 1) == 1);
}

TEST_CASE("shifting reproduces the characteristic slice exactly at phi*", "[framework][shift]") {
    const Coating c = tinyCoating();
    const auto bc = characteristicBrdf(c);
    const auto b = composeBrdf(c.grid, bc, anisotropicBrdf(c), 1);
    const ShiftTable t = buildShiftTable(c.grid, bc, b);
    const FullSet f = materializeShift(*c.characteristic, t);
    const AngularGrid& g = c.grid;
    REQUIRE(f.images.size() == 24);
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < g.nTheta_d(); ++id) {
            const std::size_t cell = g.fullIndex(ih, id, 1);
            CHECK(t.source[cell] == ih);
            CHECK(t.scale[cell] == 1.0f);
            CHECK(f.images[cell] == c.characteristic->images[g.charIndex(ih, id)]);
        }
}

TEST_CASE("shift picks the closest brighter source over all theta_h and scales to the target", "[framework][shift]") {
    const Coating c = tinyCoating();
    const auto bc = characteristicBrdf(c);
    const auto b = composeBrdf(c.grid, bc, anisotropicBrdf(c), 1);
    const ShiftTable t = buildShiftTable(c.grid, bc, b);
    const FullSet f = materializeShift(*c.characteristic, t);
    const AngularGrid& g = c.grid;
    for (std::size_t cell = 0; cell < t.size(); ++cell) {
        const std::size_t ci = cell / g.nPhi_h(), id = ci % g.nTheta_d();
        const double src = bc[g.charIndex(t.source[cell], id)];
        // The materialized image has the target luminance unless the cell is capped.
        const double y = meanLuminance(f.images[cell]);
        if (src >= b[cell]) {
            CHECK(y == Approx(b[cell]).epsilon(1e-5));
            // No other source lies between target and chosen source.
            for (std::size_t i = 0; i < g.nTheta_h(); ++i) {
                const double v = bc[g.charIndex(i, id)];
                CHECK_FALSE((v >= b[cell] && v < src));
            }
        }
    }
    // φh 0 is 2.5× brighter than φ*: θh index 2 (gain 2, target 5) takes θh index 0 (gain 8),
    // index 3 (target 2.5) takes index 1 (gain 4); both at s = 0.625.
    const std::size_t cell = g.fullIndex(2, 0, 0);
    CHECK(t.source[cell] == 0);
    CHECK(t.scale[cell] == Approx(0.625));
    CHECK(t.source[g.fullIndex(3, 1, 0)] == 1);
    CHECK(t.scale[g.fullIndex(3, 1, 0)] == Approx(0.625));
    // φh 240 is 2× dimmer: θh index 1 takes index 2 (above iT) at s = 1 (gains halve per row).
    const std::size_t dim = g.fullIndex(1, 0, 2);
    CHECK(t.source[dim] == 2);
    CHECK(t.scale[dim] == Approx(1.0).epsilon(0.05));
    // θh 0 at φh 0 wants 2.5× the brightest image: capped at s = 2.5 (below maxGain).
    CHECK(t.source[g.fullIndex(0, 0, 0)] == 0);
    CHECK(t.scale[g.fullIndex(0, 0, 0)] == Approx(2.5));
    CHECK(t.cappedCells == 4);  // θh 0 and 1 at φh 0, both θd: targets above B_C(0)
    CHECK(t.gainLimitedCells == 0);
}

TEST_CASE("ties go to the index nearest the target, then the lower one", "[framework][shift]") {
    const AngularGrid g = AngularGrid::uniformDeg(5, 10, 1, 15, 1, 15, 90);
    const std::vector<double> bc = {3.0, 2.0, 1.0, 2.0, 2.0};
    std::vector<double> b = {1.5, 1.5, 1.5, 1.5, 1.5};
    const ShiftTable t = buildShiftTable(g, bc, b);
    // Closest value ≥ 1.5 is 2.0 at indices 1, 3, 4.
    CHECK(t.source[0] == 1);
    CHECK(t.source[1] == 1);
    CHECK(t.source[2] == 1);  // 1 and 3 are equally near 2: the lower wins
    CHECK(t.source[3] == 3);
    CHECK(t.source[4] == 4);
    for (float s : t.scale) CHECK(s == Approx(0.75f));
    CHECK(t.cappedCells == 0);
}

TEST_CASE("the gain cap limits targets brighter than every source", "[framework][shift]") {
    const AngularGrid g = AngularGrid::uniformDeg(3, 10, 1, 15, 1, 15, 90);
    const std::vector<double> bc = {2.0, 1.0, 0.5};
    const std::vector<double> b = {20.0, 3.0, 0.1};
    ShiftOptions o;
    o.maxGain = 4.0;
    const ShiftTable t = buildShiftTable(g, bc, b, o);
    CHECK(t.source[0] == 0);
    CHECK(t.scale[0] == 4.0f);  // wanted 10
    CHECK(t.source[1] == 0);
    CHECK(t.scale[1] == 1.5f);
    CHECK(t.source[2] == 2);
    CHECK(t.scale[2] == Approx(0.2f));
    CHECK(t.cappedCells == 2);
    CHECK(t.gainLimitedCells == 1);
}

TEST_CASE("the literal variant searches only below the target index", "[framework][shift]") {
    const AngularGrid g = AngularGrid::uniformDeg(4, 10, 1, 15, 1, 15, 90);
    const std::vector<double> bc = {8.0, 4.0, 2.0, 1.0};
    const std::vector<double> b = {8.0, 1.0, 3.0, 1.0};
    ShiftOptions o;
    o.search = ShiftSearch::BelowOnly;
    const ShiftTable lit = buildShiftTable(g, bc, b, o);
    CHECK(lit.source[0] == 0);  // nothing below row 0: it keeps its own image
    CHECK(lit.scale[0] == 1.0f);
    CHECK(lit.source[1] == 0);  // only index 0 is below 1
    CHECK(lit.scale[1] == Approx(1.0 / 8.0));
    CHECK(lit.source[2] == 1);
    CHECK(lit.source[3] == 2);  // 2 is the closest value ≥ 1 below index 3
    CHECK(lit.cappedCells == 0);
    const ShiftTable near = buildShiftTable(g, bc, b);
    CHECK(near.source[1] == 3);  // B_C(3) = 1 equals the target exactly
    CHECK(near.source[3] == 3);
    CHECK(near.scale[3] == 1.0f);
}

TEST_CASE("baselines: isotropic replication and image weighting", "[framework][baselines]") {
    const Coating c = tinyCoating();
    const auto bc = characteristicBrdf(c);
    const auto b = composeBrdf(c.grid, bc, anisotropicBrdf(c), 1);
    const AngularGrid& g = c.grid;
    const FullSet iso = isotropicBaseline(c);
    const FullSet w = weightingBaseline(c, b);
    REQUIRE(iso.images.size() == 24);
    REQUIRE(w.images.size() == 24);
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < g.nTheta_d(); ++id)
            for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip) {
                const std::size_t cell = g.fullIndex(ih, id, ip);
                CHECK(iso.images[cell] == c.characteristic->images[g.charIndex(ih, id)]);
                CHECK(meanLuminance(w.images[cell]) == Approx(b[cell]).epsilon(1e-5));
                // Weighting keeps the source pattern of its own θh (it never moves images).
                const Image& src = c.characteristic->images[g.charIndex(ih, id)];
                CHECK(w.images[cell].at(1, 2, 0) / w.images[cell].at(0, 0, 0) ==
                      Approx(src.at(1, 2, 0) / src.at(0, 0, 0)));
            }
    CHECK_THROWS_AS(weightingBaseline(c, std::vector<double>(5, 1.0)), ValueError);
}

TEST_CASE("materializing into an existing set gives the same images", "[framework][shift]") {
    const Coating c = tinyCoating();
    const auto bc = characteristicBrdf(c);
    const auto b = composeBrdf(c.grid, bc, anisotropicBrdf(c), 1);
    const ShiftTable t = buildShiftTable(c.grid, bc, b);
    const FullSet fresh = materializeShift(*c.characteristic, t);
    // Start from a set of other content (and one image of another shape) and overwrite it.
    FullSet reused = isotropicBaseline(c);
    reused.images[5] = Image(2, 2, 3, 9.0f);
    materializeShiftInto(*c.characteristic, t, reused);
    REQUIRE(reused.images.size() == fresh.images.size());
    for (std::size_t i = 0; i < fresh.images.size(); ++i) CHECK(reused.images[i] == fresh.images[i]);
    ShiftTable broken = t;
    broken.scale.pop_back();
    CHECK_THROWS_AS(materializeShift(*c.characteristic, broken), FormatError);
}

TEST_CASE("the own-image tolerance keeps slightly brighter targets on their own image", "[framework][shift]") {
    const AngularGrid g = AngularGrid::uniformDeg(3, 10, 1, 15, 1, 15, 90);
    const std::vector<double> bc = {8.0, 2.0, 1.0};
    const std::vector<double> b = {8.0, 2.4, 1.5};  // rows 1 and 2 need 1.2x and 1.5x
    const ShiftTable paper = buildShiftTable(g, bc, b);
    CHECK(paper.source[1] == 0);  // the paper's rule jumps to the 4x brighter image
    CHECK(paper.scale[1] == Approx(0.3f));
    ShiftOptions o;
    o.ownGainTolerance = 1.25;
    const ShiftTable tol = buildShiftTable(g, bc, b, o);
    CHECK(tol.source[1] == 1);
    CHECK(tol.scale[1] == Approx(1.2f));
    CHECK(tol.source[2] == 1);  // 1.5x is beyond the tolerance: closest brighter, row 1
    CHECK(tol.scale[2] == Approx(0.75f));
    CHECK(tol.cappedCells == 0);
    o.ownGainTolerance = 0.9;
    CHECK_THROWS_WITH(buildShiftTable(g, bc, b, o), Catch::Contains("ownGainTolerance"));
}

TEST_CASE("reference isotropic baseline picks the subspace closest to the mean", "[framework][baselines]") {
    Coating c = tinyCoating();
    const AngularGrid& g = c.grid;
    // Full set: the φh subspaces carry gains 3, 1.5 and 0.5 (mean 1.67 → φh index 1 is closest).
    const double gain[3] = {3.0, 1.5, 0.5};
    FullSet full;
    full.images.resize(g.nTheta_h() * g.nTheta_d() * g.nPhi_h());
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < g.nTheta_d(); ++id)
            for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip) {
                Image im = c.characteristic->images[g.charIndex(ih, id)];
                for (float& v : im.values()) v *= float(gain[ip]);
                full.images[g.fullIndex(ih, id, ip)] = im;
            }
    c.full = full;
    const auto b = fullBrdf(c);
    const auto bc = characteristicBrdf(c);
    CHECK(b[g.fullIndex(2, 1, 0)] == Approx(3.0 * bc[g.charIndex(2, 1)]).epsilon(1e-6));
    CHECK(fullBrdfRgb(c)[g.fullIndex(1, 0, 2)][0] == Approx(0.5 * characteristicBrdfRgb(c)[g.charIndex(1, 0)][0]));
    CHECK(referenceIsotropicIndex(c) == 1);
    const FullSet iso = referenceIsotropicBaseline(c);
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip)
            CHECK(iso.images[g.fullIndex(ih, 1, ip)] == full.images[g.fullIndex(ih, 1, 1)]);
    Coating shortFull = c;
    shortFull.full->images.pop_back();
    CHECK_THROWS_WITH(fullBrdf(shortFull), Catch::Contains("full set holds 23 images"));
}

TEST_CASE("half-float tiles materialize as the float path on half-rounded tiles", "[framework][shift][half]") {
    Coating c = tinyCoating();
    // Values that are not halves (so the rounding is exercised): 1 + 1e-4 is 2^-14 above 1.
    for (Image& im : c.characteristic->images)
        for (float& v : im.values()) v *= 1.0001f;
    const auto bc = characteristicBrdf(c);
    ShiftTable t = buildShiftTable(c.grid, bc, composeBrdf(c.grid, bc, anisotropicBrdf(c), 1));
    const std::vector<HalfTile> half = toHalfTiles(*c.characteristic);
    REQUIRE(half.size() == c.characteristic->images.size());
    // The rounded slice as floats, and the accuracy of the rounding.
    CharacteristicSlice rounded = *c.characteristic;
    double worst = 0.0;
    for (std::size_t i = 0; i < half.size(); ++i) {
        rounded.images[i] = toImage(half[i]);
        for (std::size_t k = 0; k < rounded.images[i].values().size(); ++k) {
            const double a = c.characteristic->images[i].values()[k], b = rounded.images[i].values()[k];
            worst = std::max(worst, std::abs(a - b) / a);
        }
    }
    CHECK(worst <= std::ldexp(1.0, -11));
    CHECK(worst > 0.0);
    for (bool colour : {false, true}) {
        if (colour) colourTrueGains(t, characteristicBrdfRgb(c));
        INFO("colour-true " << colour);
        const FullSet expect = materializeShift(rounded, t);
        FullSet fromHalf;
        materializeShiftInto(half, t, fromHalf);
        std::vector<HalfTile> halfSet;
        materializeShiftInto(half, t, halfSet);
        REQUIRE(fromHalf.images.size() == expect.images.size());
        REQUIRE(halfSet.size() == expect.images.size());
        std::size_t same = 0, sameHalf = 0;
        for (std::size_t i = 0; i < expect.images.size(); ++i) {
            same += fromHalf.images[i] == expect.images[i];
            // Half output = the float set rounded to half, as writing it to a half EXR stores.
            sameHalf += toImage(halfSet[i]) == toImage(toHalfTile(expect.images[i]));
        }
        CHECK(same == expect.images.size());
        CHECK(sameHalf == expect.images.size());
    }
    std::vector<HalfTile> bad = half;
    bad.pop_back();
    FullSet out;
    CHECK_THROWS_AS(materializeShiftInto(bad, t, out), FormatError);
}
