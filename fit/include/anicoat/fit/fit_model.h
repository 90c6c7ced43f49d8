// Fitting of the parametric anisotropy model (Filip et al. 2021, Sec. 7, Eq. (1)) to a measured
// anisotropic slice: Levenberg–Marquardt (Ceres) with automatic differentiation of the templated
// model, documented bounds, the remap reference ρ_ref fitted with the lobes, and a multi-start in
// which every start runs to convergence; the lowest cost wins.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/geometry/grid.h"

namespace anicoat::fit {

struct FitOptions {
    LobeType lobe = lobeType<GaussianLobe>();
    bool symmetric = false;
    // Starts run to convergence: the two data-driven guesses, then the structured starts (μφ2 at
    // every grid azimuth, narrow and wide specular lobe, flat and peaked azimuthal widths) that
    // score best after their amplitudes are solved linearly, then seeded perturbations if more
    // are asked for than there are structured starts.
    int multiStart = 8;
    int maxIterations = 100;  // LM iterations per start (MATLAB's default was 400)
    std::uint64_t seed = 1;   // of the perturbed starts (only used past the structured ones)
    double nu = 4.0;          // Student-t degrees of freedom (not fitted)
    // The remap reference. Empty: fitted as a twelfth parameter (started at the slice minimum).
    // Set: held fixed at that value (defaultRhoRef(slice) reproduces the older fixed choice).
    std::optional<double> rhoRef;

    // ValueError naming the option when out of range.
    void validate() const;
};

struct FitResult {
    AnisoModelParams params;  // the winner, azimuths wrapped to [0, 2π)
    FitSummary summary;
    AnisoModelParams firstGuess;  // the data-driven first guess (start 0)
    // Standard errors of the winner's parameter block (AnisoParamIndex order, radians and 1/rad),
    // from the heteroscedasticity-consistent sandwich covariance (JᵀJ)⁺JᵀD(r²/(1 − h)²)J(JᵀJ)⁺ at
    // the solution (HC3, h the leverage of each cell); and of ρ_ref (0 when fixed).
    AnisoParamBlock standardErrors{};
    double rhoRefStandardError = 0.0;
    std::vector<double> startCosts;  // final cost of every converged start
    int totalIterations = 0;         // LM iterations of all starts together
    int candidatesScreened = 0;      // structured starts scored before the converged ones were chosen
};

// The data-driven first guess from the remapped slice: the decline c·exp(w·θh) from the row
// minima, the specular lobe from the θh = 0 row, the azimuthal lobe at the peak of what is left.
AnisoModelParams initialGuess(const AngularGrid& grid, const std::vector<double>& remapped, const FitOptions& options,
                              double rhoRef);

// Fits the slice (linear BRDF values in AngularGrid::anisoIndex layout). Throws ValueError for bad
// options or a slice that does not match the grid, FitError when no start yields a usable solution.
FitResult fitAnisotropicSlice(const AngularGrid& grid, const std::vector<double>& slice, const FitOptions& options);

// One Levenberg–Marquardt run to convergence from `start` (its lobe, symmetric and nu are
// replaced by the options'; its rhoRef is the starting value when options.rhoRef is empty).
// The building block of the multi-start, exposed for dense searches and the benchmark.
FitResult fitFromStart(const AngularGrid& grid, const std::vector<double>& slice, const FitOptions& options,
                       const AnisoModelParams& start);

// Cost ½ Σ (model − remap(slice))² of given params on a slice (with params.rhoRef), as the fit counts it.
double sliceCost(const AnisoModelParams& params, const AngularGrid& grid, const std::vector<double>& slice);

// Largest difference, relative to 1 + |value|, between the fit's hand-written Jacobian (and
// residuals) and automatic differentiation of the model at `at` (internal block: κφ for the
// azimuthal widths, and ln ρ_ref when it is fitted). For the tests.
double jacobianMismatch(const AngularGrid& grid, const std::vector<double>& slice, const FitOptions& options,
                        const AnisoModelParams& at);

// Fits every lobe type of `lobes` with the same options (lobe ignored) and reports which fits best.
struct LobeFit {
    LobeType lobe;
    FitResult result;
};
struct BestLobeReport {
    std::vector<LobeFit> fits;  // in the order of the list
    std::size_t best = 0;       // index into fits of the lowest remapped RMSE
};
BestLobeReport fitBestLobe(const AngularGrid& grid, const std::vector<double>& slice, const FitOptions& options,
                           std::span<const LobeType> lobes = kLobes);

}  // namespace anicoat::fit
