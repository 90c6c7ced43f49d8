// Colour-true shifting in the GL renderer: the per-channel gains of the shift table
// (RenderTable::channelGain) applied in surface_coating.frag as in the CPU reference, and the
// highlight of a gold coating keeping the reference's colour (llvmpipe).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "anicoat/core/geometry/mesh.h"
#include "anicoat/core/synth/synth.h"
#include "support/render_fixture.h"

using namespace anicoat;
using namespace anicoat::test;

namespace {

constexpr int kColourSize = 128;

const Coating& goldCoating() {
    static const Coating c = [] {
        SynthOptions o;
        o.sizePx = 32;
        o.seed = 7;
        o.full = true;  // the reference mode's tiles
        return synthesizeCoating(synthPreset("aligned-gold"), "aligned-gold", o);
    }();
    return c;
}

Image renderGl(const Coating& coating, RenderMode mode, const RenderTable* table, const ShadingSettings& s) {
    return test::renderGl(coating, mode, s, table, kColourSize);
}

// Red chromaticity r = R / (R + G + B) of the RGB summed over the masked pixels.
double redChromaticity(const Image& img, const std::vector<unsigned char>& mask) {
    double rgb[3] = {0.0, 0.0, 0.0};
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            if (mask[y * img.width() + x])
                for (int c = 0; c < 3; ++c) rgb[c] += img.at(x, y, c);
    return rgb[0] / (rgb[0] + rgb[1] + rgb[2]);
}

double luminance(const Image& img, int x, int y) {
    return 0.2126 * img.at(x, y, 0) + 0.7152 * img.at(x, y, 1) + 0.0722 * img.at(x, y, 2);
}

}  // namespace

TEST_CASE("GL and CPU agree on a colour-true shift table", "[gpu][colour]") {
    const Coating& c = goldCoating();
    const RenderTable table = modeTable(c, RenderMode::Shift, nullptr, true);
    REQUIRE(table.channelGain.size() == table.source.size());
    // The gains are not all 1 (else this would test nothing).
    double farthest = 0.0;
    for (const auto& g : table.channelGain)
        for (float x : g) farthest = std::max(farthest, std::abs(double(x) - 1.0));
    REQUIRE(farthest > 0.05);
    const RenderTable plainTable = modeTable(c, RenderMode::Shift);
    for (bool footprint : {true, false}) {
        ShadingSettings s = testSettings(0.004);
        s.footprintStatistics = footprint;
        const Image glImg = renderGl(c, RenderMode::Shift, &table, s);
        const CpuShadingData data(c, table);
        std::vector<unsigned char> coverage;
        const Image cpu = renderSphereCpu(data, s, kColourSize, kColourSize, &coverage);
        const auto mask = interior(coverage, kColourSize, kColourSize);
        const double d = meanRelativeDifference(glImg, cpu, &mask);
        // The same comparison with the plain table: what GL and CPU differ by on this coating
        // without gains.
        const Image glPlain = renderGl(c, RenderMode::Shift, &plainTable, s);
        const Image cpuPlain = renderSphereCpu(CpuShadingData(c, plainTable), s, kColourSize, kColourSize);
        const double dBase = meanRelativeDifference(glPlain, cpuPlain, &mask);
        // The plain table differs from the colour-true one by more than the agreement.
        const double dTables = meanRelativeDifference(cpuPlain, cpu, &mask);
        WARN("GL vs CPU colour-true shift" << (footprint ? "" : ", plain lookup") << ": " << d
                                           << "; plain table GL vs CPU " << dBase
                                           << "; plain vs colour-true table on the CPU " << dTables);
        CHECK(imageSum(cpu) > 1.0);
        // The gains add no disagreement of their own: within 5 % of the plain table's GL/CPU
        // difference (float vs double shading, derivatives, tessellation), and that within the
        // 2 % this 32 px, high-contrast coating gives (test_renderer.cpp's smooth fixture: 1 %).
        CHECK(d <= 1.05 * dBase + 1e-4);
        CHECK(dBase < 0.02);
        CHECK(dTables > 3.0 * d);
    }
}

TEST_CASE("the GL render of the gold highlight has the reference's colour with colour-true gains", "[gpu][colour]") {
    const Coating& c = goldCoating();
    const ShadingSettings s = testSettings(0.004);
    const Image ref = renderGl(c, RenderMode::Reference, nullptr, s);
    const RenderTable plainTable = modeTable(c, RenderMode::Shift);
    const RenderTable colourTable = modeTable(c, RenderMode::Shift, nullptr, true);
    const Image plain = renderGl(c, RenderMode::Shift, &plainTable, s);
    const Image colour = renderGl(c, RenderMode::Shift, &colourTable, s);
    const RenderTable weightTable = modeTable(c, RenderMode::Weighting);
    const Image weight = renderGl(c, RenderMode::Weighting, &weightTable, s);
    // The highlight: the brightest fifth of the sphere's pixels in the reference render.
    std::vector<double> lum;
    for (int y = 0; y < kColourSize; ++y)
        for (int x = 0; x < kColourSize; ++x)
            if (luminance(ref, x, y) > 0.0) lum.push_back(luminance(ref, x, y));
    REQUIRE(lum.size() > 1000);
    std::sort(lum.begin(), lum.end());
    const double cut = lum[lum.size() * 4 / 5];
    std::vector<unsigned char> mask(std::size_t(kColourSize) * kColourSize, 0);
    for (int y = 0; y < kColourSize; ++y)
        for (int x = 0; x < kColourSize; ++x) mask[y * kColourSize + x] = luminance(ref, x, y) >= cut;
    const double rRef = redChromaticity(ref, mask), rPlain = redChromaticity(plain, mask),
                 rColour = redChromaticity(colour, mask), rWeight = redChromaticity(weight, mask);
    std::printf(
        "GL gold highlight red chromaticity: reference %.4f, shift %.4f, colour-true shift %.4f, weighting "
        "%.4f\n",
        rRef, rPlain, rColour, rWeight);
    // Colour-true: the composed colour, which is the weighting baseline's (its images are the
    // own characteristic images); without the gains the shift is far whiter.
    CHECK(std::abs(rColour - rWeight) < 0.005);
    CHECK(std::abs(rColour - rRef) < 0.5 * std::abs(rPlain - rRef));
}
