#include "anicoat/fit/fit_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <string>

#include <Eigen/Dense>
#include <ceres/ceres.h>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/util/parallel.h"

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

// The block Ceres optimises: AnisoParamBlock with the azimuthal widths replaced by their
// precisions κφ = 1/σφ² (evalAnisoModelPrecision). κφ = 0 is a lobe flat in φh and the model's
// derivative there is not zero, so LM can reach and leave an isotropic lobe; in σφ the flat
// lobe is at infinity and the derivative vanishes on the way.
using Internal = AnisoParamBlock;

// The amplitudes a1, a2 and c are optimised as their logarithms, for the same reason as ρ_ref
// (SliceResidual): an amplitude that wants to be 0 then approaches it without an active bound.
constexpr std::array<std::size_t, 3> kAmplitudes = {kA1, kA2, kC};
constexpr double kTinyAmplitude = 1e-12;

Internal toInternal(const AnisoParamBlock& b) {
    Internal q = b;
    q[kSigmaPhi1] = 1.0 / (b[kSigmaPhi1] * b[kSigmaPhi1]);
    q[kSigmaPhi2] = 1.0 / (b[kSigmaPhi2] * b[kSigmaPhi2]);
    for (std::size_t i : kAmplitudes) q[i] = std::log(std::max(b[i], kTinyAmplitude));
    return q;
}

AnisoParamBlock fromInternal(const Internal& q) {
    AnisoParamBlock b = q;
    // Clamped: at the κ bounds the round trip 1/√(1/σ²) may land an ulp outside [σ_lo, σ_hi].
    for (std::size_t i : {kSigmaPhi1, kSigmaPhi2})
        b[i] = std::clamp(1.0 / std::sqrt(q[i]), kAnisoBounds[i].lower, kAnisoBounds[i].upper);
    for (std::size_t i : kAmplitudes) b[i] = std::min(std::exp(q[i]), kAnisoBounds[i].upper);
    return b;
}

// Everything the residuals need, per cell: the angles, the remap's cosine factor and
// ln(ρ·c + ε), the data part of remap(ρ, θh, ρ_ref) = ln(ρ·c + ε) − ln(ρ_ref·c + ε).
// Laid out as AngularGrid::anisoIndex (θh-major); the axes are kept too, because the angle terms
// of the residuals depend on the row or the column alone and SliceCost computes them once each.
struct Cells {
    std::vector<double> theta, phi, cosf, lnData;
    std::vector<double> rowTheta, rowCosf, colPhi;  // θh, the remap's cosine factor; φh
};

// All residuals of the slice in one functor: one Jet pass per evaluation covers the partials of
// the 11 model parameters and ρ_ref. Residual = model − remap(ρ, θh, ρ_ref). A fitted ρ_ref is
// optimised as s = ln ρ_ref (`logRef`): unbounded, so that a reference that wants to go to 0
// (where ρ_ref·c ≪ ε no longer matters) does not sit on an active bound. Ceres' bounded LM only
// projects its steps, and with ρ_ref on its bound at 0 it crawled along the ring–decline valley
// of the isotropic presets for hundreds of iterations, stopping 1–3% above the minimum.
struct SliceResidual {
    const Cells* cells;
    LobeType lobe;
    bool symmetric;
    double nu;
    bool logRef;

    template <class T>
    bool operator()(const T* q, const T* ref, T* r) const {
        using std::exp;
        using std::log;
        const std::size_t n = cells->lnData.size();
        const T rho = logRef ? exp(ref[0]) : ref[0];
        T p[kAnisoParamCount];
        for (std::size_t i = 0; i < kAnisoParamCount; ++i) p[i] = q[i];
        for (std::size_t i : kAmplitudes) p[i] = exp(q[i]);
        for (std::size_t k = 0; k < n; ++k)
            r[k] = evalAnisoModelPrecision<T, double>(p, lobe, symmetric, nu, cells->theta[k], cells->phi[k]) +
                   log(rho * cells->cosf[k] + kRemapEpsilon) - cells->lnData[k];
        return true;
    }
};

using AutoDiffSliceCost = ceres::AutoDiffCostFunction<SliceResidual, ceres::DYNAMIC, kAnisoParamCount, 1>;

// The same residuals with their Jacobian written out: the functor above, differentiated by
// hand, about twice as fast per LM iteration as the automatic derivatives, which dominated the
// time of a fit. The test "the analytic Jacobian of the fit matches automatic differentiation"
// keeps the two equal.
class SliceCost final : public ceres::CostFunction {
public:
    SliceCost(const Cells* cells, LobeType lobe, bool symmetric, double nu, bool logRef)
        : m_cells(cells), m_lobe(lobe), m_symmetric(symmetric), m_nu(nu), m_logRef(logRef) {
        set_num_residuals(int(cells->lnData.size()));
        mutable_parameter_block_sizes()->push_back(int(kAnisoParamCount));
        mutable_parameter_block_sizes()->push_back(1);
    }

    bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
        double q[kAnisoParamCount];
        for (std::size_t i = 0; i < kAnisoParamCount; ++i) q[i] = parameters[0][i];
        for (std::size_t i : kAmplitudes) q[i] = std::exp(q[i]);
        const double ref = m_logRef ? std::exp(parameters[1][0]) : parameters[1][0];
        const Cells& c = *m_cells;
        const std::size_t nT = c.rowTheta.size(), nP = c.colPhi.size();
        double* J = jacobians ? jacobians[0] : nullptr;
        double* Jr = jacobians ? jacobians[1] : nullptr;
        const double is1 = 1.0 / q[kSigmaTheta1], is2 = 1.0 / q[kSigmaTheta2];
        // The terms of one row (θh) and of one column (φh), each computed once: the decline, the
        // remap reference's ln(ρ_ref·c + ε) and the lobes' squared distances and their partials.
        // Every cell then combines them with the same operations in the same order as the direct
        // formula, so the result is the same to the bit.
        m_rows.resize(nT);
        m_cols.resize(nP);
        for (std::size_t i = 0; i < nT; ++i) {
            const double th = c.rowTheta[i];
            Row& r = m_rows[i];
            const double u1 = th * is1;
            const double u2 = (th - q[kMuTheta2]) * is2;
            r.u1u1 = u1 * u1;
            r.u2u2 = u2 * u2;
            r.dSigmaTheta1 = -2.0 * u1 * u1 * is1;
            r.dMuTheta2 = -2.0 * u2 * is2;
            r.dSigmaTheta2 = -2.0 * u2 * u2 * is2;
            const double e = std::exp(q[kW] * th);
            r.decline = q[kC] * e;
            r.dW = q[kC] * th * e;
            const double den = ref * c.rowCosf[i] + kRemapEpsilon;
            r.lnRef = std::log(den);
            r.dRef = (m_logRef ? ref : 1.0) * c.rowCosf[i] / den;
        }
        for (std::size_t j = 0; j < nP; ++j) {
            Col& a = m_cols[j];
            a.d1 = wrappedAzimuthDelta(c.colPhi[j], q[kMuPhi1], m_symmetric);
            a.d2 = wrappedAzimuthDelta(c.colPhi[j], q[kMuPhi2], m_symmetric);
            a.d1d1k = a.d1 * a.d1 * q[kSigmaPhi1];
            a.d2d2k = a.d2 * a.d2 * q[kSigmaPhi2];
            a.dMuPhi1 = -2.0 * a.d1 * q[kSigmaPhi1];
            a.dMuPhi2 = -2.0 * a.d2 * q[kSigmaPhi2];
        }
        // The lobe profiles of a row in one call each: L and dL/d(r²) of both lobes.
        m_lobeRow.resize(6 * nP);
        double *r1 = m_lobeRow.data(), *r2 = r1 + nP, *v1 = r2 + nP, *v2 = v1 + nP, *sl1 = v2 + nP, *sl2 = sl1 + nP;
        const LobeProfile& lobe = m_lobe.profile();
        for (std::size_t i = 0; i < nT; ++i) {
            const Row& r = m_rows[i];
            for (std::size_t j = 0; j < nP; ++j) {
                r1[j] = r.u1u1 + m_cols[j].d1d1k;
                r2[j] = r.u2u2 + m_cols[j].d2d2k;
            }
            lobe.valuesAndSlopes(r1, nP, m_nu, v1, sl1);
            lobe.valuesAndSlopes(r2, nP, m_nu, v2, sl2);
            for (std::size_t j = 0; j < nP; ++j) {
                const Col& a = m_cols[j];
                const std::size_t k = i * nP + j;
                const double l1 = v1[j], s1 = sl1[j], l2 = v2[j], s2 = sl2[j];
                residuals[k] = q[kA1] * l1 + q[kA2] * l2 + r.decline + r.lnRef - c.lnData[k];
                if (J) {
                    double* row = J + k * kAnisoParamCount;
                    const double g1 = q[kA1] * s1, g2 = q[kA2] * s2;
                    row[kA1] = q[kA1] * l1;  // d/d(ln a1)
                    row[kSigmaTheta1] = g1 * r.dSigmaTheta1;
                    row[kMuPhi1] = g1 * a.dMuPhi1;
                    row[kSigmaPhi1] = g1 * a.d1 * a.d1;
                    row[kA2] = q[kA2] * l2;
                    row[kMuTheta2] = g2 * r.dMuTheta2;
                    row[kSigmaTheta2] = g2 * r.dSigmaTheta2;
                    row[kMuPhi2] = g2 * a.dMuPhi2;
                    row[kSigmaPhi2] = g2 * a.d2 * a.d2;
                    row[kC] = r.decline;
                    row[kW] = r.dW;
                }
                if (Jr) Jr[k] = r.dRef;
                // A step to an overflowing amplitude or reference: reported as a failed evaluation,
                // which LM answers with a shorter step (and no log output).
                if (!std::isfinite(residuals[k])) return false;
            }
        }
        return true;
    }

private:
    struct Row {
        double u1u1, u2u2, dSigmaTheta1, dMuTheta2, dSigmaTheta2, decline, dW, lnRef, dRef;
    };
    struct Col {
        double d1, d2, d1d1k, d2d2k, dMuPhi1, dMuPhi2;
    };
    const Cells* m_cells;
    mutable std::vector<Row> m_rows;  // scratch of Evaluate; one SliceCost serves one solver thread
    mutable std::vector<Col> m_cols;
    mutable std::vector<double> m_lobeRow;
    LobeType m_lobe;
    bool m_symmetric;
    double m_nu;
    bool m_logRef;
};

// The bounds a fit enforces on a grid (internal block, κφ for the azimuthal widths): kAnisoBounds,
// with the floors of the azimuthal widths and of σθ2 raised to half the grid step. A lobe
// narrower than that can fall between samples: the data cannot determine it, and the fit would
// otherwise park a tall spike of a heavy-tailed lobe between two columns, invisible on the grid
// but not on any finer one. σθ1 keeps its floor: the specular lobe is centred on the θh = 0
// row, so a narrow one is a real, sampled peak. (A fitted ρ_ref is unbounded in ln ρ_ref.)
struct FitBounds {
    Internal lower{}, upper{};
};

FitBounds fitBounds(const AngularGrid& grid) {
    AnisoParamBlock lo{}, hi{};
    for (std::size_t i = 0; i < kAnisoParamCount; ++i) {
        lo[i] = kAnisoBounds[i].lower;
        hi[i] = kAnisoBounds[i].upper;
    }
    const double stepT = grid.nTheta_h() > 1
                             ? (grid.theta_h.back() - grid.theta_h.front()) / double(grid.nTheta_h() - 1)
                             : degToRad(5.0);
    const double stepP = 2.0 * kPi / double(std::max<std::size_t>(1, grid.nPhi_h()));
    lo[kSigmaTheta2] = std::max(lo[kSigmaTheta2], 0.5 * stepT);
    for (std::size_t i : {kSigmaPhi1, kSigmaPhi2}) lo[i] = std::max(lo[i], 0.5 * stepP);
    for (std::size_t i = 0; i < kAnisoParamCount; ++i) hi[i] = std::max(hi[i], lo[i]);
    FitBounds b;
    b.lower = lo;
    b.upper = hi;
    for (std::size_t i : {kSigmaPhi1, kSigmaPhi2}) {  // κ = 1/σ² reverses the order
        b.lower[i] = 1.0 / (hi[i] * hi[i]);
        b.upper[i] = 1.0 / (lo[i] * lo[i]);
    }
    for (std::size_t i : kAmplitudes) {  // ln a: no lower bound
        b.lower[i] = -std::numeric_limits<double>::infinity();
        b.upper[i] = std::log(hi[i]);
    }
    return b;
}

