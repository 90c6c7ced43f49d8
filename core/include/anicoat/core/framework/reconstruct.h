// The whole framework in one call (Filip et al. 2021, Sec. 6, Fig. 7): from a coating's
// characteristic and anisotropic slices to a full θh × θd × φh image set, by the shift method
// or one of the two baselines, optionally with the anisotropic slice of another source.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "anicoat/core/dataset/coating.h"
#include "anicoat/core/framework/composition.h"
#include "anicoat/core/framework/render_mode.h"
#include "anicoat/core/framework/shift_table.h"

namespace anicoat {

// The reconstruction methods are the render modes with a RenderModeSpec::reconstruct (shift,
// weight, iso, and any registered one that has it): one vocabulary (render_mode.h).
using ReconstructMethod = RenderMode;

struct ReconstructOptions {
    ReconstructMethod method = ReconstructMethod::Shift;
    ShiftOptions shift;
    // Low-frequency removal of the characteristic tiles before anything else (0 = off); see
    // lowfreq.h. The mean of every tile is kept, so B_C does not change.
    int lowFreqCutoff = 0;
    // Composition rule (composition.h); the paper's by default.
    CompositionOptions composition;
    // φ* override in degrees (a φh value of the grid): the composition divides by B_A(θh, φ*) at
    // this azimuth and reproduces B_C there, instead of at the azimuth recorded with the
    // characteristic slice. For a slice whose recorded azimuth is wrong, and for the φ*
    // sensitivity study. Empty = the slice's azimuth.
    std::optional<double> phiStarDeg;
    // Shift only: colour-true gains per cell (shift_table.h, colourTrueGains).
    bool colourTrue = false;
    void validate() const;
};

struct ReconstructSummary {
    std::size_t phiStarIndex = 0;  // φh index of the characteristic slice
    std::size_t cells = 0;         // images reconstructed
    std::size_t cappedCells = 0;   // shift: no source bright enough (see ShiftTable)
    std::size_t gainLimitedCells = 0;
    std::size_t guardedRows = 0;  // composition rows whose B_A(θh, φ*) was guarded
    ShiftTable table;             // shift: the table the images were made from
};

// What a method's full-set builder (RenderModeSpec::reconstruct) gets from reconstructCoating,
// after the options are checked and the composition is done (Sec. 6 steps 1-3).
struct ReconstructContext {
    const Coating& slices;          // the input's slices (low-frequency filtered when asked), no full set
    const std::vector<double>& bc;  // B_C, characteristicBrdf(slices)
    const std::vector<double>& ba;  // B_A, anisotropicBrdf(slices)
    const std::vector<double>& b;   // B = composeBrdf(B_C, B_A) (fullIndex layout)
    std::size_t phiStarIndex;       // φh index of the characteristic slice (or the override)
    const ReconstructOptions& options;
};

// The builtin methods' full sets (builtinRenderModes() names them): the shift method (Sec. 6
// step 4; fills summary.table and its counts), the weighting baseline and the isotropic one
// (baselines.h).
FullSet reconstructShift(const ReconstructContext& context, ReconstructSummary& summary);
FullSet reconstructWeighting(const ReconstructContext& context, ReconstructSummary& summary);
FullSet reconstructIsotropic(const ReconstructContext& context, ReconstructSummary& summary);

// Returns a coating with the input's slices (low-frequency filtered when asked) and the
// reconstructed full set; provenance gains a "reconstruction" record. Any full set of the input
// is not carried over. Throws FormatError when a slice is missing or disagrees with the grid,
// ValueError for bad options or BRDF values.
Coating reconstructCoating(const Coating& input, const ReconstructOptions& options = {},
                           ReconstructSummary* summary = nullptr);

// `target` with its anisotropic slice replaced by `slice`, sampled on `sliceGrid`. The θh and φh
// axes of both grids must agree (FormatError naming the axis otherwise); θd is not used by the
// slice. Hook for `--anisotropy`: a coating folder today; the parametric model's params file
// evaluates into an AnisotropicSlice on target.grid and goes through here as well.
Coating withAnisotropy(const Coating& target, const AnisotropicSlice& slice, const AngularGrid& sliceGrid);

// A render mode that reconstructs (renderModes(): "shift" | "weight" | "iso", their aliases and
// the registered methods);
// "nearest" | "below". ValueError naming the accepted words otherwise.
ReconstructMethod parseReconstructMethod(const std::string& word);
ShiftSearch parseShiftSearch(const std::string& word);
const char* searchName(ShiftSearch search);

}  // namespace anicoat
