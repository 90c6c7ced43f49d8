#include "anicoat/fit/fit_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <Eigen/Dense>
#include <ceres/ceres.h>

#include "anicoat/core/angles.h"
#include "anicoat/core/error.h"
#include "anicoat/core/parallel.h"

namespace anicoat::fit {

void FitOptions::validate() const {
    if (multiStart < 1 || multiStart > 1000)
        throw ValueError("fit: multiStart = " + std::to_string(multiStart) + " must be in [1, 1000]");
    if (maxIterations < 1 || maxIterations > 100000)
        throw ValueError("fit: maxIterations = " + std::to_string(maxIterations) + " must be in [1, 100000]");
    if (!std::isfinite(nu) || nu < kNuLower || nu > kNuUpper)
        throw ValueError("fit: nu = " + std::to_string(nu) + " must be in [1, 100]");
    if (rhoRef && (!std::isfinite(*rhoRef) || *rhoRef < 0.0))
        throw ValueError("fit: rhoRef = " + std::to_string(*rhoRef) + " must be finite and >= 0");
}

namespace {

// All residuals of the slice in one functor: one Jet pass per evaluation covers the 11 partials.
struct SliceResidual {
    const std::vector<double>* theta;
    const std::vector<double>* phi;
    const std::vector<double>* data;
    LobeType lobe;
    bool symmetric;
    double nu;

