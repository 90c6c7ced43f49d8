#include "anicoat/device/plan.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include <glm/geometric.hpp>
#include <cstdio>
#include <limits>
#include <sstream>
#include <nlohmann/json.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "file_util.h"

namespace anicoat::device {

const char* sliceName(Slice s) { return s == Slice::Anisotropic ? "anisotropic" : "characteristic"; }

std::string Acquisition::key() const {
    char b[32];
    std::snprintf(b, sizeof b, "p%d-%04d", phase, id);
    return b;
}

double bracketTimeS(const InstrumentSpec& spec, const std::vector<double>& bracketMs) {
    double ms = 0.0;
    for (double t : bracketMs) ms += t + spec.camera.readoutMs;
    return ms * 1e-3;
}

double pathMotionS(const InstrumentSpec& spec, const AxisPositions& start, const std::vector<AxisPositions>& points) {
    double t = 0.0;
    AxisPositions at = start;
    for (const auto& p : points) {
        t += moveTimeS(spec, at, p);
        at = p;
    }
    return t;
}

namespace {

// Nearest neighbour, then 2-opt and or-opt, on a move-time function c(a, b) of nodes 0..m-1
// (node 0 the fixed start).
template <class Cost>
std::vector<std::size_t> orderWith(std::size_t m, const Cost& c, double budgetS, bool nearestNeighbour) {
    const std::size_t n = m - 1;
    std::vector<std::size_t> order;

    // Nearest neighbour from the start (quadratic; large plans start from the raster order).
    std::vector<std::size_t> path{0};
    std::vector<char> used(m, 0);
    used[0] = 1;
    if (!nearestNeighbour)
        for (std::size_t k = 1; k < m; ++k) path.push_back(k);
    for (std::size_t step = 0; nearestNeighbour && step < n; ++step) {
        const std::size_t cur = path.back();
        std::size_t best = 0;
        double bestCost = std::numeric_limits<double>::infinity();
        for (std::size_t k = 1; k < m; ++k)
            if (!used[k] && c(cur, k) < bestCost) {
                bestCost = c(cur, k);
                best = k;
            }
        used[best] = 1;
        path.push_back(best);
    }

    // 2-opt on the open path with a fixed start: reversing path[i..j] changes two edges (one when
    // j is the last node). Repeat first-improvement passes until none helps or the budget ends.
    const auto t0 = std::chrono::steady_clock::now();
    bool improved = true;
    while (improved) {
        improved = false;
        for (std::size_t i = 1; i + 1 < m && !improved; ++i) {
            for (std::size_t j = i + 1; j < m; ++j) {
                const double before = c(path[i - 1], path[i]) + (j + 1 < m ? c(path[j], path[j + 1]) : 0.0);
                const double after = c(path[i - 1], path[j]) + (j + 1 < m ? c(path[i], path[j + 1]) : 0.0);
                // 1e-9 s: ignore rounding-level gains so that the loop terminates.
                if (after < before - 1e-9) {
                    std::reverse(path.begin() + static_cast<long>(i), path.begin() + static_cast<long>(j) + 1);
                    improved = true;
                }
            }
            if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > budgetS) {
                improved = false;
                break;
            }
        }
        if (improved) continue;
        // Or-opt: move single nodes to a better place; catches what 2-opt misses cheaply.
        for (std::size_t i = 1; i < m && !improved; ++i) {
            const std::size_t prev = path[i - 1], node = path[i];
            const bool last = i + 1 == m;
            const double removeGain = c(prev, node) + (last ? 0.0 : c(node, path[i + 1]) - c(prev, path[i + 1]));
            for (std::size_t k = 0; k < m; ++k) {
                if (k == i || k + 1 == i) continue;
                const std::size_t a = path[k];
                const bool end = k + 1 == m;
                const double insertCost = c(a, node) + (end ? 0.0 : c(node, path[k + 1]) - c(a, path[k + 1]));
                if (insertCost < removeGain - 1e-9) {
                    std::vector<std::size_t> next;
                    next.reserve(m);
                    for (std::size_t q = 0; q < m; ++q) {
                        if (q == i) continue;
                        next.push_back(path[q]);
                        if (q == k) next.push_back(node);
                    }
                    path.swap(next);
                    improved = true;
                    break;
                }
            }
            if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > budgetS) break;
        }
    }
    for (std::size_t k = 1; k < m; ++k) order.push_back(path[k] - 1);
    return order;
}

}  // namespace

