// Small scalar helpers shared by the geometry and shading code (GLSL's smoothstep alike).
#pragma once

#include <algorithm>

namespace anicoat {

// Hermite step from 0 at e0 to 1 at e1 (e1 < e0 steps down), clamped outside: GLSL's smoothstep.
inline double smoothstep(double e0, double e1, double x) {
    const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

}  // namespace anicoat