    template <class T>
    bool operator()(const T* p, T* r) const {
        const std::size_t n = data->size();
        for (std::size_t k = 0; k < n; ++k)
            r[k] = evalAnisoModel<T, double>(p, lobe, symmetric, nu, (*theta)[k], (*phi)[k]) - (*data)[k];
        return true;
    }
};

// Half width at half maximum of a lobe profile in units of σ: L(r²) = 1/2.
double hwhmFactor(LobeType lobe, double nu) {
    switch (lobe) {
    case LobeType::Cauchy: return 1.0;
    case LobeType::StudentT: return std::sqrt(nu * (std::pow(2.0, 2.0 / (nu + 1.0)) - 1.0));
    case LobeType::Gaussian:
    default: return std::sqrt(2.0 * std::log(2.0));
    }
}


// The bounds a fit enforces on a grid: kAnisoBounds, with the floors of the azimuthal widths and
// of σθ2 raised to half the grid step. A lobe narrower than that can fall between samples: the
// data cannot determine it, and the fit would otherwise park a tall spike of a heavy-tailed lobe
// between two columns, invisible on the grid but not on any finer one. σθ1 keeps its floor: the
// specular lobe is centred on the θh = 0 row, so a narrow one is a real, sampled peak.
struct FitBounds {
    AnisoParamBlock lower{}, upper{};
};

FitBounds fitBounds(const AngularGrid& grid) {
    FitBounds b;
    for (std::size_t i = 0; i < kAnisoParamCount; ++i) {
        b.lower[i] = kAnisoBounds[i].lower;
        b.upper[i] = kAnisoBounds[i].upper;
    }
    const double stepT = grid.nTheta_h() > 1
                             ? (grid.theta_h.back() - grid.theta_h.front()) / double(grid.nTheta_h() - 1)
                             : degToRad(5.0);
    const double stepP = 2.0 * kPi / double(std::max<std::size_t>(1, grid.nPhi_h()));
    b.lower[kSigmaTheta2] = std::max(b.lower[kSigmaTheta2], 0.5 * stepT);
    for (std::size_t i : {kSigmaPhi1, kSigmaPhi2}) b.lower[i] = std::max(b.lower[i], 0.5 * stepP);
    for (std::size_t i = 0; i < kAnisoParamCount; ++i) b.upper[i] = std::max(b.upper[i], b.lower[i]);
    return b;
}

// r² with L(r²) = q for q in (0, 1): the inverse of evalLobe.
double inverseLobe(LobeType lobe, double q, double nu) {
    switch (lobe) {
    case LobeType::Cauchy: return 1.0 / q - 1.0;
    case LobeType::StudentT: return nu * (std::pow(q, -2.0 / (nu + 1.0)) - 1.0);
    case LobeType::Gaussian:
    default: return -2.0 * std::log(q);
    }
}

// Keeps a start inside the bounds Ceres enforces (a start outside them is rejected).
void clampToBounds(AnisoParamBlock& b, const FitBounds& fb) {
    for (std::size_t i = 0; i < kAnisoParamCount; ++i) {
        if (i == kMuPhi1 || i == kMuPhi2) {
            b[i] = wrapAzimuth(b[i]);
            continue;
        }
        const double lo = fb.lower[i], hi = fb.upper[i];
        // Stay a hair inside: LM with bounds projects, and a start exactly on a bound of an
        // amplitude (a = 0) makes the lobe's other parameters invisible to the first step.
        const double margin = 1e-6 * (hi - lo);
        b[i] = std::clamp(b[i], lo + margin, hi - margin);
    }
}

// Full width at half maximum of the run of cells at or above `half` around index `peak`, along a
// line of `n` cells with spacing `step` (radians); `periodic` wraps around (the φh axis).
double halfMaxWidth(const std::vector<double>& line, std::size_t peak, double half, double step, bool periodic) {
    const std::size_t n = line.size();
    std::size_t count = 1;
    for (std::size_t s = 1; s < n; ++s) {  // to the right
        if (!periodic && peak + s >= n) break;
        if (line[(peak + s) % n] < half) break;
        ++count;
    }
    for (std::size_t s = 1; s < n && count < n; ++s) {  // to the left
        if (!periodic && s > peak) break;
        if (line[(peak + n - s) % n] < half) break;
        ++count;
    }
    return double(count) * step;
}

double meanStep(const std::vector<double>& axis, double fallback) {
    if (axis.size() < 2) return fallback;
    return (axis.back() - axis.front()) / double(axis.size() - 1);
}

struct Prepared {
    std::vector<double> theta, phi, remapped;
    FitBounds bounds;
};

Prepared prepare(const AngularGrid& grid, const std::vector<double>& slice, double rhoRef) {
    Prepared p;
    p.bounds = fitBounds(grid);
    const std::size_t n = grid.nTheta_h() * grid.nPhi_h();
    p.theta.resize(n);
    p.phi.resize(n);
    p.remapped.resize(n);
    for (std::size_t ih = 0; ih < grid.nTheta_h(); ++ih)
        for (std::size_t ip = 0; ip < grid.nPhi_h(); ++ip) {
            const std::size_t k = grid.anisoIndex(ih, ip);
            p.theta[k] = grid.theta_h[ih];
            p.phi[k] = grid.phi_h[ip];
            p.remapped[k] = remap(slice[k], grid.theta_h[ih], rhoRef);
        }
    return p;
}

void checkSlice(const AngularGrid& grid, const std::vector<double>& slice) {
    grid.validate();
    const std::size_t n = grid.nTheta_h() * grid.nPhi_h();
    if (slice.size() != n)
        throw ValueError("fit: the anisotropic slice has " + std::to_string(slice.size()) + " values, the grid needs " +
                         std::to_string(n));
    if (n < kAnisoParamCount + 1)
        throw ValueError("fit: the grid has " + std::to_string(n) + " cells, the model needs more than " +
                         std::to_string(kAnisoParamCount));
    for (std::size_t k = 0; k < n; ++k)
        if (!std::isfinite(slice[k]) || slice[k] < 0.0)
            throw ValueError("fit: slice value " + std::to_string(k) + " is negative, NaN or infinite");
}

// LM iterations of the scouting stage of each start.
constexpr int kScoutIterations = 10;

struct StartOutcome {
    AnisoParamBlock block{};
    double cost = std::numeric_limits<double>::infinity();
    int iterations = 0;
    bool converged = false;
};

StartOutcome solveFrom(const Prepared& prep, const FitOptions& options, AnisoParamBlock start, int maxIterations) {
    clampToBounds(start, prep.bounds);
    StartOutcome out;
    out.block = start;
    ceres::Problem problem;
    auto* cost = new ceres::AutoDiffCostFunction<SliceResidual, ceres::DYNAMIC, kAnisoParamCount>(
        new SliceResidual{&prep.theta, &prep.phi, &prep.remapped, options.lobe, options.symmetric, options.nu},
        static_cast<int>(prep.remapped.size()));
    problem.AddResidualBlock(cost, nullptr, out.block.data());
    for (std::size_t i = 0; i < kAnisoParamCount; ++i) {
        if (i == kMuPhi1 || i == kMuPhi2) continue;  // periodic, wrapped afterwards
        problem.SetParameterLowerBound(out.block.data(), int(i), prep.bounds.lower[i]);
        problem.SetParameterUpperBound(out.block.data(), int(i), prep.bounds.upper[i]);
    }
    ceres::Solver::Options so;
    so.minimizer_type = ceres::TRUST_REGION;
    so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = maxIterations;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    // Relative cost change of 1e-10: well below the 2% measurement noise, so further iterations
    // would not change the parameters beyond their standard errors.
    so.function_tolerance = 1e-10;
    so.parameter_tolerance = 1e-10;
    so.gradient_tolerance = 1e-12;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    out.cost = summary.final_cost;
    out.iterations = static_cast<int>(summary.iterations.size()) - 1;
    out.converged = summary.termination_type == ceres::CONVERGENCE;
    if (!std::isfinite(out.cost) || summary.termination_type == ceres::FAILURE) out.cost = std::numeric_limits<double>::infinity();
    return out;
}

// s²·(JᵀJ)⁺ diagonal at the solution, with the pseudo-inverse dropping directions whose
// eigenvalue is below 1e-12 of the largest (a lobe with a = 0 leaves its shape undetermined).
AnisoParamBlock standardErrors(const Prepared& prep, const FitOptions& options, AnisoParamBlock block, double cost) {
    const std::size_t n = prep.remapped.size();
    ceres::AutoDiffCostFunction<SliceResidual, ceres::DYNAMIC, kAnisoParamCount> fn(
        new SliceResidual{&prep.theta, &prep.phi, &prep.remapped, options.lobe, options.symmetric, options.nu},
        static_cast<int>(n));
    std::vector<double> residuals(n), jac(n * kAnisoParamCount);
    const double* params[] = {block.data()};
    double* jacs[] = {jac.data()};
    AnisoParamBlock se{};
    if (!fn.Evaluate(params, residuals.data(), jacs)) {
        se.fill(std::numeric_limits<double>::quiet_NaN());
        return se;
    }
    Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, kAnisoParamCount, Eigen::RowMajor>> J(jac.data(), long(n),
                                                                                               long(kAnisoParamCount));
    const Eigen::Matrix<double, kAnisoParamCount, kAnisoParamCount> JtJ = J.transpose() * J;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, kAnisoParamCount, kAnisoParamCount>> eig(JtJ);
    const auto& ev = eig.eigenvalues();
    const double cutoff = 1e-12 * ev.maxCoeff();
    Eigen::Matrix<double, kAnisoParamCount, 1> inv;
    for (int i = 0; i < int(kAnisoParamCount); ++i) inv[i] = ev[i] > cutoff ? 1.0 / ev[i] : 0.0;
    const Eigen::Matrix<double, kAnisoParamCount, kAnisoParamCount> cov =
        eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
    const double s2 = 2.0 * cost / double(n - kAnisoParamCount);
    for (std::size_t i = 0; i < kAnisoParamCount; ++i) se[i] = std::sqrt(std::max(0.0, s2 * cov(long(i), long(i))));
    return se;
}

}  // namespace

namespace {

// The data-driven guess; `modulationWidth` selects how σθ1 is estimated (see below).
AnisoModelParams dataGuess(const AngularGrid& grid, const std::vector<double>& remapped, const FitOptions& options,
                           double rhoRef, bool modulationWidth) {
    const std::size_t nT = grid.nTheta_h(), nP = grid.nPhi_h();
    ANICOAT_CHECK(remapped.size() == nT * nP, "initialGuess: slice size does not match the grid");
    const double stepT = meanStep(grid.theta_h, degToRad(5.0));
    const double stepP = nP > 0 ? 2.0 * kPi / double(nP) : degToRad(15.0);
    const double hw = hwhmFactor(options.lobe, options.nu);
    auto v = [&](std::size_t i, std::size_t j) { return remapped[grid.anisoIndex(i, j)]; };

    AnisoModelParams g;
    g.lobe = options.lobe;
    g.symmetric = options.symmetric;
    g.nu = options.nu;
    g.rhoRef = rhoRef;

    // Decline: least squares of ln(row minimum) against θh over the rows at θh ≥ 15°, where the
    // specular lobe (σθ1 of a few degrees) has died out, that stand clearly above zero (2% of the
    // largest such row minimum). Rows nearer the pole would let the decline absorb the specular
    // lobe when that is azimuthally broad.
    std::vector<double> rowMin(nT);
    for (std::size_t i = 0; i < nT; ++i) {
        double m = std::numeric_limits<double>::infinity();
        for (std::size_t j = 0; j < nP; ++j) m = std::min(m, v(i, j));
        rowMin[i] = m;
    }
    std::size_t iDecline = 0;
    while (iDecline < nT && grid.theta_h[iDecline] < degToRad(15.0) - 1e-9) ++iDecline;
    if (nT - iDecline < 2) iDecline = nT > 2 ? 1 : 0;
    const double maxRowMin = *std::max_element(rowMin.begin() + long(iDecline), rowMin.end());
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int cnt = 0;
    for (std::size_t i = iDecline; i < nT; ++i)
        if (rowMin[i] > 0.02 * maxRowMin && rowMin[i] > 1e-6) {
            const double x = grid.theta_h[i], y = std::log(rowMin[i]);
            sx += x; sy += y; sxx += x * x; sxy += x * y; ++cnt;
        }
    if (cnt >= 2 && sxx * cnt - sx * sx > 1e-12) {
        g.w = (cnt * sxy - sx * sy) / (cnt * sxx - sx * sx);
        g.c = std::exp((sy - g.w * sx) / cnt);
    } else {
        g.w = -3.0;
        g.c = std::max(0.05, maxRowMin);
    }
    g.w = std::clamp(g.w, kAnisoBounds[kW].lower, kAnisoBounds[kW].upper);
    // The decline must leave room for the specular lobe at θh = 0: at most half of that row's peak.
    {
        double peak0 = 0.0;
        for (std::size_t j = 0; j < nP; ++j) peak0 = std::max(peak0, v(0, j));
        const double at0 = g.c * std::exp(g.w * grid.theta_h[0]);
        if (peak0 > 0.0 && at0 > 0.5 * peak0) g.c *= 0.5 * peak0 / at0;
    }
    g.c = std::clamp(g.c, 0.01, kAnisoBounds[kC].upper);
    auto decline = [&](double theta) { return g.c * std::exp(g.w * theta); };

    // Specular lobe: the θh = 0 row's excess over the decline.
    std::vector<double> row0(nP);
    std::size_t j1 = 0;
    for (std::size_t j = 0; j < nP; ++j) {
        row0[j] = v(0, j) - decline(grid.theta_h[0]);
        if (row0[j] > row0[j1]) j1 = j;
    }
    const double rowMax = row0[j1], rowLo = *std::min_element(row0.begin(), row0.end());
    g.a1 = std::max(0.05, rowMax);
    g.muPhi1 = grid.phi_h[j1];
    if (rowMax - rowLo < 0.05 * std::abs(rowMax) + 1e-9) {
        g.sigmaPhi1 = degToRad(180.0);  // flat row: an azimuthally broad specular lobe
    } else {
        const double fwhm = halfMaxWidth(row0, j1, 0.5 * (rowMax + rowLo), stepP, true);
        g.sigmaPhi1 = 0.5 * fwhm / hw;
    }
    {
        std::vector<double> col(nT);
        for (std::size_t i = 0; i < nT; ++i) col[i] = v(i, j1) - decline(grid.theta_h[i]);
        // Two estimates of σθ1, each a start of the fit. (a) The half-maximum run down the column
        // from the θh = 0 row: robust, but quantised to the θh step. (b) The lobe's azimuthal
        // modulation (max − min over φh) falls from that row to the next by q = L(θ1²/σθ1²) for a
        // separable lobe, free of the φ-independent decline; inverting the profile gives σθ1
        // unquantised, but only where the first row has azimuthal structure.
        double m0 = 0.0, m1 = 0.0;
        if (nT > 1) {
            double lo0 = v(0, 0), hi0 = lo0, lo1 = v(1, 0), hi1 = lo1;
            for (std::size_t j = 1; j < nP; ++j) {
                lo0 = std::min(lo0, v(0, j));
                hi0 = std::max(hi0, v(0, j));
                lo1 = std::min(lo1, v(1, j));
                hi1 = std::max(hi1, v(1, j));
            }
            m0 = hi0 - lo0;
            m1 = hi1 - lo1;
        }
        if (modulationWidth && nT > 1 && m0 > 0.1 * std::abs(rowMax + decline(grid.theta_h[0])) && m1 < m0) {
            const double q = std::clamp(m1 / m0, 1e-3, 0.99);
            g.sigmaTheta1 = (grid.theta_h[1] - grid.theta_h[0]) / std::sqrt(inverseLobe(options.lobe, q, options.nu));
        } else {
            const double halfWidth = halfMaxWidth(col, 0, 0.5 * col[0], stepT, false) - 0.5 * stepT;
            g.sigmaTheta1 = std::max(0.5 * stepT, halfWidth) / hw;
        }
    }

    // Azimuthal lobe: the peak of what is left after the decline and the specular lobe guess,
    // searched from the second θh row on (the first is the specular highlight itself).
    const AnisoParamBlock b1 = [&] {
        AnisoModelParams q = g;
        q.a2 = 0.0;
        AnisoParamBlock b = toBlock(q);
        clampToBounds(b, fitBounds(grid));
        b[kA2] = 0.0;
        return b;
    }();
    std::vector<double> rest(nT * nP);
    for (std::size_t i = 0; i < nT; ++i)
        for (std::size_t j = 0; j < nP; ++j)
            rest[grid.anisoIndex(i, j)] =
                v(i, j) - evalAnisoModel<double, double>(b1.data(), g.lobe, g.symmetric, g.nu, grid.theta_h[i], grid.phi_h[j]);
    // Past the specular lobe's reach (2σθ1), so that its spill into the next rows is not taken
    // for the azimuthal highlight.
    std::size_t iStart = nT > 2 ? 1 : 0;
    while (modulationWidth && iStart + 1 < nT && grid.theta_h[iStart] - grid.theta_h[0] < 2.0 * g.sigmaTheta1) ++iStart;
    std::size_t i2 = iStart, j2 = 0;
    for (std::size_t i = iStart; i < nT; ++i)
        for (std::size_t j = 0; j < nP; ++j)
            if (rest[grid.anisoIndex(i, j)] > rest[grid.anisoIndex(i2, j2)]) {
                i2 = i;
                j2 = j;
            }
    const double peak = rest[grid.anisoIndex(i2, j2)];
    g.a2 = std::max(0.05, peak);
    g.muTheta2 = grid.theta_h[i2];
    g.muPhi2 = grid.phi_h[j2];
    {
        std::vector<double> row(nP), col(nT);
        for (std::size_t j = 0; j < nP; ++j) row[j] = rest[grid.anisoIndex(i2, j)];
        for (std::size_t i = 0; i < nT; ++i) col[i] = rest[grid.anisoIndex(i, j2)];
        const double half = 0.5 * peak;
        g.sigmaPhi2 = peak > 0.0 ? 0.5 * halfMaxWidth(row, j2, half, stepP, true) / hw : degToRad(30.0);
        g.sigmaTheta2 = peak > 0.0 ? 0.5 * halfMaxWidth(col, i2, half, stepT, false) / hw : degToRad(10.0);
    }
    AnisoParamBlock b = toBlock(g);
    clampToBounds(b, fitBounds(grid));
    fromBlock(b, g);
    return g;
}

}  // namespace

AnisoModelParams initialGuess(const AngularGrid& grid, const std::vector<double>& remapped, const FitOptions& options,
                              double rhoRef) {
    return dataGuess(grid, remapped, options, rhoRef, false);
}

double sliceCost(const AnisoModelParams& params, const AngularGrid& grid, const std::vector<double>& slice) {
    checkSlice(grid, slice);
    const std::vector<double> model = evaluateSliceRemapped(params, grid);
    double cost = 0.0;
    for (std::size_t ih = 0; ih < grid.nTheta_h(); ++ih)
        for (std::size_t ip = 0; ip < grid.nPhi_h(); ++ip) {
            const std::size_t k = grid.anisoIndex(ih, ip);
            const double r = model[k] - remap(slice[k], grid.theta_h[ih], params.rhoRef);
            cost += 0.5 * r * r;
        }
    return cost;
}

FitResult fitAnisotropicSlice(const AngularGrid& grid, const std::vector<double>& slice, const FitOptions& options) {
    const auto t0 = std::chrono::steady_clock::now();
    options.validate();
    checkSlice(grid, slice);
    const double rhoRef = options.rhoRef ? *options.rhoRef : defaultRhoRef(slice);
    const Prepared prep = prepare(grid, slice, rhoRef);

    FitResult result;
    result.firstGuess = initialGuess(grid, prep.remapped, options, rhoRef);
    const AnisoParamBlock guess = toBlock(result.firstGuess);

    // Starts: 0 the data-driven guess; 1 its azimuthal lobe mirrored at μφ2 + 180° (the data's
    // secondary peak on two-sided coatings); 2 the guess with σθ1 from the azimuthal modulation;
    // then random perturbations of the first guess: azimuths by up to ±60°, widths and
    // amplitudes by factors e^±0.7 and e^±0.5, μθ2 by ±10°.
    std::mt19937_64 rng(options.seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    // Stage 1 runs every start for a short budget, stage 2 continues the best one to convergence:
    // a start heading for a poor local minimum is not worth 100 iterations. 10 LM iterations
    // separate the basins on the test draws (the recovery test passes 20/20 with 10 and with 20)
    // and make the complete fit 1.6x faster than 20.
    const int shortBudget = std::min(options.maxIterations, kScoutIterations);
    std::vector<AnisoParamBlock> starts(std::size_t(options.multiStart), guess);
    const AnisoParamBlock altGuess =
        options.multiStart > 2 ? toBlock(dataGuess(grid, prep.remapped, options, rhoRef, true)) : guess;
    for (int s = 1; s < options.multiStart; ++s) {
        AnisoParamBlock& start = starts[std::size_t(s)];
        if (s == 1) {
            start[kMuPhi2] += kPi;
            continue;
        }
        if (s == 2) {
            start = altGuess;
            continue;
        }
        start[kMuPhi1] += degToRad(60.0) * u(rng);
        start[kMuPhi2] += degToRad(60.0) * u(rng);
        for (std::size_t i : {kSigmaTheta1, kSigmaPhi1, kSigmaTheta2, kSigmaPhi2}) start[i] *= std::exp(0.7 * u(rng));
        for (std::size_t i : {kA1, kA2, kC}) start[i] *= std::exp(0.5 * u(rng));
        start[kMuTheta2] += degToRad(10.0) * u(rng);
        start[kW] *= std::exp(0.5 * u(rng));
    }
    // The starts are independent problems: spread over the cores; the result does not depend on
    // the order in which they finish.
    std::vector<StartOutcome> outcomes(starts.size());
    parallelFor(starts.size(), [&](std::size_t s) { outcomes[s] = solveFrom(prep, options, starts[s], shortBudget); });
    StartOutcome best;
    int bestIndex = -1;
    for (std::size_t s = 0; s < outcomes.size(); ++s) {
        result.startCosts.push_back(outcomes[s].cost);
        result.totalIterations += outcomes[s].iterations;
        if (outcomes[s].cost < best.cost) {  // strict: ties go to the earlier start
            best = outcomes[s];
            bestIndex = int(s);
        }
    }
    if (bestIndex < 0) throw FitError("fit: no start of the Levenberg-Marquardt fit reached a finite cost");
    if (!best.converged && options.maxIterations > shortBudget) {
        const int used = best.iterations;
        StartOutcome refined = solveFrom(prep, options, best.block, options.maxIterations - used);
        result.totalIterations += refined.iterations;
        if (refined.cost <= best.cost) {
            refined.iterations += used;
            best = refined;
        }
    }

    result.params = result.firstGuess;
    fromBlock(best.block, result.params);
    result.standardErrors = standardErrors(prep, options, best.block, best.cost);

    FitSummary& sum = result.summary;
    sum.cost = best.cost;
    sum.iterations = best.iterations;
    sum.converged = best.converged;
    sum.starts = options.multiStart;
    sum.winningStart = bestIndex;
    const std::size_t n = slice.size();
    sum.rmseRemapped = std::sqrt(2.0 * best.cost / double(n));
    const std::vector<double> linear = evaluateSlice(result.params, grid);
    double se = 0.0;
    for (std::size_t k = 0; k < n; ++k) se += (linear[k] - slice[k]) * (linear[k] - slice[k]);
    sum.rmseLinear = std::sqrt(se / double(n));
    sum.timeMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return result;
}

BestLobeReport fitBestLobe(const AngularGrid& grid, const std::vector<double>& slice, const FitOptions& options) {
    BestLobeReport report;
    for (LobeType lobe : {LobeType::Gaussian, LobeType::Cauchy, LobeType::StudentT}) {
        FitOptions o = options;
        o.lobe = lobe;
        report.fits.push_back({lobe, fitAnisotropicSlice(grid, slice, o)});
    }
    for (std::size_t i = 1; i < report.fits.size(); ++i)
        if (report.fits[i].result.summary.rmseRemapped < report.fits[report.best].result.summary.rmseRemapped)
            report.best = i;
    return report;
}

}  // namespace anicoat::fit