// Keeps a start inside the bounds Ceres enforces (a start outside them is rejected).
void clampToBounds(Internal& q, const FitBounds& fb) {
    for (std::size_t i = 0; i < kAnisoParamCount; ++i) {
        if (i == kMuPhi1 || i == kMuPhi2) {
            q[i] = wrapAzimuth(q[i]);
            continue;
        }
        const double lo = fb.lower[i], hi = fb.upper[i];
        if (!std::isfinite(lo)) {  // a log amplitude
            q[i] = std::min(q[i], hi - 1e-6);
            continue;
        }
        // Stay a hair inside: LM with bounds projects, and a start exactly on a bound of an
        // amplitude (a = 0) makes the lobe's other parameters invisible to the first step.
        const double margin = 1e-6 * (hi - lo);
        q[i] = std::clamp(q[i], lo + margin, hi - margin);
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
    Cells cells;
    std::vector<double> remapped;  // remap(slice) with the starting ρ_ref (for the guesses)
    FitBounds bounds;
    double rhoRef0 = 0.0;  // starting (or fixed) ρ_ref
    bool fitRef = true;
};

Prepared prepare(const AngularGrid& grid, const std::vector<double>& slice, const FitOptions& options) {
    Prepared p;
    p.fitRef = !options.rhoRef;
    p.rhoRef0 = options.rhoRef ? *options.rhoRef : defaultRhoRef(slice);
    p.bounds = fitBounds(grid);
    const std::size_t n = grid.nTheta_h() * grid.nPhi_h();
    Cells& c = p.cells;
    c.theta.resize(n);
    c.phi.resize(n);
    c.cosf.resize(n);
    c.lnData.resize(n);
    c.rowTheta = grid.theta_h;
    c.colPhi = grid.phi_h;
    for (double t : grid.theta_h) c.rowCosf.push_back(remapCosFactor(t));
    p.remapped.resize(n);
    for (std::size_t ih = 0; ih < grid.nTheta_h(); ++ih)
        for (std::size_t ip = 0; ip < grid.nPhi_h(); ++ip) {
            const std::size_t k = grid.anisoIndex(ih, ip);
            c.theta[k] = grid.theta_h[ih];
            c.phi[k] = grid.phi_h[ip];
            c.cosf[k] = remapCosFactor(grid.theta_h[ih]);
            c.lnData[k] = std::log(slice[k] * c.cosf[k] + kRemapEpsilon);
            p.remapped[k] = remap(slice[k], grid.theta_h[ih], p.rhoRef0);
        }
    return p;
}

void checkSlice(const AngularGrid& grid, const std::vector<double>& slice) {
    grid.validate();
    const std::size_t n = grid.nTheta_h() * grid.nPhi_h();
    if (slice.size() != n)
        throw ValueError("fit: the anisotropic slice has " + std::to_string(slice.size()) + " values, the grid needs " +
                         std::to_string(n));
    if (n < kAnisoParamCount + 2)
        throw ValueError("fit: the grid has " + std::to_string(n) + " cells, the model needs more than " +
                         std::to_string(kAnisoParamCount + 1));
    for (std::size_t k = 0; k < n; ++k)
        if (!std::isfinite(slice[k]) || slice[k] < 0.0)
            throw ValueError("fit: slice value " + std::to_string(k) + " is negative, NaN or infinite");
}

struct StartOutcome {
    Internal q{};
    double ref = 0.0;
    double cost = std::numeric_limits<double>::infinity();
    int iterations = 0;
    bool converged = false;
};

// ln ρ_ref of a fitted reference: a start at 0 starts at 10^-7 1/sr, where ρ_ref·c is 10^-4 of ε.
double refParameter(const Prepared& prep, double rhoRef) {
    return prep.fitRef ? std::log(std::max(rhoRef, 1e-7)) : rhoRef;
}
double refValue(const Prepared& prep, double parameter) { return prep.fitRef ? std::exp(parameter) : parameter; }

StartOutcome solveFrom(const Prepared& prep, const FitOptions& options, Internal start, double ref, int maxIterations) {
    clampToBounds(start, prep.bounds);
    StartOutcome out;
    out.q = start;
    out.ref = refParameter(prep, ref);
    ceres::Problem problem;
    auto* cost = new SliceCost(&prep.cells, options.lobe, options.symmetric, options.nu, prep.fitRef);
    problem.AddResidualBlock(cost, nullptr, out.q.data(), &out.ref);
    for (std::size_t i = 0; i < kAnisoParamCount; ++i) {
        if (i == kMuPhi1 || i == kMuPhi2) continue;  // periodic, wrapped afterwards
        if (std::isfinite(prep.bounds.lower[i]))
            problem.SetParameterLowerBound(out.q.data(), int(i), prep.bounds.lower[i]);
        problem.SetParameterUpperBound(out.q.data(), int(i), prep.bounds.upper[i]);
    }
    if (!prep.fitRef) problem.SetParameterBlockConstant(&out.ref);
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
    out.ref = refValue(prep, out.ref);
    out.q[kMuPhi1] = wrapAzimuth(out.q[kMuPhi1]);
    out.q[kMuPhi2] = wrapAzimuth(out.q[kMuPhi2]);
    if (!std::isfinite(out.cost) || summary.termination_type == ceres::FAILURE)
        out.cost = std::numeric_limits<double>::infinity();
    return out;
}

// Standard errors from the sandwich covariance at the solution (below), the pseudo-inverse of JᵀJ
// dropping directions whose eigenvalue is below 1e-12 of the largest (a lobe with a = 0 leaves
// its shape undetermined).
// The covariance is that of the internal block (κφ); the azimuthal widths' errors are carried to
// σφ = κφ^(−1/2) by its derivative, |dσ/dκ| = ½ κ^(−3/2).
void standardErrors(const Prepared& prep, const FitOptions& options, const StartOutcome& o, FitResult& result) {
    const std::size_t n = prep.cells.lnData.size();
    const std::size_t np = kAnisoParamCount + (prep.fitRef ? 1 : 0);
    SliceCost fn(&prep.cells, options.lobe, options.symmetric, options.nu, prep.fitRef);
    std::vector<double> residuals(n), jac(n * kAnisoParamCount), jacRef(n);
    Internal q = o.q;
    double ref = refParameter(prep, o.ref);
    const double* params[] = {q.data(), &ref};
    double* jacs[] = {jac.data(), jacRef.data()};
    result.standardErrors.fill(std::numeric_limits<double>::quiet_NaN());
    result.rhoRefStandardError = prep.fitRef ? std::numeric_limits<double>::quiet_NaN() : 0.0;
    if (!fn.Evaluate(params, residuals.data(), jacs)) return;
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(Eigen::Index(n), Eigen::Index(np));
    for (std::size_t k = 0; k < n; ++k) {
        for (std::size_t i = 0; i < kAnisoParamCount; ++i) J(long(k), long(i)) = jac[k * kAnisoParamCount + i];
        if (prep.fitRef) J(long(k), long(kAnisoParamCount)) = jacRef[k];
    }
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(JtJ);
    const Eigen::VectorXd& ev = eig.eigenvalues();
    const double cutoff = 1e-12 * ev.maxCoeff();
    Eigen::VectorXd inv = Eigen::VectorXd::Zero(Eigen::Index(np));
    for (long i = 0; i < long(np); ++i) inv[i] = ev[i] > cutoff ? 1.0 / ev[i] : 0.0;
    const Eigen::MatrixXd pinv = eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
    // Sandwich (heteroscedasticity-consistent) covariance (JᵀJ)⁺·Jᵀdiag(r²/(1 − h)²)J·(JᵀJ)⁺, HC3 of
    // MacKinnon and White 1985, with h the leverage of each cell, hₖ = Jₖ(JᵀJ)⁺Jₖᵀ. The measurement
    // noise is multiplicative in linear BRDF, so its size in the remapped domain varies from cell to
    // cell (it shrinks where ρ·c approaches ε), and the pooled s²·(JᵀJ)⁺ understated the errors of
    // the parameters fed by the noisiest cells. The specular lobe and the azimuthal highlight are
    // each determined by a few cells of high leverage, whose residuals the fit pulls towards zero:
    // the plain sandwich with N/(N − P) (HC1) still covered the 2-SE intervals 92–95% of the time on
    // 1000 model draws, HC3 covers them 94–96% (docs/model.md, "Calibration of the standard errors").
    Eigen::MatrixXd meat = Eigen::MatrixXd::Zero(Eigen::Index(np), Eigen::Index(np));
    for (std::size_t k = 0; k < n; ++k) {
        const Eigen::VectorXd g = J.row(Eigen::Index(k)).transpose();
        const double h = g.dot(pinv * g);
        // 1e-6: a cell with leverage 1 fixes a parameter alone and has residual 0 at the solution.
        const double keep = std::max(1.0 - h, 1e-6);
        meat.noalias() += (residuals[k] * residuals[k] / (keep * keep)) * g * g.transpose();
    }
    const Eigen::MatrixXd cov = pinv * meat * pinv;
    for (std::size_t i = 0; i < kAnisoParamCount; ++i) {
        double se = std::sqrt(std::max(0.0, cov(long(i), long(i))));
        if (i == kSigmaPhi1 || i == kSigmaPhi2) se *= 0.5 * std::pow(q[i], -1.5);
        if (i == kA1 || i == kA2 || i == kC) se *= std::exp(q[i]);  // σ(a) = a·σ(ln a)
        result.standardErrors[i] = se;
    }
    if (prep.fitRef)
        result.rhoRefStandardError =  // σ(ρ_ref) = ρ_ref·σ(ln ρ_ref)
            o.ref * std::sqrt(std::max(0.0, cov(long(kAnisoParamCount), long(kAnisoParamCount))));
}

// The data-driven guess, in three steps on the remapped slice: the decline from the row minima,
// the specular lobe from the θh = 0 row, the azimuthal lobe at the peak of what is left.
struct GuessContext {
    const AngularGrid& grid;
    const std::vector<double>& remapped;
    const FitOptions& options;
    std::size_t nT, nP;
    double stepT, stepP;
    double hw;  // the lobe's half width at half maximum in units of σ
    FitBounds bounds;

    double v(std::size_t i, std::size_t j) const { return remapped[grid.anisoIndex(i, j)]; }
    double decline(const AnisoModelParams& g, double theta) const { return g.c * std::exp(g.w * theta); }
    void clampParams(AnisoModelParams& g) const {
        Internal q = toInternal(toBlock(g));
        clampToBounds(q, bounds);
        fromBlock(fromInternal(q), g);
    }
};

// Decline: least squares of ln(row minimum) against θh over the rows at θh ≥ 15°, where the
// specular lobe (σθ1 of a few degrees) has died out, that stand clearly above zero (2% of the
// largest such row minimum). Rows nearer the pole would let the decline absorb the specular
// lobe when that is azimuthally broad.
void guessDecline(const GuessContext& x, AnisoModelParams& g) {
    const std::size_t nT = x.nT, nP = x.nP;
    const AngularGrid& grid = x.grid;
    std::vector<double> rowMin(nT);
    for (std::size_t i = 0; i < nT; ++i) {
        double m = std::numeric_limits<double>::infinity();
        for (std::size_t j = 0; j < nP; ++j) m = std::min(m, x.v(i, j));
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
            const double t = grid.theta_h[i], y = std::log(rowMin[i]);
            sx += t;
            sy += y;
            sxx += t * t;
            sxy += t * y;
            ++cnt;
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
    double peak0 = 0.0;
    for (std::size_t j = 0; j < nP; ++j) peak0 = std::max(peak0, x.v(0, j));
    const double at0 = g.c * std::exp(g.w * grid.theta_h[0]);
    if (peak0 > 0.0 && at0 > 0.5 * peak0) g.c *= 0.5 * peak0 / at0;
    g.c = std::clamp(g.c, 0.01, kAnisoBounds[kC].upper);
}

// Specular lobe: the θh = 0 row's excess over the decline gives a1, μφ1 and σφ1. Two estimates
// of σθ1, each a start of the fit. (a) The half-maximum run down the column from the θh = 0 row:
// robust, but quantised to the θh step. (b) `modulationWidth`: the lobe's azimuthal modulation
// (max − min over φh) falls from that row to the next by q = L(θ1²/σθ1²) for a separable lobe,
// free of the φ-independent decline; inverting the profile gives σθ1 unquantised, but only where
// the first row has azimuthal structure.
void guessSpecular(const GuessContext& x, bool modulationWidth, AnisoModelParams& g) {
    const std::size_t nT = x.nT, nP = x.nP;
    const AngularGrid& grid = x.grid;
    std::vector<double> row0(nP);
    std::size_t j1 = 0;
    for (std::size_t j = 0; j < nP; ++j) {
        row0[j] = x.v(0, j) - x.decline(g, grid.theta_h[0]);
        if (row0[j] > row0[j1]) j1 = j;
    }
    const double rowMax = row0[j1], rowLo = *std::min_element(row0.begin(), row0.end());
    g.a1 = std::max(0.05, rowMax);
    g.muPhi1 = grid.phi_h[j1];
    if (rowMax - rowLo < 0.05 * std::abs(rowMax) + 1e-9) {
        g.sigmaPhi1 = kAnisoBounds[kSigmaPhi1].upper;  // flat row: an isotropic specular lobe
    } else {
        const double fwhm = halfMaxWidth(row0, j1, 0.5 * (rowMax + rowLo), x.stepP, true);
        g.sigmaPhi1 = 0.5 * fwhm / x.hw;
    }
    std::vector<double> col(nT);
    for (std::size_t i = 0; i < nT; ++i) col[i] = x.v(i, j1) - x.decline(g, grid.theta_h[i]);
    double m0 = 0.0, m1 = 0.0;
    if (nT > 1) {
        double lo0 = x.v(0, 0), hi0 = lo0, lo1 = x.v(1, 0), hi1 = lo1;
        for (std::size_t j = 1; j < nP; ++j) {
            lo0 = std::min(lo0, x.v(0, j));
            hi0 = std::max(hi0, x.v(0, j));
            lo1 = std::min(lo1, x.v(1, j));
            hi1 = std::max(hi1, x.v(1, j));
        }
        m0 = hi0 - lo0;
        m1 = hi1 - lo1;
    }
    if (modulationWidth && nT > 1 && m0 > 0.1 * std::abs(rowMax + x.decline(g, grid.theta_h[0])) && m1 < m0) {
        const double q = std::clamp(m1 / m0, 1e-3, 0.99);
        g.sigmaTheta1 =
            (grid.theta_h[1] - grid.theta_h[0]) / std::sqrt(x.options.lobe.profile().inverse(q, x.options.nu));
    } else {
        const double halfWidth = halfMaxWidth(col, 0, 0.5 * col[0], x.stepT, false) - 0.5 * x.stepT;
        g.sigmaTheta1 = std::max(0.5 * x.stepT, halfWidth) / x.hw;
    }
}

// Azimuthal lobe: the peak of what is left after the decline and the specular lobe guess,
// searched from the second θh row on (the first is the specular highlight itself), and with
// `modulationWidth` past the specular lobe's reach (2σθ1), so that its spill into the next rows
// is not taken for the azimuthal highlight; its widths from the half-maximum runs there.
void guessAzimuthal(const GuessContext& x, bool modulationWidth, AnisoModelParams& g) {
    const std::size_t nT = x.nT, nP = x.nP;
    const AngularGrid& grid = x.grid;
    AnisoModelParams spec = g;
    spec.a2 = 0.0;
    spec.sigmaPhi2 = degToRad(30.0);
    spec.sigmaTheta2 = degToRad(10.0);
    x.clampParams(spec);
    spec.a2 = 0.0;
    std::vector<double> rest(nT * nP);
    for (std::size_t i = 0; i < nT; ++i)
        for (std::size_t j = 0; j < nP; ++j)
            rest[grid.anisoIndex(i, j)] = x.v(i, j) - evalAnisoModel(spec, grid.theta_h[i], grid.phi_h[j]);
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
    std::vector<double> row(nP), col(nT);
    for (std::size_t j = 0; j < nP; ++j) row[j] = rest[grid.anisoIndex(i2, j)];
    for (std::size_t i = 0; i < nT; ++i) col[i] = rest[grid.anisoIndex(i, j2)];
    const double half = 0.5 * peak;
    g.sigmaPhi2 = peak > 0.0 ? 0.5 * halfMaxWidth(row, j2, half, x.stepP, true) / x.hw : degToRad(30.0);
    g.sigmaTheta2 = peak > 0.0 ? 0.5 * halfMaxWidth(col, i2, half, x.stepT, false) / x.hw : degToRad(10.0);
}

// `modulationWidth` selects how σθ1 is estimated (guessSpecular) and where the azimuthal lobe is
// searched (guessAzimuthal).
AnisoModelParams dataGuess(const AngularGrid& grid, const std::vector<double>& remapped, const FitOptions& options,
                           double rhoRef, bool modulationWidth) {
    const std::size_t nT = grid.nTheta_h(), nP = grid.nPhi_h();
    ANICOAT_CHECK(remapped.size() == nT * nP, "initialGuess: slice size does not match the grid");
    const GuessContext x{grid,
                         remapped,
                         options,
                         nT,
                         nP,
                         meanStep(grid.theta_h, degToRad(5.0)),
                         nP > 0 ? 2.0 * kPi / double(nP) : degToRad(15.0),
                         options.lobe.profile().halfWidth(options.nu),
                         fitBounds(grid)};
    AnisoModelParams g;
    g.lobe = options.lobe;
    g.symmetric = options.symmetric;
    g.nu = options.nu;
    g.rhoRef = rhoRef;
    guessDecline(x, g);
    guessSpecular(x, modulationWidth, g);
    guessAzimuthal(x, modulationWidth, g);
    x.clampParams(g);
    return g;
}

// ---------------------------------------------------------------------------------------------
// Structured starts, screened with their amplitudes solved linearly
//
// Eq. (1) is linear in a1, a2 and c. For a candidate shape (σθ1, μφ1, κφ1; μθ2, σθ2, μφ2, κφ2; w)
// the best non-negative amplitudes on the remapped slice follow from a 3 × 3 least-squares
// problem, and the resulting cost ranks the candidates: it says how well that shape can fit at
// all, which a few LM iterations from a poorly scaled start do not (the earlier scouting with 10
// iterations per start picked the wrong basin on half the presets).

// Non-negative least squares of y ≈ Σ x_i·b_i over three basis vectors from their Gram matrix G,
// Bᵀy and yᵀy: every subset of active amplitudes (7 of them) solved in closed form, the best
// feasible one kept. Returns ½‖y − Bx‖².
double nnls3(const std::array<std::array<double, 3>, 3>& G, const std::array<double, 3>& by, double yy,
             std::array<double, 3>& x) {
    double best = 0.5 * yy;
    x = {0.0, 0.0, 0.0};
    auto consider = [&](const std::array<double, 3>& sol) {
        for (double v : sol)
            if (!(v >= 0.0) || !std::isfinite(v)) return;
        // ½‖y − Bx‖² = ½(yy − xᵀBᵀy) at a least-squares solution of the active subset.
        const double cost = 0.5 * (yy - (sol[0] * by[0] + sol[1] * by[1] + sol[2] * by[2]));
        if (cost < best) {
            best = cost;
            x = sol;
        }
    };
    for (std::size_t i = 0; i < 3; ++i) {  // one amplitude
        std::array<double, 3> sol{};
        if (G[i][i] > 0.0) sol[i] = by[i] / G[i][i];
        consider(sol);
    }
    for (std::size_t i = 0; i < 3; ++i)  // two amplitudes
        for (std::size_t j = i + 1; j < 3; ++j) {
            const double det = G[i][i] * G[j][j] - G[i][j] * G[i][j];
            if (!(std::abs(det) > 1e-14 * G[i][i] * G[j][j])) continue;
            std::array<double, 3> sol{};
            sol[i] = (by[i] * G[j][j] - by[j] * G[i][j]) / det;
            sol[j] = (by[j] * G[i][i] - by[i] * G[i][j]) / det;
            consider(sol);
        }
    {  // all three, by Cramer's rule
        const auto& g = G;
        const double det = g[0][0] * (g[1][1] * g[2][2] - g[1][2] * g[2][1]) -
                           g[0][1] * (g[1][0] * g[2][2] - g[1][2] * g[2][0]) +
                           g[0][2] * (g[1][0] * g[2][1] - g[1][1] * g[2][0]);
        if (std::abs(det) > 1e-14 * g[0][0] * g[1][1] * g[2][2]) {
            std::array<double, 3> sol{};
            for (std::size_t c = 0; c < 3; ++c) {
                auto m = g;
                for (std::size_t r = 0; r < 3; ++r) m[r][c] = by[r];
                sol[c] = (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                          m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                          m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])) /
                         det;
            }
            consider(sol);
        }
    }
    return best;
}

