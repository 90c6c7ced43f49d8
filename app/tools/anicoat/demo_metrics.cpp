#include "demo_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "anicoat/core/util/error.h"

namespace anicoat::cli {

namespace {

struct Lab {
    double L, a, b;
};

// Display sRGB (after clipping) to CIELAB, D65 white point (CIE 15:2004).
Lab toLab(double r, double g, double b) {
    // Clip to the display range first: what a viewer sees of an over-exposed pixel.
    const double R = std::clamp(r, 0.0, 1.0), G = std::clamp(g, 0.0, 1.0), B = std::clamp(b, 0.0, 1.0);
    const double X = 0.4124 * R + 0.3576 * G + 0.1805 * B;
    const double Y = 0.2126 * R + 0.7152 * G + 0.0722 * B;
    const double Z = 0.0193 * R + 0.1192 * G + 0.9505 * B;
    auto f = [](double t) { return t > 216.0 / 24389.0 ? std::cbrt(t) : (24389.0 / 27.0 * t + 16.0) / 116.0; };
    const double fx = f(X / 0.95047), fy = f(Y / 1.0), fz = f(Z / 1.08883);
    return {116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

// One pass of a box filter of radius r along x (horizontal) or y, clipped at the borders.
void boxPass(const Image& in, Image& out, int r, bool horizontal) {
    const int w = in.width(), h = in.height(), nc = in.channels();
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < nc; ++c) {
                double sum = 0.0;
                int n = 0;
                for (int k = -r; k <= r; ++k) {
                    const int xx = horizontal ? x + k : x, yy = horizontal ? y : y + k;
                    if (xx < 0 || xx >= w || yy < 0 || yy >= h) continue;
                    sum += in.at(xx, yy, c);
                    ++n;
                }
                out.at(x, y, c) = static_cast<float>(sum / n);
            }
}

// Two passes of a separable box filter of radius r (about a Gaussian of σ = r): the spatial
// pooling of S-CIELAB (Zhang & Wandell 1997) in its simplest form, so that the score compares
// the appearance a viewer pools over a few pixels, not the positions of individual flakes,
// which no reconstruction from slices preserves (paper Sec. 8.3).
Image pooled(const Image& in, int r) {
    Image a = in;
    Image b = in;
    for (int pass = 0; pass < 2; ++pass) {
        boxPass(a, b, r, true);
        boxPass(b, a, r, false);
    }
    return a;
}

}  // namespace

double pooledDeltaE76(const Image& render, const Image& reference, int radiusPx) {
    if (!render.sameShape(reference)) throw FormatError("image distance: the renders differ in size");
    return meanDeltaE76(pooled(render, radiusPx), pooled(reference, radiusPx));
}

double meanDeltaE76(const Image& render, const Image& reference) {
    if (!render.sameShape(reference) || reference.channels() < 3)
        throw FormatError("image distance: the renders differ in size or are not RGB");
    const int nc = reference.channels();
    const std::size_t n = reference.pixelCount();
    std::vector<double> lum;
    lum.reserve(n);
    for (std::size_t p = 0; p < n; ++p) {
        const float* q = reference.data() + p * nc;
        const double y = luminance709(q[0], q[1], q[2]);
        if (y > 0.0) lum.push_back(y);
    }
    if (lum.empty()) throw FormatError("image distance: the reference render is black");
    const std::size_t k = std::min(lum.size() - 1, static_cast<std::size_t>(0.99 * double(lum.size())));
    std::nth_element(lum.begin(), lum.begin() + static_cast<long>(k), lum.end());
    const double scale = lum[k] > 0.0 ? 1.0 / lum[k] : 1.0;
    double sum = 0.0;
    std::size_t count = 0;
    for (std::size_t p = 0; p < n; ++p) {
        const float* a = render.data() + p * nc;
        const float* b = reference.data() + p * nc;
        if (a[0] + a[1] + a[2] <= 0.0f && b[0] + b[1] + b[2] <= 0.0f) continue;
        const Lab la = toLab(a[0] * scale, a[1] * scale, a[2] * scale);
        const Lab lb = toLab(b[0] * scale, b[1] * scale, b[2] * scale);
        sum += std::sqrt((la.L - lb.L) * (la.L - lb.L) + (la.a - lb.a) * (la.a - lb.a) + (la.b - lb.b) * (la.b - lb.b));
        ++count;
    }
    return count ? sum / double(count) : 0.0;
}

double relativeScore(double modelDistance, double isotropicDistance) {
    if (!(isotropicDistance > 0.0)) return std::numeric_limits<double>::quiet_NaN();
    return 10.0 * modelDistance / isotropicDistance;
}

}  // namespace anicoat::cli
