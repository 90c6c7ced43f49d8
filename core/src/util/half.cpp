#include "anicoat/core/util/half.h"

#include <array>

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#include <immintrin.h>
#define ANICOAT_HALF_F16C 1
#endif

namespace anicoat {

namespace {

// Every half's float value (256 KiB, fits L2): widening by lookup instead of the bit walk.
const std::array<float, 65536>& halfTable() {
    static const std::array<float, 65536> table = [] {
        std::array<float, 65536> t{};
        for (std::uint32_t i = 0; i < 65536u; ++i) t[i] = toFloat(Half{static_cast<std::uint16_t>(i)});
        return t;
    }();
    return table;
}

// The portable loops: float arithmetic as the SIMD paths do it (one multiply, then round).
void scaleRgbPortable(const Half* in, std::size_t n, const float k[3], float* outF, Half* outH) {
    const float* t = halfTable().data();
    for (std::size_t i = 0; i + 2 < n; i += 3)
        for (int c = 0; c < 3; ++c) {
            const float v = k[c] * t[in[i + c].bits];
            if (outF) outF[i + c] = v;
            else outH[i + c] = toHalf(v);
        }
}

#ifdef ANICOAT_HALF_F16C
// F16C (x86 since 2012) converts 8 values per instruction, rounding to nearest even exactly as
// toHalf does (subnormals, overflow to infinity and NaN included); chosen at run time.
// F16C is CPUID leaf 1, ECX bit 29, read directly: not every compiler's __builtin_cpu_supports
// knows its name (Clang 14 does not). "avx" also checks that the system saves the YMM registers.
bool hasF16c() {
    static const bool yes = [] {
        unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
        return __builtin_cpu_supports("avx") && __get_cpuid(1, &eax, &ebx, &ecx, &edx) && (ecx & (1u << 29)) != 0;
    }();
    return yes;
}

constexpr int kNearest = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;

__attribute__((target("avx,f16c"))) void floatsToHalvesF16c(const float* in, std::size_t n, Half* out) {
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8)
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i), _mm256_cvtps_ph(_mm256_loadu_ps(in + i), kNearest));
    for (; i < n; ++i) out[i] = toHalf(in[i]);
}

__attribute__((target("avx,f16c"))) void halvesToFloatsF16c(const Half* in, std::size_t n, float* out) {
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8)
        _mm256_storeu_ps(out + i, _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i))));
    for (; i < n; ++i) out[i] = toFloat(in[i]);
}

// Interleaved RGB with one factor per channel: 24 values (8 pixels) per step, three factor
// vectors in the rotation the channels take through the lanes. outF or outH receives the result.
__attribute__((target("avx,f16c"))) void scaleRgbF16c(const Half* in, std::size_t n, const float k[3], float* outF,
                                                      Half* outH) {
    const __m256 kv[3] = {_mm256_setr_ps(k[0], k[1], k[2], k[0], k[1], k[2], k[0], k[1]),
                          _mm256_setr_ps(k[2], k[0], k[1], k[2], k[0], k[1], k[2], k[0]),
                          _mm256_setr_ps(k[1], k[2], k[0], k[1], k[2], k[0], k[1], k[2])};
    std::size_t i = 0;
    for (; i + 24 <= n; i += 24)
        for (int j = 0; j < 3; ++j) {
            const std::size_t at = i + 8 * j;
            const __m256 v =
                _mm256_mul_ps(kv[j], _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(in + at))));
            if (outF) _mm256_storeu_ps(outF + at, v);
            else _mm_storeu_si128(reinterpret_cast<__m128i*>(outH + at), _mm256_cvtps_ph(v, kNearest));
        }
    scaleRgbPortable(in + i, n - i, k, outF ? outF + i : nullptr, outH ? outH + i : nullptr);
}
#endif

}  // namespace

void floatsToHalves(const float* in, std::size_t n, Half* out) {
#ifdef ANICOAT_HALF_F16C
    if (hasF16c()) return floatsToHalvesF16c(in, n, out);
#endif
    for (std::size_t i = 0; i < n; ++i) out[i] = toHalf(in[i]);
}

void halvesToFloats(const Half* in, std::size_t n, float* out) {
#ifdef ANICOAT_HALF_F16C
    if (hasF16c()) return halvesToFloatsF16c(in, n, out);
#endif
    const float* t = halfTable().data();
    for (std::size_t i = 0; i < n; ++i) out[i] = t[in[i].bits];
}

void scaleHalvesRgb(const Half* in, std::size_t n, const float k[3], Half* out) {
#ifdef ANICOAT_HALF_F16C
    if (hasF16c()) return scaleRgbF16c(in, n, k, nullptr, out);
#endif
    scaleRgbPortable(in, n, k, nullptr, out);
}

void scaleHalvesRgbToFloats(const Half* in, std::size_t n, const float k[3], float* out) {
#ifdef ANICOAT_HALF_F16C
    if (hasF16c()) return scaleRgbF16c(in, n, k, out, nullptr);
#endif
    scaleRgbPortable(in, n, k, out, nullptr);
}

// One factor: the RGB kernel with k for every channel (n need not be a multiple of 3 there, so
// the tail is done here).
void scaleHalves(const Half* in, std::size_t n, float k, Half* out) {
    const float kk[3] = {k, k, k};
    const std::size_t whole = n / 3 * 3;
    scaleHalvesRgb(in, whole, kk, out);
    for (std::size_t i = whole; i < n; ++i) out[i] = toHalf(k * toFloat(in[i]));
}

void scaleHalvesToFloats(const Half* in, std::size_t n, float k, float* out) {
    const float kk[3] = {k, k, k};
    const std::size_t whole = n / 3 * 3;
    scaleHalvesRgbToFloats(in, whole, kk, out);
    for (std::size_t i = whole; i < n; ++i) out[i] = k * toFloat(in[i]);
}

}  // namespace anicoat
