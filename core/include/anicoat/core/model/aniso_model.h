// The parametric model of the anisotropic slice (Filip et al. 2021, Sec. 7, Eq. (1)): two lobes
// over (θh, φh) plus an exponential decline, in the intensity-remapped domain of Nielsen, Jensen,
// Ramamoorthi 2015. Also its params file (versioned JSON), edits and anisotropy transfer.
// The fit itself lives in anicoat_fit (anicoat/fit/fit_model.h), the only Ceres user.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/dataset/coating.h"
#include "anicoat/core/geometry/grid.h"
#include "anicoat/core/dataset/image.h"

namespace anicoat {

// Shape of both lobes. Gaussian is the paper's; Cauchy and Student-t are the heavier-tailed
// alternatives the paper proposes in Sec. 8.2 for specular tails its Gaussians miss.
enum class LobeType { Gaussian, Cauchy, StudentT };

const char* lobeTypeName(LobeType lobe);            // "gaussian", "cauchy", "student-t"
LobeType lobeTypeFromName(std::string_view name);   // ValueError naming the accepted names

// Version of the params file; paramsFromJson rejects any other.
inline constexpr int kAnisoParamsVersion = 1;

struct AnisoModelParams {
    LobeType lobe = LobeType::Gaussian;
    bool symmetric = false;  // every lobe mirrored at μ + 180°: a two-fold (C2) material symmetry about the normal
    // Specular lobe, centred at θh = 0 (remapped amplitude, widths and azimuth in radians).
    double a1 = 3.0, sigmaTheta1 = degToRad(8.0), muPhi1 = 0.0, sigmaPhi1 = degToRad(60.0);
    // Azimuthal (anisotropic) highlight.
    double a2 = 1.0, muTheta2 = degToRad(30.0), sigmaTheta2 = degToRad(12.0), muPhi2 = 0.0,
           sigmaPhi2 = degToRad(25.0);
    // c·exp(w·θh): the decline of intensity with θh; w in 1/rad.
    double c = 2.0, w = -4.0;
    double nu = 4.0;      // Student-t degrees of freedom (fixed during a fit)
    double rhoRef = 0.0;  // remap reference ρ_ref in 1/sr (see remap)