struct Candidate {
    AnisoModelParams params;
    double cost = 0.0;
    // What the start is made of, for picking distinct ones: indices of its specular shape,
    // azimuthal shape and decline rate.
    std::size_t spec = 0, azi = 0, decline = 0;
};

// One azimuthal-lobe shape of the screening, with where it sits (for the distinctness rule).
struct AziShape {
    AnisoModelParams params;
    bool flat = false;     // flat in φh: a ring about the normal
    std::size_t cell = 0;  // the grid column (peaked) or row (flat) it is centred on
    std::size_t widthIndex = 0;
};

// The model's lobe (options.lobe) over every cell of the slice, amplitude 1.
std::vector<double> lobeValues(const Prepared& prep, const FitOptions& options, double sigmaTheta, double muTheta,
                               double muPhi, double sigmaPhi) {
    const std::size_t n = prep.cells.theta.size();
    std::vector<double> v(n);
    const double kappa = 1.0 / (sigmaPhi * sigmaPhi);
    for (std::size_t k = 0; k < n; ++k) {
        const double u = (prep.cells.theta[k] - muTheta) / sigmaTheta;
        const double d = wrappedAzimuthDelta(prep.cells.phi[k], muPhi, options.symmetric);
        v[k] = options.lobe.profile().value(u * u + d * d * kappa, options.nu);
    }
    return v;
}

