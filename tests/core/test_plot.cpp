// The plotting module: the bitmap font, ticks, heat maps, charts, composition and PNG output.
#include <catch2/catch.hpp>

#include <set>
#include <string>

#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/plot/plot.h"
#include "support/temp_dir.h"

using namespace anicoat;
using namespace anicoat::plot;

namespace {

// The glyph of one character as a 5×7 bit string.
std::string glyphBits(const std::string& ch) {
    Canvas cv(5, 7, kWhite);
    cv.setFace(Face::Bitmap);
    cv.text(0, 0, ch, kBlack);
    std::string bits;
    for (int y = 0; y < 7; ++y)
        for (int x = 0; x < 5; ++x) bits += cv.image().at(x, y, 0) < 0.5f ? '1' : '0';
    return bits;
}

bool near(Rgb a, float r, float g, float b, float tol = 0.02f) {
    return std::abs(a.r - r) < tol && std::abs(a.g - g) < tol && std::abs(a.b - b) < tol;
}

Rgb at(const Image& im, int x, int y) { return {im.at(x, y, 0), im.at(x, y, 1), im.at(x, y, 2)}; }

}  // namespace

TEST_CASE("the bitmap font has a distinct glyph for every printable character", "[plot]") {
    std::set<std::string> seen;
    for (char c = 33; c < 127; ++c) {
        const std::string bits = glyphBits(std::string(1, c));
        INFO("character '" << c << "'");
        CHECK(bits.find('1') != std::string::npos);
        CHECK(seen.insert(bits).second);
    }
    for (const char* greek : {"θ", "φ", "°", "σ", "μ", "ρ", "Δ"}) {
        INFO(greek);
        CHECK(glyphBits(greek) != glyphBits("?"));
    }
    CHECK(glyphBits(" ").find('1') == std::string::npos);
    CHECK(textWidth("AB", 1, Face::Bitmap) == 11);
    CHECK(textWidth("θh", 2, Face::Bitmap) == 22);
    CHECK(textWidth("ρ̃", 1, Face::Bitmap) == textWidth("ρ", 1, Face::Bitmap));  // the combining tilde takes no width
    // Text stays inside its box: nothing drawn right of textWidth or below textHeight.
    Canvas cv(40, 20, kWhite);
    cv.setFace(Face::Bitmap);
    cv.text(2, 3, "W8", kBlack);
    for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 40; ++x) {
            const bool inBox = x >= 2 && x < 2 + textWidth("W8", 1, Face::Bitmap) && y >= 3 && y < 3 + textHeight();
            if (!inBox) CHECK(cv.image().at(x, y, 0) == 1.0f);
        }
}

namespace {
// Rows [y0, y1) of a canvas holding any ink (a channel below 0.9).
bool inkInRows(const Canvas& cv, int y0, int y1) {
    for (int y = std::max(0, y0); y < std::min(cv.height(), y1); ++y)
        for (int x = 0; x < cv.width(); ++x)
            if (cv.image().at(x, y, 0) < 0.9f) return true;
    return false;
}
}  // namespace

TEST_CASE("the Sans face is DejaVu through FreeType: descenders, accents, Greek", "[plot]") {
    // scripts/install-deps.sh installs fonts-dejavu-core; without it the fallback is the bitmap.
    REQUIRE(sansAvailable());
    auto drawn = [](const std::string& s) {
        Canvas cv(120, 30, kWhite);
        cv.text(4, 8, s, kBlack, 1);
        return cv;
    };
    // Caps sit in [8, 15); only descenders reach below the baseline, only accents above the caps.
    CHECK_FALSE(inkInRows(drawn("HEAD"), 16, 30));
    CHECK(inkInRows(drawn("gjpqy"), 16, 30));
    CHECK_FALSE(inkInRows(drawn("HEAD"), 0, 7));
    CHECK(inkInRows(drawn("ÉÀ"), 0, 7));
    // Proportional, with Greek glyphs of their own (not the missing-glyph box).
    CHECK(textWidth("iiii") < textWidth("WWWW"));
    CHECK(textWidth("θφσμρΔ") > 0);
    Canvas a(40, 30, kWhite), b(40, 30, kWhite);
    a.text(2, 8, "θ", kBlack);
    b.text(2, 8, "\u2FFF", kBlack);  // an unassigned code point draws the .notdef box
    CHECK_FALSE(a.image() == b.image());
    // Anti-aliased: intermediate grey levels.
    bool grey = false;
    const Canvas word = drawn("Anisotropy");  // named: a range-for over a temporary's member dangles
    for (float v : word.image().values()) grey = grey || (v > 0.1f && v < 0.9f);
    CHECK(grey);
}

TEST_CASE("composeGrid never leaves an empty margin for a long title", "[plot]") {
    const Image panel(100, 80, 3, 0.3f);
    const Image fig = composeGrid({panel, panel}, 2, 12, std::string(300, 'M'));
    CHECK(fig.width() == 12 + 100 + 12 + 100 + 12);
    // The panels fill the width: the column right of the second panel is the gap only.
    CHECK(fig.at(fig.width() - 13, fig.height() - 13, 0) == Approx(0.3f));
}

