// An instrument's axes: the limits and motion of one axis (AxisSpec) and a position of every axis
// (AxisPositions). How many axes there are and what they move is the kinematics' business
// (kinematics.h); everything else handles axes as a list.
#pragma once

#include <array>
#include <cstddef>
#include <initializer_list>
#include <string>

#include "anicoat/core/util/error.h"

namespace anicoat::device {

// The most axes an instrument may have: room for a five- or six-axis arrangement, small enough that
// a position is a value on the stack (the planner's ordering copies millions of them).
inline constexpr std::size_t kMaxAxes = 8;

struct AxisSpec {
    std::string name;
    double min = 0.0, max = 0.0;  // radians
    double home = 0.0;            // radians
    double speed = 1.0;           // rad/s
    double accel = 1.0;           // rad/s²
    double settleS = 0.0;         // seconds of ringing after the axis stops
};

// Axis positions in radians, in the instrument's axis order (its kinematics' axisNames()).
class AxisPositions {
public:
    AxisPositions() = default;  // no axes
    explicit AxisPositions(std::size_t count) : m_count(count) {
        ANICOAT_CHECK(count <= kMaxAxes, "more axes than kMaxAxes");
    }
    AxisPositions(std::initializer_list<double> values) : AxisPositions(values.size()) {
        std::size_t k = 0;
        for (double v : values) m_v[k++] = v;
    }

    std::size_t size() const { return m_count; }
    double& operator[](std::size_t k) { return m_v[k]; }
    double operator[](std::size_t k) const { return m_v[k]; }
    double* begin() { return m_v.data(); }
    double* end() { return m_v.data() + m_count; }
    const double* begin() const { return m_v.data(); }
    const double* end() const { return m_v.data() + m_count; }

    bool operator==(const AxisPositions& o) const {
        if (m_count != o.m_count) return false;
        for (std::size_t k = 0; k < m_count; ++k)
            if (m_v[k] != o.m_v[k]) return false;
        return true;
    }

private:
    std::array<double, kMaxAxes> m_v{};
    std::size_t m_count = 0;
};

}  // namespace anicoat::device