double dotCells(const std::vector<double>& a, const std::vector<double>& b) {
    double sum = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) sum += a[k] * b[k];
    return sum;
}

// The specular shapes (σθ1, σφ1): σθ1 at the two guesses and at 2°, 4°, 8°, 15°, 25°, σφ1 at
// the guess or flat; duplicates dropped.
std::vector<std::pair<double, double>> specularShapes(const AnisoModelParams& g0, const AnisoModelParams& g1,
                                                      double sigmaPhiFloor, double flat) {
    std::vector<std::pair<double, double>> specs;
    // A guessed width beyond 1000° is flat already (variation < 2% of the amplitude): one shape.
    const auto orFlat = [flat](double sigma) { return sigma > degToRad(1000.0) ? flat : sigma; };
    for (double sphi : {orFlat(std::max(g0.sigmaPhi1, sigmaPhiFloor)), flat})
        for (double st : {g0.sigmaTheta1, g1.sigmaTheta1, degToRad(2.0), degToRad(4.0), degToRad(8.0), degToRad(15.0),
                          degToRad(25.0)}) {
            st = std::clamp(st, kAnisoBounds[kSigmaTheta1].lower, kAnisoBounds[kSigmaTheta1].upper);
            bool dup = false;
            for (const auto& o : specs)
                dup = dup || (std::abs(o.first - st) < 1e-9 && std::abs(o.second - sphi) < 1e-9);
            if (!dup) specs.emplace_back(st, sphi);
        }
    return specs;
}

