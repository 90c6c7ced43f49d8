#include "anicoat/core/framework/reconstruct.h"

#include <cmath>
#include <string>
#include <utility>
#include <nlohmann/json.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/framework/averaging.h"
#include "anicoat/core/framework/baselines.h"
#include "anicoat/core/framework/composition.h"
#include "anicoat/core/util/enum_names.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/framework/lowfreq.h"

namespace anicoat {

void ReconstructOptions::validate() const {
    bool reconstructs = false;
    for (const RenderModeSpec& m : renderModes()) reconstructs = reconstructs || (m.mode == method && m.reconstructs());
    if (!reconstructs)
        throw ValueError(std::string("reconstruct option method = ") + renderModeName(method) + " is not one of " +
                         renderModeNames(true));
    shift.validate();
    composition.validate();
    if (phiStarDeg && !std::isfinite(*phiStarDeg))
        throw ValueError("reconstruct option phiStarDeg is not a finite number");
    if (lowFreqCutoff < 0)
        throw ValueError("reconstruct option lowFreqCutoff = " + std::to_string(lowFreqCutoff) + " must be >= 0");
}

ReconstructMethod parseReconstructMethod(const std::string& word) {
    for (const RenderModeSpec& m : renderModes())
        if (m.reconstructs() && (word == m.name || (!m.alias.empty() && word == m.alias))) return m.mode;
    throw ValueError("reconstruction method '" + word + "' is not one of " + renderModeNames(true));
}

namespace {

constexpr auto kShiftSearches =
    enumNames<ShiftSearch>("shift search", {{ShiftSearch::Nearest, "nearest"}, {ShiftSearch::BelowOnly, "below"}});
static_assert(kShiftSearches.unique());

}  // namespace

ShiftSearch parseShiftSearch(const std::string& word) { return kShiftSearches.parse(word); }

const char* searchName(ShiftSearch search) { return kShiftSearches.name(search).data(); }

namespace {

bool sameAxis(const std::vector<double>& a, const std::vector<double>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (std::abs(a[i] - b[i]) > degToRad(1e-6)) return false;  // the dataset's angle tolerance
    return true;
}

// The coating's description and its two slices, without any full set.
Coating slicesOf(const Coating& c) {
    Coating out;
    out.name = c.name;
    out.grid = c.grid;
    out.tileWidthPx = c.tileWidthPx;
    out.tileHeightPx = c.tileHeightPx;
    out.pixelPitchUm = c.pixelPitchUm;
    out.provenance = c.provenance;
    out.characteristic = c.characteristic;
    out.anisotropic = c.anisotropic;
    return out;
}

}  // namespace

Coating withAnisotropy(const Coating& target, const AnisotropicSlice& slice, const AngularGrid& sliceGrid) {
    if (!sameAxis(target.grid.theta_h, sliceGrid.theta_h))
        throw FormatError("anisotropy source: its theta_h axis (" + std::to_string(sliceGrid.nTheta_h()) +
                          " values) differs from that of coating '" + target.name + "' (" +
                          std::to_string(target.grid.nTheta_h()) + " values)");
    if (!sameAxis(target.grid.phi_h, sliceGrid.phi_h))
        throw FormatError("anisotropy source: its phi_h axis (" + std::to_string(sliceGrid.nPhi_h()) +
                          " values) differs from that of coating '" + target.name + "' (" +
                          std::to_string(target.grid.nPhi_h()) + " values)");
    checkBrdfValues(slice.values, target.grid.nTheta_h() * target.grid.nPhi_h(), "anisotropy source slice");
    Coating out = slicesOf(target);
    out.anisotropic = slice;
    return out;
}

FullSet reconstructShift(const ReconstructContext& c, ReconstructSummary& s) {
    const AngularGrid& g = c.slices.grid;
    s.table = buildShiftTable(g, c.bc, c.b, c.options.shift);
    markGuardedRows(s.table, guardedCompositionRowMask(g, c.ba, c.phiStarIndex));
    if (c.options.colourTrue) colourTrueGains(s.table, characteristicBrdfRgb(c.slices));
    s.cappedCells = s.table.cappedCells;
    s.gainLimitedCells = s.table.gainLimitedCells;
    return materializeShift(*c.slices.characteristic, s.table);
}

FullSet reconstructWeighting(const ReconstructContext& c, ReconstructSummary&) {
    return weightingBaseline(c.slices, c.b);
}

FullSet reconstructIsotropic(const ReconstructContext& c, ReconstructSummary&) { return isotropicBaseline(c.slices); }

Coating reconstructCoating(const Coating& input, const ReconstructOptions& options, ReconstructSummary* summary) {
    options.validate();
    Coating out = slicesOf(input);

    const std::vector<double> bcCheck = characteristicBrdf(out);  // presence and shape
    const std::vector<double> ba = anisotropicBrdf(out);
    std::size_t phiStar = characteristicPhiIndex(out);
    if (options.phiStarDeg) {
        const long ip = AngularGrid::findIndex(out.grid.phi_h, degToRad(*options.phiStarDeg), degToRad(1e-6));
        if (ip < 0)
            throw ValueError("phi* = " + std::to_string(*options.phiStarDeg) +
                             " deg is not a phi_h value of the grid of '" + out.name + "'");
        phiStar = std::size_t(ip);
    }
    if (options.lowFreqCutoff > 0) removeLowFrequencies(out.characteristic->images, options.lowFreqCutoff);
    const std::vector<double> bc = options.lowFreqCutoff > 0 ? characteristicBrdf(out) : bcCheck;
    const std::vector<double> b = composeBrdf(out.grid, bc, ba, phiStar, options.composition);

    ReconstructSummary s;
    s.phiStarIndex = phiStar;
    s.cells = b.size();
    s.guardedRows = guardedCompositionRows(out.grid, ba, phiStar);
    const ReconstructContext context{out, bc, ba, b, phiStar, options};
    FullSet full = renderModeSpec(options.method).reconstruct(context, s);  // validate: the mode has one
    if (full.images.size() != s.cells)
        throw ValueError(std::string("reconstruction method ") + renderModeName(options.method) + " gave " +
                         std::to_string(full.images.size()) + " images for the " + std::to_string(s.cells) +
                         " cells of the grid");
    out.full = std::move(full);
    nlohmann::json rec = {{"method", renderModeName(options.method)},
                          {"phi_star_deg", radToDeg(out.grid.phi_h[phiStar])},
                          {"lowfreq_cutoff", options.lowFreqCutoff},
                          {"composition", compositionName(options.composition.rule)},
                          {"guarded_rows", s.guardedRows}};
    if (options.phiStarDeg) rec["phi_star_override"] = true;
    if (options.composition.rule == CompositionRule::Internal) {
        rec["binder_index"] = options.composition.binderIndex;
        rec["separate_floor"] = options.composition.separateFloor;
    }
    if (options.method == ReconstructMethod::Shift) {
        rec["search"] = searchName(options.shift.search);
        rec["max_gain"] = options.shift.maxGain;
        rec["own_gain_tolerance"] = options.shift.ownGainTolerance;
        rec["capped_cells"] = s.cappedCells;
        rec["gain_limited_cells"] = s.gainLimitedCells;
        if (options.colourTrue) rec["colour_true"] = true;
    }
    if (!out.provenance.json().is_object()) out.provenance = nlohmann::json::object();
    out.provenance["reconstruction"] = rec;
    if (summary) *summary = s;
    return out;
}

}  // namespace anicoat
