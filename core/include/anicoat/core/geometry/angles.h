// Angle units. Angles are radians inside anicoat; degrees appear only at the edges (files,
// command lines, reports) and are converted here, in one place.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

namespace anicoat {

inline constexpr double kPi = std::numbers::pi;

constexpr double degToRad(double deg) { return deg * (kPi / 180.0); }
constexpr double radToDeg(double rad) { return rad * (180.0 / kPi); }

// Degrees rounded to 12 significant digits, for files and reports: grid values defined in degrees
// survive the round trip through radians exactly (5 -> 0.0872... -> 5, not 4.999999999999999).
inline double cleanDeg(double rad) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.12g", radToDeg(rad));
    return std::strtod(buf, nullptr);
}

// Wraps an azimuth to [0, 2π).
inline double wrapAzimuth(double phi) {
    double w = std::fmod(phi, 2.0 * kPi);
    if (w < 0.0) w += 2.0 * kPi;
    if (w >= 2.0 * kPi) w = 0.0;
    return w;
}

// Signed azimuth difference a − b wrapped to (−π, π].
inline double azimuthDifference(double a, double b) {
    double d = std::remainder(a - b, 2.0 * kPi);
    if (d <= -kPi) d += 2.0 * kPi;
    return d;
}

}  // namespace anicoat