// The azimuthal shapes: peaked at every grid azimuth (at the elevation where the column rises
// most above the decline guess), σφ2 at the guess or 60°; then flat at every row up to 60°, σθ2
// at the floor, 6°, 12° and 20°.
std::vector<AziShape> azimuthalShapes(const AngularGrid& grid, const Prepared& prep, const AnisoModelParams& g0,
                                      double sigmaPhiFloor, double sigmaTheta2Floor, double flat) {
    const std::size_t nT = grid.nTheta_h(), nP = grid.nPhi_h();
    const std::vector<double>& y = prep.remapped;
    std::vector<AziShape> azis;
    const std::size_t iStart = nT > 2 ? 1 : 0;
    for (std::size_t j = 0; j < nP; ++j) {
        std::size_t ib = iStart;
        double best = -std::numeric_limits<double>::infinity();
        for (std::size_t i = iStart; i < nT; ++i) {
            const double e = y[grid.anisoIndex(i, j)] - g0.c * std::exp(g0.w * grid.theta_h[i]);
            if (e > best) {
                best = e;
                ib = i;
            }
        }
        std::size_t wi = 0;
        for (double sphi : {std::min(g0.sigmaPhi2, degToRad(1000.0)), degToRad(60.0)}) {
            AziShape a;
            a.params = g0;
            a.params.muPhi2 = grid.phi_h[j];
            a.params.muTheta2 = grid.theta_h[ib];
            a.params.sigmaPhi2 = std::max(sphi, sigmaPhiFloor);
            a.cell = j;
            a.widthIndex = wi++;
            azis.push_back(a);
        }
    }
    for (std::size_t i = 0; i < nT && grid.theta_h[i] <= degToRad(60.0) + 1e-9; ++i) {
        std::size_t wi = 0;
        for (double st : {sigmaTheta2Floor, degToRad(6.0), degToRad(12.0), degToRad(20.0)}) {
            AziShape a;
            a.params = g0;
            a.params.muPhi2 = g0.muPhi2;
            a.params.muTheta2 = grid.theta_h[i];
            a.params.sigmaTheta2 = std::max(st, sigmaTheta2Floor);
            a.params.sigmaPhi2 = flat;
            a.flat = true;
            a.cell = i;
            a.widthIndex = wi++;
            azis.push_back(a);
        }
    }
    return azis;
}

// The decline rates w: the guess, −3, −8 and −25 per rad, those within 0.5 of one taken dropped.
std::vector<double> declineRates(const AnisoModelParams& g0) {
    std::vector<double> rates;
    for (double w : {g0.w, -3.0, -8.0, -25.0}) {
        bool dup = false;
        for (double o : rates) dup = dup || std::abs(o - w) < 0.5;
        if (!dup) rates.push_back(w);
    }
    return rates;
}

// Every (specular, azimuthal, decline) combination with its amplitudes solved linearly
// (non-negative least squares on the three basis functions' Gram matrix), sorted by cost.
std::vector<Candidate> solveCandidates(const Prepared& prep, const std::vector<std::pair<double, double>>& specs,
                                       const std::vector<AziShape>& azis, const std::vector<double>& rates,
                                       const std::vector<std::vector<double>>& specV,
                                       const std::vector<std::vector<double>>& aziV,
                                       const std::vector<std::vector<double>>& decV) {
    const std::vector<double>& y = prep.remapped;
    const double yy = dotCells(y, y);
    const std::size_t nS = specs.size(), nA = azis.size(), nD = rates.size();
    std::vector<double> sy(nS), ss(nS), ay(nA), aa(nA), dy(nD), dd(nD), sd(nS * nD), ad(nA * nD);
    for (std::size_t s = 0; s < nS; ++s) {
        sy[s] = dotCells(specV[s], y);
        ss[s] = dotCells(specV[s], specV[s]);
        for (std::size_t d = 0; d < nD; ++d) sd[s * nD + d] = dotCells(specV[s], decV[d]);
    }
    for (std::size_t a = 0; a < nA; ++a) {
        ay[a] = dotCells(aziV[a], y);
        aa[a] = dotCells(aziV[a], aziV[a]);
        for (std::size_t d = 0; d < nD; ++d) ad[a * nD + d] = dotCells(aziV[a], decV[d]);
    }
    for (std::size_t d = 0; d < nD; ++d) {
        dy[d] = dotCells(decV[d], y);
        dd[d] = dotCells(decV[d], decV[d]);
    }
    std::vector<Candidate> out;
    out.reserve(nS * nA * nD);
    for (std::size_t s = 0; s < nS; ++s)
        for (std::size_t a = 0; a < nA; ++a) {
            const double sa = dotCells(specV[s], aziV[a]);
            for (std::size_t d = 0; d < nD; ++d) {
                const double sdv = sd[s * nD + d], adv = ad[a * nD + d];
                const std::array<std::array<double, 3>, 3> G = {
                    {{ss[s], sa, sdv}, {sa, aa[a], adv}, {sdv, adv, dd[d]}}};
                std::array<double, 3> x{};
                Candidate c;
                c.cost = nnls3(G, {sy[s], ay[a], dy[d]}, yy, x);
                c.params = azis[a].params;
                c.params.sigmaTheta1 = specs[s].first;
                c.params.sigmaPhi1 = specs[s].second;
                c.params.w = rates[d];
                // A zero amplitude would hide the lobe's shape from the first LM step: keep a little.
                c.params.a1 = std::max(x[0], 0.05);
                c.params.a2 = std::max(x[1], 0.05);
                c.params.c = std::max(x[2], 0.01);
                c.spec = s;
                c.azi = a;
                c.decline = d;
                out.push_back(c);
            }
        }
    std::stable_sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) { return a.cost < b.cost; });
    return out;
}

