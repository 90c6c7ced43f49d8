// IEEE 754 binary16 ("half") storage for tiles: what the dataset's EXR files and the renderer's
// 16-bit float textures hold. Conversion only (no arithmetic): values are widened to float to
// compute and rounded back to store.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace anicoat {

// The bits of a half: 1 sign, 5 exponent (bias 15), 10 mantissa bits.
struct Half {
    std::uint16_t bits = 0;
};

// float → half, rounding to nearest, ties to even (as OpenEXR's Imath::half and a GL upload of
// GL_FLOAT data into a 16F texture round). Overflow (|x| ≥ 65520) gives ±infinity, values below
// 2^-25 give ±0, 2^-24 … 2^-14 are subnormal halves, NaN stays NaN (quiet).
// Accuracy: for |x| in the normal range [2^-14, 65504] the relative error is at most 2^-11.
inline Half toHalf(float x) {
    std::uint32_t f;
    std::memcpy(&f, &x, 4);
    const std::uint32_t sign = (f >> 16) & 0x8000u;
    const std::uint32_t a = f & 0x7fffffffu;
    if (a >= 0x7f800000u)  // infinity or NaN (NaN keeps a mantissa bit set)
        return {static_cast<std::uint16_t>(sign | 0x7c00u | (a > 0x7f800000u ? 0x0200u | ((a >> 13) & 0x03ffu) : 0u))};
    if (a >= 0x477ff000u) return {static_cast<std::uint16_t>(sign | 0x7c00u)};  // rounds to ≥ 65520: overflow
    if (a < 0x38800000u) {
        // Below 2^-14: subnormal half, m · 2^-24. Shift the float's mantissa (with its hidden
        // bit) into place and round the dropped bits to nearest, ties to even.
        if (a < 0x33000000u) return {static_cast<std::uint16_t>(sign)};  // below 2^-25: ±0
        const std::uint32_t e = a >> 23;                                 // 102 … 112
        const std::uint32_t m = (a & 0x007fffffu) | 0x00800000u;
        const std::uint32_t shift = 126u - e;  // 14 … 24
        std::uint32_t h = m >> shift;
        const std::uint32_t rest = m & ((1u << shift) - 1u), halfway = 1u << (shift - 1u);
        if (rest > halfway || (rest == halfway && (h & 1u))) ++h;
        return {static_cast<std::uint16_t>(sign | h)};
    }
    // Normal: rebias the exponent (127 → 15) and round the 13 dropped mantissa bits; a carry out
    // of the mantissa correctly bumps the exponent.
    std::uint32_t h = ((a - 0x38000000u) >> 13);
    const std::uint32_t rest = a & 0x1fffu;
    if (rest > 0x1000u || (rest == 0x1000u && (h & 1u))) ++h;
    return {static_cast<std::uint16_t>(sign | h)};
}

// half → float, exact.
inline float toFloat(Half h) {
    const std::uint32_t sign = static_cast<std::uint32_t>(h.bits & 0x8000u) << 16;
    const std::uint32_t e = (h.bits >> 10) & 0x1fu, m = h.bits & 0x03ffu;
    std::uint32_t f;
    if (e == 0x1fu) {
        f = sign | 0x7f800000u | (m << 13);  // infinity, NaN
    } else if (e != 0) {
        f = sign | ((e + 112u) << 23) | (m << 13);  // normal: rebias 15 → 127
    } else if (m == 0) {
        f = sign;  // ±0
    } else {
        // Subnormal m · 2^-24: normalise.
        std::uint32_t mm = m, ee = 113u;
        while (!(mm & 0x0400u)) {
            mm <<= 1;
            --ee;
        }
        f = sign | (ee << 23) | ((mm & 0x03ffu) << 13);
    }
    float x;
    std::memcpy(&x, &f, 4);
    return x;
}

// The nearest half, as a float (what storing and reloading a value as half gives).
inline float roundToHalf(float x) { return toFloat(toHalf(x)); }

// Bulk conversions over n values.
void floatsToHalves(const float* in, std::size_t n, Half* out);
void halvesToFloats(const Half* in, std::size_t n, float* out);
// out[i] = half(k · float(in[i])): the scaled copy of a half tile into half storage.
void scaleHalves(const Half* in, std::size_t n, float k, Half* out);
// out[i] = k · float(in[i]).
void scaleHalvesToFloats(const Half* in, std::size_t n, float k, float* out);
// Interleaved RGB (n values, a multiple of 3): channel c scaled by k[c].
void scaleHalvesRgb(const Half* in, std::size_t n, const float k[3], Half* out);
void scaleHalvesRgbToFloats(const Half* in, std::size_t n, const float k[3], float* out);

}  // namespace anicoat
