// util/half.h against OpenEXR's Imath::half (the library that writes the dataset's half EXR
// tiles), and its accuracy bound.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

// The header-only conversions: no lookup table from libImath needed.
#define IMATH_HALF_NO_LOOKUP_TABLE
#include <Imath/half.h>

#include "anicoat/core/util/half.h"

using namespace anicoat;

namespace {

float fromBits(std::uint32_t b) {
    float x;
    std::memcpy(&x, &b, 4);
    return x;
}

}  // namespace

TEST_CASE("half to float is exact and agrees with Imath for all 65536 halves", "[half]") {
    std::size_t same = 0;
    for (std::uint32_t i = 0; i < 65536u; ++i) {
        const Half h{static_cast<std::uint16_t>(i)};
        const float a = toFloat(h), b = imath_half_to_float(static_cast<std::uint16_t>(i));
        same += (std::isnan(a) && std::isnan(b)) || std::memcmp(&a, &b, 4) == 0;
        // Round trip of every non-NaN half is the identity.
        if (!std::isnan(a)) CHECK(toHalf(a).bits == h.bits);
    }
    CHECK(same == 65536u);
    std::vector<Half> hs(65536);
    for (std::uint32_t i = 0; i < 65536u; ++i) hs[i].bits = static_cast<std::uint16_t>(i);
    std::vector<float> fs(65536);
    halvesToFloats(hs.data(), hs.size(), fs.data());
    std::size_t bulkSame = 0;
    for (std::uint32_t i = 0; i < 65536u; ++i) {
        const float a = toFloat(hs[i]);
        bulkSame += (std::isnan(a) && std::isnan(fs[i])) || std::memcmp(&a, &fs[i], 4) == 0;
    }
    CHECK(bulkSame == 65536u);
}

TEST_CASE("float to half rounds to nearest even as Imath does, relative error at most 2^-11", "[half]") {
    // Every 97th float bit pattern (44 million patterns, both signs, all exponents) plus the
    // exact ties around every half: the neighbours of each midpoint.
    std::size_t checked = 0, same = 0;
    double worstRel = 0.0;
    auto check = [&](float x) {
        const std::uint16_t ours = toHalf(x).bits, theirs = imath_float_to_half(x);
        ++checked;
        same += ours == theirs || (std::isnan(x) && (ours & 0x7c00u) == 0x7c00u && (ours & 0x03ffu) != 0);
        const float ax = std::fabs(x);
        if (std::isfinite(x) && ax >= 0x1p-14f && ax <= 65504.0f)
            worstRel = std::max(worstRel, std::fabs(double(roundToHalf(x)) - double(x)) / double(ax));
    };
    for (std::uint64_t b = 0; b <= 0xffffffffull; b += 97) check(fromBits(static_cast<std::uint32_t>(b)));
    for (std::uint32_t i = 0; i < 0x7c00u; ++i) {
        // Midpoint between half i and i + 1 (exact in float), and its float neighbours.
        const double mid = 0.5 * (double(toFloat(Half{static_cast<std::uint16_t>(i)})) +
                                  double(toFloat(Half{static_cast<std::uint16_t>(i + 1)})));
        const float m = static_cast<float>(mid);
        for (float x : {m, std::nextafter(m, 0.0f), std::nextafter(m, 1e30f)}) {
            check(x);
            check(-x);
        }
    }
    INFO(checked << " floats, worst relative error of normal values " << worstRel);
    std::printf(
        "half: %zu floats checked against Imath, %zu identical; worst relative rounding error of normal "
        "values %.6g (bound 2^-11 = %.6g)\n",
        checked, same, worstRel, std::ldexp(1.0, -11));
    CHECK(same == checked);
    CHECK(worstRel <= std::ldexp(1.0, -11));
    CHECK(worstRel > std::ldexp(1.0, -12));  // the bound is reached, not loose
    // Edges: overflow, the largest half, the smallest subnormal and its rounding.
    CHECK(toHalf(65504.0f).bits == 0x7bffu);
    CHECK(toHalf(65520.0f).bits == 0x7c00u);
    CHECK(toHalf(-1e9f).bits == 0xfc00u);
    CHECK(toHalf(0x1p-24f).bits == 0x0001u);
    CHECK(toHalf(0x1p-25f).bits == 0x0000u);  // a tie, to even
    CHECK(toHalf(std::nextafter(0x1p-25f, 1.0f)).bits == 0x0001u);
    CHECK(std::isnan(toFloat(toHalf(std::numeric_limits<float>::quiet_NaN()))));
    CHECK(std::isinf(toFloat(toHalf(std::numeric_limits<float>::infinity()))));
}

TEST_CASE("the bulk conversions (F16C where the CPU has it) equal the scalar ones", "[half]") {
    // Every half as input (1000 of them 1 more than a multiple of 24, so SIMD bodies and tails
    // both run), scaled by factors that overflow, underflow into subnormals and round.
    std::vector<Half> in(65536 + 1);
    for (std::size_t i = 0; i < in.size(); ++i) in[i].bits = static_cast<std::uint16_t>(i * 40503u);
    auto same = [](float a, float b) { return (std::isnan(a) && std::isnan(b)) || std::memcmp(&a, &b, 4) == 0; };
    auto sameHalf = [](Half a, Half b) {
        const bool nanA = (a.bits & 0x7c00u) == 0x7c00u && (a.bits & 0x03ffu),
                   nanB = (b.bits & 0x7c00u) == 0x7c00u && (b.bits & 0x03ffu);
        return (nanA && nanB) || a.bits == b.bits;
    };
    std::size_t bad = 0;
    for (float k : {1.0f, 1.7f, 3.1e4f, 1e-6f, -0.37f}) {
        std::vector<Half> out(in.size());
        std::vector<float> outF(in.size());
        scaleHalves(in.data(), in.size(), k, out.data());
        scaleHalvesToFloats(in.data(), in.size(), k, outF.data());
        const float kc[3] = {k, 0.5f * k, 2.0f * k};
        std::vector<Half> rgb(in.size() / 3 * 3);
        std::vector<float> rgbF(rgb.size());
        scaleHalvesRgb(in.data(), rgb.size(), kc, rgb.data());
        scaleHalvesRgbToFloats(in.data(), rgb.size(), kc, rgbF.data());
        for (std::size_t i = 0; i < in.size(); ++i) {
            bad += !sameHalf(out[i], toHalf(k * toFloat(in[i]))) || !same(outF[i], k * toFloat(in[i]));
            if (i < rgb.size())
                bad +=
                    !sameHalf(rgb[i], toHalf(kc[i % 3] * toFloat(in[i]))) || !same(rgbF[i], kc[i % 3] * toFloat(in[i]));
        }
    }
    // float -> half over a spread of bit patterns (normal, subnormal, overflow, NaN, both signs).
    std::vector<float> fs(1 << 20);
    for (std::size_t i = 0; i < fs.size(); ++i) fs[i] = fromBits(static_cast<std::uint32_t>(i * 4099u) * 1031u);
    std::vector<Half> hs(fs.size());
    floatsToHalves(fs.data(), fs.size(), hs.data());
    for (std::size_t i = 0; i < fs.size(); ++i) bad += !sameHalf(hs[i], toHalf(fs[i]));
    CHECK(bad == 0);
}