std::vector<std::size_t> orderForMotion(const InstrumentSpec& spec, const AxisPositions& start,
                                        const std::vector<AxisPositions>& points, double budgetS) {
    const std::size_t n = points.size();
    if (n == 0) return {};
    // Node 0 is the start, nodes 1..n the points.
    const std::size_t m = n + 1;
    auto pos = [&](std::size_t k) -> const AxisPositions& { return k == 0 ? start : points[k - 1]; };
    if (m <= kMaxCostMatrixNodes) {
        // A full matrix (at most 2048^2 doubles, 32 MiB) keeps the 2-opt loop cheap.
        std::vector<double> cost(m * m, 0.0);
        for (std::size_t a = 0; a < m; ++a)
            for (std::size_t b = a + 1; b < m; ++b) cost[a * m + b] = cost[b * m + a] = moveTimeS(spec, pos(a), pos(b));
        return orderWith(
            m, [&](std::size_t a, std::size_t b) { return cost[a * m + b]; }, budgetS, true);
    }
    // Larger plans compute move times on the fly (O(n) memory instead of the n x n matrix:
    // 12,960 points would need 1.3 GB) and start 2-opt from the raster order instead of the
    // quadratic nearest-neighbour tour, so that the budget bounds the time.
    return orderWith(
        m, [&](std::size_t a, std::size_t b) { return moveTimeS(spec, pos(a), pos(b)); }, budgetS, false);
}