// Distinct starts. First the best of each family: specular lobe narrow (σθ1 ≤ 6°) or wide,
// azimuthal lobe peaked or flat in φh, narrow (σθ2 ≤ 6°) or wide in θh, families in order of
// their best cost; the screened cost alone would fill the starts with one family (on
// isotropic coatings it ranks the ring combinations close together, and the converged best
// is then often in the family ranked third or fourth). Then the rest, best first. A candidate
// is skipped when one already taken differs from it only by one grid step of the azimuthal
// lobe's centre (the same basin, one cell over) or by the decline rate alone.
std::vector<Candidate> pickDistinctStarts(const AngularGrid& grid, const std::vector<Candidate>& sorted,
                                          const std::vector<std::pair<double, double>>& specs,
                                          const std::vector<AziShape>& azis) {
    const std::size_t nT = grid.nTheta_h(), nP = grid.nPhi_h();
    auto near = [&](const Candidate& a, const Candidate& b) {
        if (a.spec != b.spec) return false;
        const AziShape &x = azis[a.azi], &z = azis[b.azi];
        if (x.flat != z.flat || x.widthIndex != z.widthIndex) return false;
        if (a.azi == b.azi) return true;
        const std::size_t m = x.flat ? nT : nP;
        const std::size_t dc = x.cell > z.cell ? x.cell - z.cell : z.cell - x.cell;
        return a.decline == b.decline && (dc <= 1 || (!x.flat && dc == m - 1));
    };
    auto family = [&](const Candidate& c) {
        const bool narrowSpec = specs[c.spec].first <= degToRad(6.0) + 1e-9;
        const bool narrowAzi = azis[c.azi].params.sigmaTheta2 <= degToRad(6.0) + 1e-9;
        return (narrowSpec ? 1 : 0) | (azis[c.azi].flat ? 2 : 0) | (narrowAzi ? 4 : 0);
    };
    std::vector<Candidate> picked;
    std::array<bool, 8> seen{};
    for (const Candidate& c : sorted) {  // sorted: the first of a family is its best
        const int f = family(c);
        if (seen[std::size_t(f)]) continue;
        seen[std::size_t(f)] = true;
        picked.push_back(c);
    }
    for (const Candidate& c : sorted) {
        if (picked.size() >= 64) break;
        bool skip = false;
        for (const Candidate& p : picked) skip = skip || near(c, p);
        if (!skip) picked.push_back(c);
    }
    return picked;
}

