// The parameters of the parametric anisotropy model (Filip et al. 2021, Sec. 7, Eq. (1)): the
// struct, the eleven fitted ones as a block in a fixed order, and their documented bounds.
#pragma once

#include <array>
#include <cstddef>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/model/lobes.h"

namespace anicoat {

struct AnisoModelParams {
    LobeType lobe = lobeType<GaussianLobe>();
    bool symmetric = false;  // every lobe mirrored at μ + 180°: a two-fold (C2) material symmetry about the normal
    // Specular lobe, centred at θh = 0 (remapped amplitude, widths and azimuth in radians).
    double a1 = 3.0, sigmaTheta1 = degToRad(8.0), muPhi1 = 0.0, sigmaPhi1 = degToRad(60.0);
    // Azimuthal (anisotropic) highlight.
    double a2 = 1.0, muTheta2 = degToRad(30.0), sigmaTheta2 = degToRad(12.0), muPhi2 = 0.0, sigmaPhi2 = degToRad(25.0);
    // c·exp(w·θh): the decline of intensity with θh; w in 1/rad.
    double c = 2.0, w = -4.0;
    double nu = 4.0;      // Student-t degrees of freedom (fixed during a fit)
    double rhoRef = 0.0;  // remap reference ρ_ref in 1/sr (see remap)

    // Throws ValueError naming the field when a value is NaN or outside kAnisoBounds.
    void validate() const;
    bool operator==(const AnisoModelParams&) const = default;
};

// The eleven fitted parameters, in this order, as one block (what Ceres optimises).
enum AnisoParamIndex : std::size_t {
    kA1 = 0,
    kSigmaTheta1,
    kMuPhi1,
    kSigmaPhi1,
    kA2,
    kMuTheta2,
    kSigmaTheta2,
    kMuPhi2,
    kSigmaPhi2,
    kC,
    kW,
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
    bool angle;  // shown in degrees at the edges
};
extern const std::array<ParamBound, kAnisoParamCount> kAnisoBounds;
inline constexpr double kNuLower = 1.0, kNuUpper = 100.0;

}  // namespace anicoat