namespace {

bool sameGeometry(const RealisedGeometry& a, const RealisedGeometry& b, double tol) {
    return angleBetween(a.dirs.wi, b.dirs.wi) <= tol && angleBetween(a.dirs.wo, b.dirs.wo) <= tol;
}

// Adds the cells of one phase (given in raster order) as acquisitions, merging identical
// geometries, then orders them.
void buildPhase(const InstrumentSpec& spec, PhasePlan& plan, const std::vector<std::pair<SliceCell, HalfDiff>>& cells,
                AcquisitionKind kind, const std::vector<const PhasePlan*>& earlier, const PlanOptions& options) {
    if (cells.size() > kMaxPlanCells)
        throw ValueError("capture plan: phase " + std::to_string(plan.phase) + " has " + std::to_string(cells.size()) +
                         " cells, at most " + std::to_string(kMaxPlanCells) +
                         " can be planned (reduce the grid's theta_h/theta_d/phi_h counts)");
    std::vector<Acquisition> raster;
    plan.cellCount = cells.size();
    plan.axisNames.clear();
    for (const AxisSpec& axis : spec.axes) plan.axisNames.push_back(axis.name);
    // Chord length <= angle, so two directions within tol differ by <= tol in every coordinate.
    const double cellSize = std::max(options.mergeTolerance, 1e-9);
    auto cellOf = [&](const glm::dvec3& v) {
        return std::array<long long, 3>{static_cast<long long>(std::floor(v.x / cellSize)),
                                        static_cast<long long>(std::floor(v.y / cellSize)),
                                        static_cast<long long>(std::floor(v.z / cellSize))};
    };
    // Collisions only add candidates; each is verified with sameGeometry.
    auto cellKey = [](long long x, long long y, long long z) {
        return static_cast<std::uint64_t>(x) * 73856093ull ^ static_cast<std::uint64_t>(y) * 19349663ull ^
               static_cast<std::uint64_t>(z) * 83492791ull;
    };
    std::unordered_map<std::uint64_t, std::vector<std::size_t>> buckets;
    for (const auto& [cell, nominal] : cells) {
        RealisedGeometry g = realise(spec, nominal);
        if (!g.reachable) {
            plan.unreachable.push_back({cell, nominal, g.why});
            continue;
        }
        bool done = false;
        for (const PhasePlan* e : earlier) {
            for (const Acquisition& a : e->acquisitions)
                if (sameGeometry(a.geometry, g, options.mergeTolerance)) {
                    plan.reused.push_back({cell, a.key()});
                    done = true;
                    break;
                }
            if (done) break;
        }
        if (done) continue;
        // The first earlier acquisition of this phase with the same geometry, found through a
        // grid on wi of cell size tol (a match lies in one of the 27 neighbouring cells): linear
        // instead of quadratic in the phase's size, same result as a scan in raster order.
        std::size_t match = raster.size();
        const auto c0 = cellOf(g.dirs.wi);
        for (long long dx = -1; dx <= 1; ++dx)
            for (long long dy = -1; dy <= 1; ++dy)
                for (long long dz = -1; dz <= 1; ++dz) {
                    const auto it = buckets.find(cellKey(c0[0] + dx, c0[1] + dy, c0[2] + dz));
                    if (it == buckets.end()) continue;
                    for (std::size_t k : it->second)
                        if (k < match && sameGeometry(raster[k].geometry, g, options.mergeTolerance)) match = k;
                }
        if (match < raster.size()) {
            raster[match].cells.push_back(cell);
            ++plan.mergedWithinPhase;
            continue;
        }
        buckets[cellKey(c0[0], c0[1], c0[2])].push_back(raster.size());
        Acquisition a;
        a.phase = plan.phase;
        a.id = static_cast<int>(raster.size()) + 1;
        a.kind = kind;
        a.geometry = g;
        a.cells.push_back(cell);
        a.bracketMs = kind == AcquisitionKind::Image ? spec.camera.imageBracketMs : spec.camera.valueBracketMs;
        raster.push_back(std::move(a));
    }
    std::vector<AxisPositions> pts;
    for (const auto& a : raster) pts.push_back(a.geometry.axes);
    plan.rasterMotionS = pathMotionS(spec, plan.start, pts);
    plan.exposureS = 0.0;
    for (const auto& a : raster) plan.exposureS += bracketTimeS(spec, a.bracketMs);
    const auto t0 = std::chrono::steady_clock::now();
    if (options.optimiseOrder) {
        const auto order = orderForMotion(spec, plan.start, pts, options.orderBudgetS);
        for (std::size_t k : order) plan.acquisitions.push_back(raster[k]);
    } else {
        plan.acquisitions = raster;
    }
    plan.planningMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    pts.clear();
    for (const auto& a : plan.acquisitions) pts.push_back(a.geometry.axes);
    plan.motionS = pathMotionS(spec, plan.start, pts);
    plan.end = pts.empty() ? plan.start : pts.back();
}

}  // namespace

PhasePlan planAnisotropicPhase(const InstrumentSpec& spec, const AngularGrid& grid, const AxisPositions& start,
                               const PlanOptions& options) {
    grid.validate();
    PhasePlan plan;
    plan.phase = 1;
    plan.start = start;
    std::vector<std::pair<SliceCell, HalfDiff>> cells;
    for (std::size_t ih = 0; ih < grid.nTheta_h(); ++ih)
        for (std::size_t ip = 0; ip < grid.nPhi_h(); ++ip)
            cells.push_back({{Slice::Anisotropic, ih, ip}, {grid.theta_h[ih], grid.phi_h[ip], 0.0, grid.phi_d}});
    buildPhase(spec, plan, cells, AcquisitionKind::Value, {}, options);
    return plan;
}

