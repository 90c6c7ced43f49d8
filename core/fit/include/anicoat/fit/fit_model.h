// Fitting of the parametric anisotropy model (Filip et al. 2021, Sec. 7, Eq. (1)) to a measured
// anisotropic slice: Levenberg–Marquardt (Ceres) with automatic differentiation of the templated
// model, documented bounds, a data-driven first guess and multi-start; the best cost wins.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "anicoat/core/aniso_model.h"
#include "anicoat/core/grid.h"

namespace anicoat::fit {

struct FitOptions {
    LobeType lobe = LobeType::Gaussian;
    bool symmetric = false;
    int multiStart = 8;          // starts in all: the data-driven guess, its mirror, then perturbations
    int maxIterations = 100;     // per start (MATLAB's default was 400; LM converges in far fewer here)
    std::uint64_t seed = 1;      // of the perturbed starts
    double nu = 4.0;             // Student-t degrees of freedom (not fitted)
    std::optional<double> rhoRef;  // remap reference; defaultRhoRef(slice) when empty

    // ValueError naming the option when out of range.
    void validate() const;
};

struct FitResult {
    AnisoModelParams params;     // the winner, azimuths wrapped to [0, 2π)
    FitSummary summary;
    AnisoModelParams firstGuess; // the data-driven first guess (start 0)
    // Standard errors of the winner's parameter block (AnisoParamIndex order, internal units),
    // from s²·(JᵀJ)⁺ at the solution with s² = 2·cost / (N − P).
    AnisoParamBlock standardErrors{};
    std::vector<double> startCosts;  // final cost of every start
    int totalIterations = 0;         // LM iterations of all starts and the refinement together
};

// The data-driven first guess from the remapped slice: the decline c·exp(w·θh) from the row
// minima, the specular lobe from the θh = 0 row, the azimuthal lobe at the peak of what is left.
AnisoModelParams initialGuess(const AngularGrid& grid, const std::vector<double>& remapped, const FitOptions& options,
                              double rhoRef);

// Fits the slice (linear BRDF values in AngularGrid::anisoIndex layout). Throws ValueError for bad
// options or a slice that does not match the grid, FitError when no start yields a usable solution.
FitResult fitAnisotropicSlice(const AngularGrid& grid, const std::vector<double>& slice, const FitOptions& options);

// Cost ½ Σ (model − remap(slice))² of given params on a slice (with params.rhoRef), as the fit counts it.
double sliceCost(const AnisoModelParams& params, const AngularGrid& grid, const std::vector<double>& slice);

// Fits every lobe type with the same options (lobe ignored) and reports which fits best.
struct LobeFit {
    LobeType lobe;
    FitResult result;
};
struct BestLobeReport {
    std::vector<LobeFit> fits;  // Gaussian, Cauchy, Student-t
    std::size_t best = 0;       // index into fits of the lowest remapped RMSE
};
BestLobeReport fitBestLobe(const AngularGrid& grid, const std::vector<double>& slice, const FitOptions& options);

}  // namespace anicoat::fit