TEST_CASE("labelPanel writes a label into the image, colorScale draws its ramp", "[plot]") {
    Image img(200, 100, 3, 0.5f);
    labelPanel(img, "(a) reference");
    CHECK(img.at(1, 1, 0) < 0.2f);      // the dark box
    CHECK(img.at(150, 80, 0) == 0.5f);  // the rest untouched
    const Image s = colorScale(400, ColorMap::Viridis, 0.0, 0.25, "scale");
    CHECK(s.width() == 400);
    const Rgb lo = mapColor(ColorMap::Viridis, 0.0);
    bool foundLo = false;
    for (int x = 0; x < 60; ++x) foundLo = foundLo || near(at(s, x, 10), lo.r, lo.g, lo.b);
    CHECK(foundLo);
}

TEST_CASE("ticks are round numbers covering the range", "[plot]") {
    const auto t = niceTicks(0.0, 85.0, 5);
    REQUIRE(t.size() >= 4);
    CHECK(t.front() == 0.0);
    CHECK(t.back() <= 85.0);
    CHECK(t[1] - t[0] == Approx(20.0));
    const auto u = niceTicks(-0.12, 0.12, 4);
    CHECK(std::find(u.begin(), u.end(), 0.0) != u.end());
    CHECK(formatTick(0.05, 0.05) == "0.05");
    CHECK(formatTick(20.0, 20.0) == "20");
    CHECK(formatTick(2.5, 2.5) == "2.5");
}

TEST_CASE("a heat map colours its cells with the colour map and draws a colour bar", "[plot]") {
    HeatMap h;
    h.rows = 2;
    h.cols = 2;
    h.values = {0.0, 1.0, 1.0, 0.0};
    h.xFirst = 0;
    h.xLast = 10;
    h.yFirst = 0;
    h.yLast = 5;
    const Image im = renderHeatMap(h, 300, 240);
    CHECK(im.width() == 300);
    CHECK(im.height() == 240);
    const Rgb lo = mapColor(ColorMap::Viridis, 0.0), hi = mapColor(ColorMap::Viridis, 1.0);
    // Count pixels of each end colour: the two cells of each value (and the bar's ends).
    int nLo = 0, nHi = 0;
    for (int y = 0; y < im.height(); ++y)
        for (int x = 0; x < im.width(); ++x) {
            const Rgb c = at(im, x, y);
            nLo += near(c, lo.r, lo.g, lo.b, 0.004f);
            nHi += near(c, hi.r, hi.g, hi.b, 0.004f);
        }
    CHECK(nLo > 2000);
    CHECK(nHi > 2000);
    CHECK(std::abs(nLo - nHi) < nLo / 10);
    // The diverging map is white-ish at zero and blue / red at the ends.
    CHECK(near(mapColor(ColorMap::Diverging, 0.5), 0.97f, 0.97f, 0.97f));
    CHECK(mapColor(ColorMap::Diverging, 0.0).b > 0.7f);
    CHECK(mapColor(ColorMap::Diverging, 1.0).r > 0.7f);

    h.values.pop_back();
    CHECK_THROWS_AS(renderHeatMap(h, 300, 240), ValueError);
}

TEST_CASE("a chart draws points where the data are and leaves non-positive values off a log axis", "[plot]") {
    LineChart c;
    c.legend = false;
    Series s;
    s.style = SeriesStyle::Points;
    s.color = {1.f, 0.f, 0.f};
    s.x = {0.0, 10.0};
    s.y = {0.0, 10.0};
    c.series.push_back(s);
    c.xMin = c.yMin = 0;
    c.xMax = c.yMax = 10;
    const Image im = renderLineChart(c, 200, 160);
    auto red = [&](int x, int y) { return near(at(im, x, y), 1.f, 0.f, 0.f); };
    // Plot frame: x0 = 64, x1 = width − 16, y0 = 8, y1 = height − 40 (see renderLineChart).
    CHECK(red(64, 119));  // (0, 0) at the bottom left
    CHECK(red(183, 8));   // (10, 10) at the top right
    CHECK_FALSE(red(120, 60));

    LineChart logc;
    logc.logY = true;
    Series t;
    t.x = {0, 1, 2};
    t.y = {-1.0, 10.0, 100.0};
    logc.series.push_back(t);
    CHECK_NOTHROW(renderLineChart(logc, 200, 160));
    Series bad;
    bad.x = {1, 2};
    bad.y = {1};
    logc.series.push_back(bad);
    CHECK_THROWS_AS(renderLineChart(logc, 200, 160), ValueError);
}

TEST_CASE("panels compose into one figure saved as PNG", "[plot]") {
    const Image a = Canvas(100, 50, {1.f, 0.f, 0.f}).image();
    const Image b = Canvas(60, 80, {0.f, 0.f, 1.f}).image();
    const Image g = composeGrid({a, b, a}, 2, 10);
    CHECK(g.width() == 10 + 100 + 10 + 60 + 10);
    CHECK(g.height() == 10 + 80 + 10 + 50 + 10);
    CHECK(near(at(g, 15, 15), 1.f, 0.f, 0.f));
    CHECK(near(at(g, 125, 85), 0.f, 0.f, 1.f));
    test::TempDir dir("plot");
    savePng(dir / "fig.png", g);
    const Image back = readImage(dir / "fig.png");
    CHECK(back.width() == g.width());
    CHECK(back.height() == g.height());
    CHECK(back.at(15, 15, 0) == Approx(1.0f));
}
