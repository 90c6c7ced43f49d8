// The two-phase acquisition plan (Filip et al. 2021, Sec. 6, step 1): phase 1 measures the
// anisotropic slice θh × φh at θd = 0 as BRDF values, phase 2 the characteristic slice θh × θd at
// the azimuth φ* chosen from phase 1's data, as HDR images. Identical geometries are measured
// once, and each phase is ordered to minimise the motion time of the simultaneously moving axes.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "anicoat/core/geometry/grid.h"
#include "anicoat/device/instrument.h"
#include "anicoat/device/kinematics.h"

namespace anicoat::device {

enum class Slice { Anisotropic, Characteristic };

// One cell of a slice: (ih, ip) of the anisotropic slice or (ih, id) of the characteristic one.
struct SliceCell {
    Slice slice = Slice::Anisotropic;
    std::size_t ih = 0;
    std::size_t j = 0;
    bool operator==(const SliceCell&) const = default;
};

enum class AcquisitionKind { Value, Image };

struct Acquisition {
    int phase = 1;
    int id = 0;  // unique within its phase, in raster order from 1
    AcquisitionKind kind = AcquisitionKind::Value;
    RealisedGeometry geometry;      // nominal and actual angles, directions, axis positions
    std::vector<SliceCell> cells;   // the slice cells this one geometry serves
    std::vector<double> bracketMs;  // exposure bracket
    std::string key() const;        // "p1-0007": journal and file name key
};

struct UnreachableCell {
    SliceCell cell;
    HalfDiff nominal;
    std::string why;
};

struct PhasePlan {
    int phase = 1;
    std::vector<Acquisition> acquisitions;  // in execution order
    std::size_t cellCount = 0;              // slice cells this phase needed
    std::size_t mergedWithinPhase = 0;      // cells that shared a geometry inside this phase
    // Cells served by an earlier phase's acquisition (its key), not measured again.
    std::vector<std::pair<SliceCell, std::string>> reused;
    std::vector<UnreachableCell> unreachable;
    std::vector<std::string> axisNames;  // the instrument's axes, in the order of `axes` below
    AxisPositions start{}, end{};
    double motionS = 0.0;        // estimated, in execution order
    double rasterMotionS = 0.0;  // estimated, in nominal (raster) order
    double exposureS = 0.0;      // exposures and read-out, independent of the order
    double planningMs = 0.0;     // time spent ordering
};

struct PlanOptions {
    bool optimiseOrder = true;
    double orderBudgetS = 0.5;  // wall-time cap on 2-opt improvement
    // Two realised geometries are the same when both directions agree within this (radians):
    // 0.001°, far below the instrument's 0.03° repeatability (Filip et al. 2021, Sec. 4).
    double mergeTolerance = 1.7e-5;
};

// Phase 1: the anisotropic slice (θd = 0, φd = grid.phi_d) from `start`.
// Limits: a phase plans at most 16,384 cells (38 times the paper's 432; the merge and the
// ordering are quadratic in it), and the move-time matrix is kept in memory up to 2048 nodes.
inline constexpr std::size_t kMaxPlanCells = 16384;
inline constexpr std::size_t kMaxCostMatrixNodes = 2048;

PhasePlan planAnisotropicPhase(const InstrumentSpec& spec, const AngularGrid& grid, const AxisPositions& start,
                               const PlanOptions& options = {});
// Phase 2: the characteristic slice at φh = grid.phi_h[phiStarIndex]; cells whose geometry a
// phase-1 acquisition already realised reuse it.
PhasePlan planCharacteristicPhase(const InstrumentSpec& spec, const AngularGrid& grid, std::size_t phiStarIndex,
                                  const PhasePlan& phase1, const PlanOptions& options = {});

// Order of `points` (axis positions) from `start` that minimises the summed move time: nearest
// neighbour, then 2-opt within the time budget. Returns a permutation of indices.
std::vector<std::size_t> orderForMotion(const InstrumentSpec& spec, const AxisPositions& start,
                                        const std::vector<AxisPositions>& points, double budgetS);
// Summed move time along the points in the given order, from `start`.
double pathMotionS(const InstrumentSpec& spec, const AxisPositions& start, const std::vector<AxisPositions>& points);

// Exposure time plus read-out of one bracket, seconds.
double bracketTimeS(const InstrumentSpec& spec, const std::vector<double>& bracketMs);

// A few lines on the counts: the slices' cells, merged geometries, and how they compare with
// the paper's 432 + 90 -> 507.
std::string explainCounts(const AngularGrid& grid, const PhasePlan& phase1, const PhasePlan& phase2);
// A few lines on the estimated durations, ordered against raster.
std::string explainDurations(const PhasePlan& phase1, const PhasePlan& phase2);

// The readable plan: one row per acquisition with nominal and actual angles (degrees), the two
// directions and the axis positions (degrees, one column per axis of the instrument).
void writePlanCsv(const std::filesystem::path& path, const std::vector<const PhasePlan*>& phases);
nlohmann::json planToJson(const std::vector<const PhasePlan*>& phases);

const char* sliceName(Slice s);

}  // namespace anicoat::device
