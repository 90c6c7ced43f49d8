// Shared set-up of the GL renderer tests: one headless OSMesa context per test process.
#pragma once

#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <vector>

#include "anicoat/app/coating_renderer.h"
#include "anicoat/app/headless_context.h"
#include "anicoat/core/shading/cpu_render.h"
#include "anicoat/core/dataset/image.h"
#include "anicoat/core/geometry/mesh.h"

namespace anicoat::test {

struct GlFixture {
    HeadlessContext context;
    CoatingRenderer renderer{HeadlessContext::getProcAddress()};
};

inline GlFixture& gl() {
    static GlFixture f;
    return f;
}

// Scene of the GL/CPU comparisons: the unit sphere, a light up-right in front.
inline ShadingSettings testSettings(double metresPerUnit = 0.005) {
    ShadingSettings s;
    s.camera.eye = {0.0, 0.6, 4.2};
    s.camera.fovYDeg = 32.0;
    s.light.position = {2.0, 2.5, 4.0};
    s.light.intensity = 25.0;
    s.metresPerUnit = metresPerUnit;
    return s;
}

// Pixels whose 3×3 neighbourhood is entirely covered in the CPU image: the silhouette, where a
// tessellated sphere and a ray-cast one legitimately differ, is left out.
inline std::vector<unsigned char> interior(const std::vector<unsigned char>& coverage, int w, int h) {
    std::vector<unsigned char> m(coverage.size(), 0);
    for (int y = 1; y + 1 < h; ++y)
        for (int x = 1; x + 1 < w; ++x) {
            bool all = true;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) all = all && coverage[(y + dy) * w + x + dx];
            m[y * w + x] = all;
        }
    return m;
}

// Σ|a − b| / Σ|b| over the masked pixels and channels (b is the reference).
inline double meanRelativeDifference(const Image& a, const Image& b, const std::vector<unsigned char>* mask = nullptr) {
    double num = 0.0, den = 0.0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            if (mask && !(*mask)[y * a.width() + x]) continue;
            for (int c = 0; c < a.channels(); ++c) {
                num += std::fabs(a.at(x, y, c) - b.at(x, y, c));
                den += std::fabs(b.at(x, y, c));
            }
        }
    return den > 0.0 ? num / den : (num > 0.0 ? 1.0 : 0.0);
}

inline double imageSum(const Image& a) {
    double s = 0.0;
    for (float v : a.values()) s += v;
    return s;
}

// The GL render of a unit sphere (192 × 96 segments) in `mode`, with `table` replacing the mode's
// own table when given, read back as a size × size linear image.
inline Image renderGl(const Coating& coating, RenderMode mode, const ShadingSettings& s,
                      const RenderTable* table = nullptr, int size = 128) {
    CoatingRenderer& r = gl().renderer;
    r.setCoating(coating);
    if (table) r.setTable(mode, *table);
    r.setMode(mode);
    r.setMesh(makeUvSphere(1.0, 192, 96));
    r.setSettings(s);
    REQUIRE(r.render(size, size));
    return r.readPixels();
}

}  // namespace anicoat::test