    // Throws ValueError naming the field when a value is NaN or outside kAnisoBounds.
    void validate() const;
    bool operator==(const AnisoModelParams&) const = default;
};

// The eleven fitted parameters, in this order, as one block (what Ceres optimises and what the
// GLSL twin receives as a uniform array).
enum AnisoParamIndex : std::size_t {
    kA1 = 0, kSigmaTheta1, kMuPhi1, kSigmaPhi1, kA2, kMuTheta2, kSigmaTheta2, kMuPhi2, kSigmaPhi2, kC, kW,
    kAnisoParamCount
};
using AnisoParamBlock = std::array<double, kAnisoParamCount>;

AnisoParamBlock toBlock(const AnisoModelParams& p);
// Copies the block into `p`, keeping lobe, symmetric, nu and rhoRef; azimuths wrapped to [0, 2π).
void fromBlock(const AnisoParamBlock& block, AnisoModelParams& p);

// Documented bounds of every parameter (internal units: radians, 1/rad). The fit enforces them
// (azimuths excepted: they are periodic and only wrapped), validate() checks them.
struct ParamBound {
    const char* name;  // the struct field name
    double lower;
    double upper;
    bool angle;        // shown in degrees at the edges
};
extern const std::array<ParamBound, kAnisoParamCount> kAnisoBounds;
inline constexpr double kNuLower = 1.0, kNuUpper = 100.0;

// ε and the cosine clamp of the remapping, Nielsen, Jensen, Ramamoorthi 2015, Sec. 4.
inline constexpr double kRemapEpsilon = 1e-3;
inline constexpr double kRemapCosMin = 0.01;

// The cosine factor cosθi·cosθo of the remapping; on the anisotropic slice (θd = 0) both
// directions are at θh from the normal, so it is cos²θh, clamped to [0.01, 1] as in NJR15.
inline double remapCosFactor(double theta_h) {
    const double c = std::cos(theta_h) * std::cos(theta_h);
    return std::fmin(1.0, std::fmax(kRemapCosMin, c));
}

// ρ̃ = ln((ρ·c + ε) / (ρ_ref·c + ε)), Nielsen et al. 2015, Eq. (3), with c = remapCosFactor(θh).
double remap(double rho, double theta_h, double rhoRef);
// Exact inverse of remap: ρ = ((ρ_ref·c + ε)·exp(ρ̃) − ε) / c (may be negative for ρ̃ < ln(ε/(ρ_ref·c+ε))).
double unremap(double v, double theta_h, double rhoRef);

// The slice's smallest value: the starting value of the fitted remap reference, and the older
// fixed choice (`anicoat fit --rho-ref min`). Every term of Eq. (1) is ≥ 0, so the model's linear
// BRDF never drops below ρ_ref, and ρ_ref = min keeps every remapped value ≥ 0. As a fixed
// reference it inherits the noise of that one cell (its remapped offset ln(ρ_ref·c + ε) varies
// with θh through c = cos²θh, which Eq. (1) cannot absorb), hence the fit fits ρ_ref by default.
// (NJR15's median is a per-direction reference BRDF, a different construction; a median over
// the slice's cells would put half of them below zero, out of the model's reach.)
double defaultRhoRef(const std::vector<double>& slice);

// Lobe profile L(r²) with L(0) = 1; r² = u² + v² in units of the lobe's σ.
// Gaussian exp(−r²/2) (Filip et al. 2021, Eq. (1)); Cauchy 1/(1 + r²); Student-t
// (1 + r²/ν)^(−(ν+1)/2), which tends to the Gaussian as ν → ∞.
template <class T>
T evalLobe(LobeType lobe, T r2, double nu) {
    using std::exp;
    using std::pow;
    switch (lobe) {
    case LobeType::Cauchy:
        return T(1.0) / (T(1.0) + r2);
    case LobeType::StudentT:
        return pow(T(1.0) + r2 / nu, -(nu + 1.0) * 0.5);
    case LobeType::Gaussian:
    default:
        return exp(T(-0.5) * r2);
    }
}

// The value part of a scalar: itself for double, the `a` member for an automatic-differentiation
// jet (ceres::Jet), found without including Ceres.
inline double scalarPart(double x) { return x; }
template <class J>
auto scalarPart(const J& j) -> decltype(double(j.a)) {
    return j.a;
}

// Wrapped azimuth difference φ − μ in (−P/2, P/2] with period P = 2π, or π for the symmetric
// variant (a lobe at μ and its mirror at μ + π). The number of periods to subtract is a
// piecewise constant, so it is found on the value alone (GLSL: d − P·floor(d/P + 0.5)).
template <class T>
T wrappedAzimuthDelta(double phi, const T& mu, bool symmetric) {
    const double period = symmetric ? kPi : 2.0 * kPi;
    const T d = phi - mu;
    return d - period * std::floor(scalarPart(d) / period + 0.5);
}

// Eq. (1) of Filip et al. 2021 in the remapped domain, on a block `q` laid out as AnisoParamIndex
// but with the azimuthal widths given as precisions κφ = 1/σφ² in the kSigmaPhi1/kSigmaPhi2 slots:
// a1·L(θh²/σθ1² + Δ(φh, μφ1)²·κφ1) + a2·L((θh − μθ2)²/σθ2² + Δ(φh, μφ2)²·κφ2) + c·exp(w·θh).
// This is the form the fit optimises: κφ → 0 is a lobe flat in φh, approached with a non-zero
// derivative. The angles have their own scalar type A (double in the fit): they are data, not
// unknowns, and keeping them plain halves the cost of the automatic derivatives.
template <class T, class A>
T evalAnisoModelPrecision(const T* q, LobeType lobe, bool symmetric, double nu, A theta_h, A phi_h) {
    using std::exp;
    const T u1 = theta_h / q[kSigmaTheta1];
    const T d1 = wrappedAzimuthDelta(double(phi_h), q[kMuPhi1], symmetric);
    const T u2 = (theta_h - q[kMuTheta2]) / q[kSigmaTheta2];
    const T d2 = wrappedAzimuthDelta(double(phi_h), q[kMuPhi2], symmetric);
    return q[kA1] * evalLobe(lobe, u1 * u1 + d1 * d1 * q[kSigmaPhi1], nu) +
           q[kA2] * evalLobe(lobe, u2 * u2 + d2 * d2 * q[kSigmaPhi2], nu) + q[kC] * exp(q[kW] * theta_h);
}

// Eq. (1) on a parameter block `p` laid out as AnisoParamIndex (widths σ):
// a1·L(θh/σθ1, Δ(φh, μφ1)/σφ1) + a2·L((θh − μθ2)/σθ2, Δ(φh, μφ2)/σφ2) + c·exp(w·θh).
template <class T, class A>
T evalAnisoModel(const T* p, LobeType lobe, bool symmetric, double nu, A theta_h, A phi_h) {
    const T q[kAnisoParamCount] = {p[kA1], p[kSigmaTheta1], p[kMuPhi1], T(1.0) / (p[kSigmaPhi1] * p[kSigmaPhi1]),
                                   p[kA2], p[kMuTheta2],    p[kSigmaTheta2], p[kMuPhi2],
                                   T(1.0) / (p[kSigmaPhi2] * p[kSigmaPhi2]), p[kC], p[kW]};
    return evalAnisoModelPrecision<T, A>(q, lobe, symmetric, nu, theta_h, phi_h);
}

// The same on the params struct (remapped domain).
double evalAnisoModel(const AnisoModelParams& p, double theta_h, double phi_h);

// The model as a linear BRDF slice (1/sr, clamped at 0) on the grid's θh × φh, laid out as
// AngularGrid::anisoIndex. Cheap: called on every edit in the viewer.
std::vector<double> evaluateSlice(const AnisoModelParams& p, const AngularGrid& grid);
// The remapped model on the grid (what the fit compares with remap(slice)).
std::vector<double> evaluateSliceRemapped(const AnisoModelParams& p, const AngularGrid& grid);

// How a fit went; written into the params file next to the parameters.
struct FitSummary {
    double cost = 0.0;            // ½ Σ r² in the remapped domain (Ceres' convention)
    double rmseRemapped = 0.0;    // RMSE of remapped values
    double rmseLinear = 0.0;      // RMSE of linear BRDF values, 1/sr
    int iterations = 0;           // LM iterations of the winning start
    double timeMs = 0.0;          // wall time of the whole fit, all starts
    int starts = 0;               // starts tried
    int winningStart = 0;         // index of the start that won (0 = data-driven first guess)
    bool converged = false;       // Ceres reported convergence for the winning start
};

// Versioned JSON: {"version", "lobe", "symmetric", "nu", "rhoRef", "params": {...}, "fit": {...}};
// angles in degrees (keys ending in Deg), w per degree ("wPerDeg").
nlohmann::json paramsToJson(const AnisoModelParams& p, const FitSummary* fit = nullptr);
// FormatError naming the field when one is missing, of the wrong type, out of bounds or when the
// version is not kAnisoParamsVersion.
AnisoModelParams paramsFromJson(const nlohmann::json& j);
// The fit summary of a params file, when it holds one.
bool fitSummaryFromJson(const nlohmann::json& j, FitSummary& out);

AnisoModelParams loadParams(const std::filesystem::path& path);  // IoError / FormatError naming the file
void saveParams(const std::filesystem::path& path, const AnisoModelParams& p,
                const FitSummary* fit = nullptr);  // atomic: temp file + rename

// Edits (Filip et al. 2021, Sec. 8.2, Fig. 16). Each validates the result and throws ValueError
// naming the field when it leaves the bounds; `p` is unchanged then.
// setParam: a struct field name (a1, sigmaTheta1, ..., c, w, nu, rhoRef) or its JSON key;
// angles in degrees, w per degree, as in the file.
void setParam(AnisoModelParams& p, std::string_view name, double value);
// Multiplies the remapped amplitude a2 of the azimuthal highlight by k.
void scaleIntensity(AnisoModelParams& p, double k);
// Multiplies the azimuthal width σφ2 of the azimuthal highlight by k.
void scaleWidth(AnisoModelParams& p, double k);
// Rotates both lobes about the normal: μφ1 and μφ2 += angle (radians), wrapped to [0, 2π).
void rotate(AnisoModelParams& p, double angle);

// The fit at a glance (after Filip et al. 2021, Fig. 15): measured and fitted slices as heat
// maps over θh × φh in the remapped domain with their residual, and azimuthal profiles at a few
// θh (remapped and linear BRDF on a log axis) with the measured cells as dots and the model as
// lines. Display values for plot::savePng.
Image renderFitFigure(const AngularGrid& grid, const std::vector<double>& measured, const AnisoModelParams& fitted,
                      const FitSummary* summary, const std::string& title);

// Anisotropy transfer (Filip et al. 2021, Sec. 8.4). The source's azimuthal modulation
// M(θh, φh) = B_A,src(θh, φh) / B_A,src(θh, φ*_src), relative to its characteristic azimuth φ*
// (characteristicAzimuthIndex, kDefaultAzimuthRule), resampled onto the target's grid, is applied to the target's
// retro-reflective column B_C,target(θh, θd = 0) (luminance of the characteristic images at θd
// index 0) times `intensity`. The characteristic images are untouched; its azimuth label phi_h
// becomes the target-grid azimuth nearest φ*_src, where the new slice equals B_C (so the
// composition B_C·B_A/B_A(φ*) stays consistent). Any full reference set of the target is dropped.
Coating transferAnisotropy(const AngularGrid& sourceGrid, const AnisotropicSlice& source, const Coating& target,
                           double intensity = 1.0);
Coating transferAnisotropy(const AnisoModelParams& source, const Coating& target, double intensity = 1.0);

}  // namespace anicoat