// Candidate starts, every combination of:
//   the specular lobe: σθ1 at the two guesses and at 2°, 4°, 8°, 15°, 25°; σφ1 at the guess or flat;
//   the azimuthal lobe: peaked, at every grid azimuth (its elevation where the column rises most
//     above the decline guess), σφ2 at the guess or 60°; or flat (a ring about the normal) at every
//     row up to 60°, σθ2 at the floor, 6°, 12° and 20°. On isotropic coatings the best fits are
//     two concentric isotropic lobes, one of them this ring;
//   the decline rate w: the guess, −3, −8 and −25 per rad (a steep decline can stand in for a
//     narrow specular peak).
// The amplitudes of each are solved linearly; candidates sorted by that cost.
std::vector<Candidate> screenedStarts(const AngularGrid& grid, const Prepared& prep, const FitOptions& options,
                                      const AnisoModelParams& g0, const AnisoModelParams& g1, std::size_t& screened) {
    const double flat = kAnisoBounds[kSigmaPhi1].upper;
    const double sigmaTheta2Floor = prep.bounds.lower[kSigmaTheta2];
    const double sigmaPhiFloor = 1.0 / std::sqrt(prep.bounds.upper[kSigmaPhi2]);

    const std::vector<std::pair<double, double>> specs = specularShapes(g0, g1, sigmaPhiFloor, flat);  // (σθ1, σφ1)
    std::vector<std::vector<double>> specV;
    for (const auto& sp : specs) specV.push_back(lobeValues(prep, options, sp.first, 0.0, g0.muPhi1, sp.second));
    const std::vector<AziShape> azis = azimuthalShapes(grid, prep, g0, sigmaPhiFloor, sigmaTheta2Floor, flat);
    std::vector<std::vector<double>> aziV;
    for (const AziShape& a : azis)
        aziV.push_back(
            lobeValues(prep, options, a.params.sigmaTheta2, a.params.muTheta2, a.params.muPhi2, a.params.sigmaPhi2));
    const std::vector<double> rates = declineRates(g0);
    std::vector<std::vector<double>> decV;
    for (double w : rates) {
        std::vector<double> v(prep.cells.theta.size());
        for (std::size_t k = 0; k < v.size(); ++k) v[k] = std::exp(w * prep.cells.theta[k]);
        decV.push_back(std::move(v));
    }

    const std::vector<Candidate> sorted = solveCandidates(prep, specs, azis, rates, specV, aziV, decV);
    screened = sorted.size();
    return pickDistinctStarts(grid, sorted, specs, azis);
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

namespace {

FitResult finish(const AngularGrid& grid, const std::vector<double>& slice, const FitOptions& options,
                 const Prepared& prep, const StartOutcome& best, FitResult result,
                 std::chrono::steady_clock::time_point t0) {
    result.params.lobe = options.lobe;
    result.params.symmetric = options.symmetric;
    result.params.nu = options.nu;
    fromBlock(fromInternal(best.q), result.params);
    result.params.rhoRef = best.ref;
    standardErrors(prep, options, best, result);

    FitSummary& sum = result.summary;
    sum.cost = best.cost;
    sum.iterations = best.iterations;
    sum.converged = best.converged;
    const std::size_t n = slice.size();
    sum.rmseRemapped = std::sqrt(2.0 * best.cost / double(n));
    const std::vector<double> linear = evaluateSlice(result.params, grid);
    double se = 0.0;
    for (std::size_t k = 0; k < n; ++k) se += (linear[k] - slice[k]) * (linear[k] - slice[k]);
    sum.rmseLinear = std::sqrt(se / double(n));
    sum.timeMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return result;
}

}  // namespace

FitResult fitFromStart(const AngularGrid& grid, const std::vector<double>& slice, const FitOptions& options,
                       const AnisoModelParams& start) {
    const auto t0 = std::chrono::steady_clock::now();
    options.validate();
    checkSlice(grid, slice);
    FitOptions o = options;
    const Prepared prep = prepare(grid, slice, o);
    const double ref0 = options.rhoRef ? *options.rhoRef : start.rhoRef;
    const StartOutcome out = solveFrom(prep, o, toInternal(toBlock(start)), ref0, o.maxIterations);
    if (!std::isfinite(out.cost)) throw FitError("fit: the Levenberg-Marquardt run did not reach a finite cost");
    FitResult result;
    result.firstGuess = start;
    result.startCosts = {out.cost};
    result.totalIterations = out.iterations;
    result.summary.starts = 1;
    result.summary.winningStart = 0;
    return finish(grid, slice, o, prep, out, std::move(result), t0);
}

FitResult fitAnisotropicSlice(const AngularGrid& grid, const std::vector<double>& slice, const FitOptions& options) {
    const auto t0 = std::chrono::steady_clock::now();
    options.validate();
    checkSlice(grid, slice);
    const Prepared prep = prepare(grid, slice, options);

    FitResult result;
    result.firstGuess = initialGuess(grid, prep.remapped, options, prep.rhoRef0);
    const AnisoModelParams alt = dataGuess(grid, prep.remapped, options, prep.rhoRef0, true);

    // Starts: 0 the data-driven guess, 1 the guess with σθ1 from the azimuthal modulation, then
    // the structured candidates in order of their screened cost, then seeded perturbations of
    // the first guess (azimuths ±60°, widths ×e^±0.7, amplitudes ×e^±0.5, μθ2 ±10°, w ×e^±0.5).
    std::vector<AnisoModelParams> starts{result.firstGuess};
    if (options.multiStart > 1) starts.push_back(alt);
    if (options.multiStart > 2) {
        std::size_t screenedCount = 0;
        const std::vector<Candidate> cands = screenedStarts(grid, prep, options, result.firstGuess, alt, screenedCount);
        result.candidatesScreened = int(screenedCount);
        for (std::size_t i = 0; i < cands.size() && int(starts.size()) < options.multiStart; ++i)
            starts.push_back(cands[i].params);
    }
    std::mt19937_64 rng(options.seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    while (int(starts.size()) < options.multiStart) {
        AnisoModelParams s = result.firstGuess;
        s.muPhi1 += degToRad(60.0) * u(rng);
        s.muPhi2 += degToRad(60.0) * u(rng);
        for (double* w : {&s.sigmaTheta1, &s.sigmaPhi1, &s.sigmaTheta2, &s.sigmaPhi2}) *w *= std::exp(0.7 * u(rng));
        for (double* a : {&s.a1, &s.a2, &s.c}) *a *= std::exp(0.5 * u(rng));
        s.muTheta2 += degToRad(10.0) * u(rng);
        s.w *= std::exp(0.5 * u(rng));
        starts.push_back(s);
    }

    // Every start runs to convergence. The starts are independent problems: spread over the
    // cores; the result does not depend on the order in which they finish.
    std::vector<StartOutcome> outcomes(starts.size());
    parallelFor(starts.size(), [&](std::size_t s) {
        outcomes[s] = solveFrom(prep, options, toInternal(toBlock(starts[s])), prep.rhoRef0, options.maxIterations);
    });
    int bestIndex = -1;
    for (std::size_t s = 0; s < outcomes.size(); ++s) {
        result.startCosts.push_back(outcomes[s].cost);
        result.totalIterations += outcomes[s].iterations;
        if (outcomes[s].cost < (bestIndex < 0 ? std::numeric_limits<double>::infinity()
                                              : outcomes[std::size_t(bestIndex)].cost))  // strict: ties to the earlier
            bestIndex = int(s);
    }
    if (bestIndex < 0) throw FitError("fit: no start of the Levenberg-Marquardt fit reached a finite cost");

    // Structured restarts from the winner, each one more converged start:
    // - Two lobes flat in φh are two concentric rings, and either lobe can be the narrow one; only
    //   the azimuthal lobe can leave θh = 0. The swapped pair (the specular lobe takes the ring's
    //   width, the azimuthal lobe the specular width at θh = 0) is a different basin.
    // - A decline that died (c below 5% of the larger lobe amplitude, on its way to 0) hardly
    //   feels its rate w any more, so it cannot come back where the data want one: restarted at a
    //   tenth of the larger lobe amplitude and the data guess's w (the guess's own c, fitted under
    //   the lobes, is too large to stay: the run falls back).
    // The rules are applied to the winner again after a restart wins (a swapped pair can leave a
    // dead decline behind), at most three rounds.
    for (int round = 0; round < 3 && options.multiStart > 2; ++round) {
        const StartOutcome b = outcomes[std::size_t(bestIndex)];
        std::vector<Internal> again;
        const double flatKappa = 1.0 / (4.0 * kPi * kPi);  // σφ ≥ 360°
        if (b.q[kSigmaPhi1] <= flatKappa && b.q[kSigmaPhi2] <= flatKappa) {
            Internal sw = b.q;
            sw[kA1] = b.q[kA2];
            sw[kSigmaTheta1] = b.q[kSigmaTheta2];
            sw[kA2] = b.q[kA1];
            sw[kSigmaTheta2] = b.q[kSigmaTheta1];
            sw[kMuTheta2] = 0.0;
            again.push_back(sw);
        }
        if (std::exp(b.q[kC]) < 0.05 * std::max(std::exp(b.q[kA1]), std::exp(b.q[kA2]))) {
            Internal rc = b.q;
            rc[kC] = std::log(0.1 * std::max(std::exp(b.q[kA1]), std::exp(b.q[kA2])));
            rc[kW] = result.firstGuess.w;
            again.push_back(rc);
        }
        std::vector<StartOutcome> more(again.size());
        parallelFor(again.size(),
                    [&](std::size_t i) { more[i] = solveFrom(prep, options, again[i], b.ref, options.maxIterations); });
        const int before = bestIndex;
        for (const StartOutcome& m : more) {
            outcomes.push_back(m);
            result.startCosts.push_back(m.cost);
            result.totalIterations += m.iterations;
            // A restart must win clearly (by more than LM's own tolerance) to count, so that the
            // rounds end.
            if (m.cost < outcomes[std::size_t(bestIndex)].cost * (1.0 - 1e-9)) bestIndex = int(outcomes.size()) - 1;
        }
        if (bestIndex == before) break;
    }
    result.summary.starts = int(outcomes.size());
    result.summary.winningStart = bestIndex;
    return finish(grid, slice, options, prep, outcomes[std::size_t(bestIndex)], std::move(result), t0);
}

double jacobianMismatch(const AngularGrid& grid, const std::vector<double>& slice, const FitOptions& options,
                        const AnisoModelParams& at) {
    options.validate();
    checkSlice(grid, slice);
    const Prepared prep = prepare(grid, slice, options);
    const std::size_t n = prep.cells.lnData.size();
    Internal q = toInternal(toBlock(at));
    double ref = refParameter(prep, at.rhoRef);
    const double* params[] = {q.data(), &ref};
    std::vector<double> ra(n), rb(n), ja(n * kAnisoParamCount), jb(n * kAnisoParamCount), ka(n), kb(n);
    double* jacsA[] = {ja.data(), ka.data()};
    double* jacsB[] = {jb.data(), kb.data()};
    SliceCost analytic(&prep.cells, options.lobe, options.symmetric, options.nu, prep.fitRef);
    AutoDiffSliceCost automatic(
        new SliceResidual{&prep.cells, options.lobe, options.symmetric, options.nu, prep.fitRef}, int(n));
    if (!analytic.Evaluate(params, ra.data(), jacsA) || !automatic.Evaluate(params, rb.data(), jacsB))
        return std::numeric_limits<double>::infinity();
    double worst = 0.0;
    auto cmp = [&](double a, double b) { worst = std::max(worst, std::abs(a - b) / (1.0 + std::abs(b))); };
    for (std::size_t k = 0; k < n; ++k) {
        cmp(ra[k], rb[k]);
        cmp(ka[k], kb[k]);
        for (std::size_t i = 0; i < kAnisoParamCount; ++i)
            cmp(ja[k * kAnisoParamCount + i], jb[k * kAnisoParamCount + i]);
    }
    return worst;
}

BestLobeReport fitBestLobe(const AngularGrid& grid, const std::vector<double>& slice, const FitOptions& options,
                           std::span<const LobeType> lobes) {
    if (lobes.empty()) throw ValueError("fit: fitBestLobe needs at least one lobe type");
    BestLobeReport report;
    for (LobeType lobe : lobes) {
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