PhasePlan planCharacteristicPhase(const InstrumentSpec& spec, const AngularGrid& grid, std::size_t phiStarIndex,
                                  const PhasePlan& phase1, const PlanOptions& options) {
    grid.validate();
    if (phiStarIndex >= grid.nPhi_h())
        throw ValueError("characteristic azimuth index " + std::to_string(phiStarIndex) + " is outside the grid's " +
                         std::to_string(grid.nPhi_h()) + " azimuths");
    PhasePlan plan;
    plan.phase = 2;
    plan.start = phase1.end;
    std::vector<std::pair<SliceCell, HalfDiff>> cells;
    for (std::size_t ih = 0; ih < grid.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < grid.nTheta_d(); ++id)
            cells.push_back({{Slice::Characteristic, ih, id},
                             {grid.theta_h[ih], grid.phi_h[phiStarIndex], grid.theta_d[id], grid.phi_d}});
    buildPhase(spec, plan, cells, AcquisitionKind::Image, {&phase1}, options);
    return plan;
}

namespace {
std::string hms(double s) {
    const long t = std::lround(s);
    char b[32];
    std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
    return b;
}
}  // namespace

std::string explainCounts(const AngularGrid& grid, const PhasePlan& p1, const PhasePlan& p2) {
    std::ostringstream o;
    const std::size_t na = grid.nTheta_h() * grid.nPhi_h(), nc = grid.nTheta_h() * grid.nTheta_d();
    const std::size_t acq = p1.acquisitions.size() + p2.acquisitions.size();
    o << "slices: anisotropic " << grid.nTheta_h() << " x " << grid.nPhi_h() << " = " << na
      << " BRDF values, characteristic " << grid.nTheta_h() << " x " << grid.nTheta_d() << " = " << nc
      << " HDR images, " << na + nc << " cells\n";
    o << "merged: " << p2.reused.size() << " characteristic cells share the geometry of an anisotropic acquisition "
      << "(theta_d = 0 at phi* ), " << p1.mergedWithinPhase + p2.mergedWithinPhase
      << " cells share a geometry inside their phase; unreachable: " << p1.unreachable.size() + p2.unreachable.size()
      << "\n";
    o << "acquisitions: " << p1.acquisitions.size() << " values (phase 1) + " << p2.acquisitions.size()
      << " images (phase 2) = " << acq << "\n";
    o << "paper (Filip et al. 2021, Sec. 6): 432 + 90 = 522 cells reported as 507 images (417 values + 90 images), "
         "i.e. 15 "
         "shared; on its 18 x 24 / 18 x 5 grid the theta_d = 0 column at phi* shares 18 geometries with the "
         "anisotropic "
         "slice (522 - 18 = 504), and at theta_h = 0 the 24 azimuths of the anisotropic slice coincide only while "
         "theta_d = 0 is exact; this instrument realises theta_d = 0 at the minimum light-camera separation, so they "
         "are "
         "distinct measurements here.\n";
    return o.str();
}

std::string explainDurations(const PhasePlan& p1, const PhasePlan& p2) {
    std::ostringstream o;
    const double ordered = p1.motionS + p2.motionS, raster = p1.rasterMotionS + p2.rasterMotionS;
    const double expo = p1.exposureS + p2.exposureS;
    char b[64];
    std::snprintf(b, sizeof b, "%.3f", raster > 0 ? ordered / raster : 0.0);
    o << "estimated motion: ordered " << hms(ordered) << " vs raster " << hms(raster) << " (ratio " << b << ")\n";
    o << "estimated total with exposures and read-out (" << hms(expo) << "): ordered " << hms(ordered + expo)
      << " vs raster " << hms(raster + expo) << "\n";
    return o.str();
}

namespace {
std::string fmt(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4f", v);
    return b;
}
std::string cellsText(const std::vector<SliceCell>& cells) {
    std::string s;
    for (const auto& c : cells) {
        if (!s.empty()) s += ' ';
        s += (c.slice == Slice::Anisotropic ? "A" : "C") + std::to_string(c.ih) + ":" + std::to_string(c.j);
    }
    return s;
}
}  // namespace

