#include "anicoat/core/synth/synth_optics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>

#include "anicoat/core/geometry/angles.h"

namespace anicoat::synth {

double fresnelDielectric(double cosTheta_i, double eta) {
    const double ci = std::clamp(cosTheta_i, 0.0, 1.0);
    const double sin2t = (1.0 - ci * ci) / (eta * eta);
    if (sin2t >= 1.0) return 1.0;
    const double ct = std::sqrt(1.0 - sin2t);
    // Born & Wolf Sec. 1.5.2, amplitude coefficients for s and p polarization.
    const double rs = (ci - eta * ct) / (ci + eta * ct);
    const double rp = (eta * ci - ct) / (eta * ci + ct);
    return 0.5 * (rs * rs + rp * rp);
}

double fresnelConductor(double cosTheta_i, double eta, double k) {
    // pbrt-v3 FrConductor (Pharr, Jakob & Humphreys 2016, Sec. 8.2.1).
    const double c = std::clamp(cosTheta_i, 0.0, 1.0);
    const double cos2 = c * c, sin2 = 1.0 - cos2;
    const double eta2 = eta * eta, k2 = k * k;
    const double t0 = eta2 - k2 - sin2;
    const double a2plusb2 = std::sqrt(t0 * t0 + 4.0 * eta2 * k2);
    const double t1 = a2plusb2 + cos2;
    const double a = std::sqrt(std::max(0.0, 0.5 * (a2plusb2 + t0)));
    const double t2 = 2.0 * c * a;
    const double rs = (t1 - t2) / (t1 + t2);
    const double t3 = cos2 * a2plusb2 + sin2 * sin2;
    const double t4 = t2 * sin2;
    const double rp = rs * (t3 - t4) / (t3 + t4);
    return 0.5 * (rp + rs);
}

glm::dvec3 refractIntoBinder(const glm::dvec3& w, double n) {
    // Snell: the tangential component shrinks by 1/n, the azimuth is kept.
    const double tx = w.x / n, ty = w.y / n;
    return {tx, ty, std::sqrt(std::max(0.0, 1.0 - tx * tx - ty * ty))};
}

double ggxD(double cosTheta_m, double alpha) {
    if (cosTheta_m <= 0.0) return 0.0;
    // Walter et al. 2007, Eq. (33).
    const double c2 = cosTheta_m * cosTheta_m;
    const double a2 = alpha * alpha;
    const double d = c2 * (a2 - 1.0) + 1.0;
    return a2 / (kPi * d * d);
}

double ggxG1(double cosTheta_v, double alpha) {
    if (cosTheta_v <= 0.0) return 0.0;
    // Walter et al. 2007, Eq. (34).
    const double c2 = cosTheta_v * cosTheta_v;
    const double tan2 = std::max(0.0, 1.0 - c2) / c2;
    return 2.0 / (1.0 + std::sqrt(1.0 + alpha * alpha * tan2));
}

double thinFilmReflectance(double cosTheta0, double n0, double n1, double dNm, double n2, double lambdaNm) {
    const double c0 = std::clamp(cosTheta0, 0.0, 1.0);
    const double s0 = std::sqrt(1.0 - c0 * c0);
    const double s1 = n0 * s0 / n1, s2 = n0 * s0 / n2;
    if (s1 >= 1.0 || s2 >= 1.0) return 1.0;
    const double c1 = std::sqrt(1.0 - s1 * s1), c2 = std::sqrt(1.0 - s2 * s2);
    // Born & Wolf Sec. 1.6.4: r = (r01 + r12 e^{2iδ}) / (1 + r01 r12 e^{2iδ}), δ = 2π n1 d cosθ1 / λ.
    const double delta = 2.0 * kPi * n1 * dNm * c1 / lambdaNm;
    const std::complex<double> e = std::polar(1.0, 2.0 * delta);
    auto airy = [&](double r01, double r12) {
        const std::complex<double> r = (r01 + r12 * e) / (1.0 + r01 * r12 * e);
        return std::norm(r);
    };
    const double rs01 = (n0 * c0 - n1 * c1) / (n0 * c0 + n1 * c1);
    const double rs12 = (n1 * c1 - n2 * c2) / (n1 * c1 + n2 * c2);
    const double rp01 = (n1 * c0 - n0 * c1) / (n1 * c0 + n0 * c1);
    const double rp12 = (n2 * c1 - n1 * c2) / (n2 * c1 + n1 * c2);
    return 0.5 * (airy(rs01, rs12) + airy(rp01, rp12));
}

namespace detail {

namespace {

// Wyman, Sloan & Shirley 2013, "Simple Analytic Approximations to the CIE XYZ Color Matching
// Functions", JCGT 2(2), the multi-lobe fit (their Eq. 2 with Table 1).
double lobe(double x, double mu, double s1, double s2) {
    const double t = (x - mu) / (x < mu ? s1 : s2);
    return std::exp(-0.5 * t * t);
}
glm::dvec3 cieXyz(double l) {
    const double x =
        1.056 * lobe(l, 599.8, 37.9, 31.0) + 0.362 * lobe(l, 442.0, 16.0, 26.7) - 0.065 * lobe(l, 501.1, 20.4, 26.2);
    const double y = 0.821 * lobe(l, 568.8, 46.9, 40.5) + 0.286 * lobe(l, 530.9, 16.3, 31.1);
    const double z = 1.217 * lobe(l, 437.0, 11.8, 36.0) + 0.681 * lobe(l, 459.0, 26.0, 13.8);
    return {x, y, z};
}
// XYZ -> linear Rec.709 / sRGB primaries, D65 (IEC 61966-2-1).
glm::dvec3 xyzToRgb(const glm::dvec3& c) {
    return {3.2406 * c.x - 1.5372 * c.y - 0.4986 * c.z, -0.9689 * c.x + 1.8758 * c.y + 0.0415 * c.z,
            0.0557 * c.x - 0.2040 * c.y + 1.0570 * c.z};
}

std::array<glm::dvec3, kSpectralSamples> makeWeights() {
    std::array<glm::dvec3, kSpectralSamples> w{};
    glm::dvec3 sum(0.0);
    for (int i = 0; i < kSpectralSamples; ++i) {
        w[i] = xyzToRgb(cieXyz(kLambdaMinNm + kLambdaStepNm * i));
        sum += w[i];
    }
    // Equal-energy white maps to (1, 1, 1): reflectances stay reflectances.
    for (auto& v : w) v /= sum;
    return w;
}

}  // namespace

const glm::dvec3* spectralWeights() {
    static const std::array<glm::dvec3, kSpectralSamples> w = makeWeights();
    return w.data();
}

}  // namespace detail

glm::dvec3 aluminiumReflectance(double cosTheta_i, double binderIndex) {
    // Rakić 1995 (Appl. Opt. 34, 4755) aluminium n + ik at 610, 550 and 465 nm.
    constexpr double n[3] = {1.26, 0.96, 0.67};
    constexpr double k[3] = {7.35, 6.69, 5.67};
    glm::dvec3 r;
    for (int c = 0; c < 3; ++c) r[c] = fresnelConductor(cosTheta_i, n[c] / binderIndex, k[c] / binderIndex);
    return r;
}

}  // namespace anicoat::synth
