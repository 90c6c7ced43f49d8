// Optics building blocks of the synthetic coatings: Fresnel terms, refraction, the GGX gloss lobe,
// thin-film interference and spectral-to-RGB conversion (docs/synthetic-coatings.md).
// Exposed so that tests can check each against its reference value.
#pragma once

#include <glm/common.hpp>
#include <glm/vec3.hpp>

namespace anicoat::synth {

// Unpolarized Fresnel reflectance of a smooth dielectric interface for light arriving from the
// side of index 1 at cos θ = cosTheta_i onto index eta (relative index n_t / n_i). Total internal
// reflection gives 1. Born & Wolf, Principles of Optics, Sec. 1.5.
double fresnelDielectric(double cosTheta_i, double eta);

// Unpolarized Fresnel reflectance of a conductor with complex relative index eta + i k
// (pbrt-v3, FrConductor; Pharr, Jakob & Humphreys 2016, Sec. 8.2.1).
double fresnelConductor(double cosTheta_i, double eta, double k);

// Refracts a direction that points away from the surface on the outside (index 1) into the
// binder of index n: same azimuth, sin θ' = sin θ / n (Snell). The result points away from the
// surface on the inside (z > 0). `w` must be a unit vector with z > 0.
glm::dvec3 refractIntoBinder(const glm::dvec3& w, double n);

// GGX / Trowbridge–Reitz normal distribution and Smith masking (Walter et al. 2007, Eqs. 33, 34).
double ggxD(double cosTheta_m, double alpha);
double ggxG1(double cosTheta_v, double alpha);

// Reflectance at cos θ (in the binder of index n0) of a film of index n1 and thickness dNm on a
// substrate of index n2, at wavelength lambdaNm; s and p averaged (Airy summation, Born & Wolf,
// Sec. 1.6.4).
double thinFilmReflectance(double cosTheta0, double n0, double n1, double dNm, double n2, double lambdaNm);

// Linear Rec.709 RGB of a reflectance spectrum sampled by `fn(lambdaNm)`: the CIE 1931 colour
// matching functions in the multi-lobe fit of Wyman, Sloan & Shirley 2013, then XYZ -> Rec.709
// (IEC 61966-2-1), scaled per channel so that a flat spectrum of 1 gives (1, 1, 1). Negative
// components of very saturated colours are clamped to 0.
template <class Fn>
glm::dvec3 spectrumToRgb(const Fn& fn);

// Aluminium in the binder: conductor Fresnel per channel with Rakić 1995 optical constants at
// 610, 550 and 465 nm divided by the binder index.
glm::dvec3 aluminiumReflectance(double cosTheta_i, double binderIndex);

namespace detail {
inline constexpr int kSpectralSamples = 36;  // 380–730 nm in 10 nm steps
inline constexpr double kLambdaMinNm = 380.0;
inline constexpr double kLambdaStepNm = 10.0;
// Per-sample weights (RGB) such that Σ w_i s(λ_i) is the normalized RGB of spectrum s.
const glm::dvec3* spectralWeights();
}  // namespace detail

template <class Fn>
glm::dvec3 spectrumToRgb(const Fn& fn) {
    const glm::dvec3* w = detail::spectralWeights();
    glm::dvec3 rgb(0.0);
    for (int i = 0; i < detail::kSpectralSamples; ++i)
        rgb += w[i] * fn(detail::kLambdaMinNm + detail::kLambdaStepNm * i);
    return glm::max(rgb, glm::dvec3(0.0));
}

}  // namespace anicoat::synth