void writePlanCsv(const std::filesystem::path& path, const std::vector<const PhasePlan*>& phases) {
    std::ostringstream o;
    o << "order,key,phase,kind,cells,nominal_theta_h_deg,nominal_phi_h_deg,nominal_theta_d_deg,nominal_phi_d_deg,"
         "actual_theta_h_deg,actual_phi_h_deg,actual_theta_d_deg,actual_phi_d_deg,wi_x,wi_y,wi_z,wo_x,wo_y,wo_z,";
    ANICOAT_CHECK(!phases.empty(), "writePlanCsv: no phase");
    for (const PhasePlan* p : phases)
        ANICOAT_CHECK(p->axisNames == phases.front()->axisNames, "phases of different instruments");
    for (const std::string& name : phases.front()->axisNames) o << name << "_deg,";
    o << "bracket_ms\n";
    std::size_t order = 0;
    for (const PhasePlan* p : phases)
        for (const Acquisition& a : p->acquisitions) {
            const auto& g = a.geometry;
            o << ++order << ',' << a.key() << ',' << a.phase << ','
              << (a.kind == AcquisitionKind::Value ? "value" : "image") << ',' << cellsText(a.cells);
            for (double v : {g.nominal.theta_h, g.nominal.phi_h, g.nominal.theta_d, g.nominal.phi_d, g.actual.theta_h,
                             g.actual.phi_h, g.actual.theta_d, g.actual.phi_d})
                o << ',' << fmt(radToDeg(v));
            for (double v : {g.dirs.wi.x, g.dirs.wi.y, g.dirs.wi.z, g.dirs.wo.x, g.dirs.wo.y, g.dirs.wo.z})
                o << ',' << fmt(v);
            for (double v : g.axes) o << ',' << fmt(radToDeg(v));
            o << ',';
            for (std::size_t k = 0; k < a.bracketMs.size(); ++k) o << (k ? " " : "") << a.bracketMs[k];
            o << '\n';
        }
    detail::writeFileAtomic(path, o.str());
}

nlohmann::json planToJson(const std::vector<const PhasePlan*>& phases) {
    auto axesDeg = [](const AxisPositions& axes) {
        nlohmann::json a = nlohmann::json::array();
        for (double v : axes) a.push_back(radToDeg(v));
        return a;
    };
    nlohmann::json out = nlohmann::json::array();
    for (const PhasePlan* p : phases) {
        nlohmann::json ph;
        ph["phase"] = p->phase;
        ph["cells"] = p->cellCount;
        ph["merged_within_phase"] = p->mergedWithinPhase;
        ph["estimated_motion_s"] = p->motionS;
        ph["raster_motion_s"] = p->rasterMotionS;
        ph["exposure_s"] = p->exposureS;
        nlohmann::json reused = nlohmann::json::array();
        for (const auto& [cell, key] : p->reused) reused.push_back({{"cell", cellsText({cell})}, {"from", key}});
        ph["reused"] = reused;
        nlohmann::json un = nlohmann::json::array();
        for (const auto& u : p->unreachable) un.push_back({{"cell", cellsText({u.cell})}, {"why", u.why}});
        ph["unreachable"] = un;
        nlohmann::json acq = nlohmann::json::array();
        for (const Acquisition& a : p->acquisitions) {
            const auto& g = a.geometry;
            auto deg4 = [](const HalfDiff& h) {
                return nlohmann::json{radToDeg(h.theta_h), radToDeg(h.phi_h), radToDeg(h.theta_d), radToDeg(h.phi_d)};
            };
            acq.push_back({{"key", a.key()},
                           {"kind", a.kind == AcquisitionKind::Value ? "value" : "image"},
                           {"cells", cellsText(a.cells)},
                           {"nominal_deg", deg4(g.nominal)},
                           {"actual_deg", deg4(g.actual)},
                           {"wi", {g.dirs.wi.x, g.dirs.wi.y, g.dirs.wi.z}},
                           {"wo", {g.dirs.wo.x, g.dirs.wo.y, g.dirs.wo.z}},
                           {"axes_deg", axesDeg(g.axes)},
                           {"bracket_ms", a.bracketMs}});
        }
        ph["acquisitions"] = acq;
        out.push_back(ph);
    }
    return out;
}

}  // namespace anicoat::device
