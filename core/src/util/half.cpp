#include "anicoat/core/util/half.h"

#include <array>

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

}  // namespace

void floatsToHalves(const float* in, std::size_t n, Half* out) {
    for (std::size_t i = 0; i < n; ++i) out[i] = toHalf(in[i]);
}

void halvesToFloats(const Half* in, std::size_t n, float* out) {
    const float* t = halfTable().data();
    for (std::size_t i = 0; i < n; ++i) out[i] = t[in[i].bits];
}

void scaleHalves(const Half* in, std::size_t n, float k, Half* out) {
    const float* t = halfTable().data();
    for (std::size_t i = 0; i < n; ++i) out[i] = toHalf(k * t[in[i].bits]);
}

void scaleHalvesToFloats(const Half* in, std::size_t n, float k, float* out) {
    const float* t = halfTable().data();
    for (std::size_t i = 0; i < n; ++i) out[i] = k * t[in[i].bits];
}

void scaleHalvesRgb(const Half* in, std::size_t n, const float k[3], Half* out) {
    const float* t = halfTable().data();
    for (std::size_t i = 0; i + 2 < n; i += 3) {
        out[i] = toHalf(k[0] * t[in[i].bits]);
        out[i + 1] = toHalf(k[1] * t[in[i + 1].bits]);
        out[i + 2] = toHalf(k[2] * t[in[i + 2].bits]);
    }
}

void scaleHalvesRgbToFloats(const Half* in, std::size_t n, const float k[3], float* out) {
    const float* t = halfTable().data();
    for (std::size_t i = 0; i + 2 < n; i += 3) {
        out[i] = k[0] * t[in[i].bits];
        out[i + 1] = k[1] * t[in[i + 1].bits];
        out[i + 2] = k[2] * t[in[i + 2].bits];
    }
}

}  // namespace anicoat
