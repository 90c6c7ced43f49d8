// A render mode defined outside the library, as docs/development.md's recipe adds one: one spec
// (its word, what it needs, its table builder and full-set builder) and one registerRenderMode
// call. The core and GL tests use it to show that such a mode is parsed, listed, tabled,
// reconstructed and rendered like a builtin one.
#pragma once

#include "anicoat/core/framework/baselines.h"
#include "anicoat/core/framework/reconstruct.h"
#include "anicoat/core/framework/render_mode.h"
#include "anicoat/core/shading/render_table.h"

namespace anicoat::test {

// "half-iso": the isotropic mode at half the radiance. Its table shows the characteristic image
// of the cell's (θh, θd) like iso's, at scale 0.5; as a reconstruction method its full set is the
// isotropic baseline with every image halved.
inline constexpr float kHalfIsoScale = 0.5f;

inline RenderTable halfIsoTable(const Coating& coating, const ModeTableInputs&) {
    RenderTable t = isotropicTable(coating.grid);
    for (float& s : t.scale) s *= kHalfIsoScale;
    return t;
}

inline FullSet halfIsoFullSet(const ReconstructContext& context, ReconstructSummary&) {
    FullSet full = isotropicBaseline(context.slices);
    for (Image& image : full.images)
        for (float& v : image.values()) v *= kHalfIsoScale;
    return full;
}

inline constexpr RenderModeSpec kHalfIsoSpec{RenderMode{0}, "half-iso",     "half-isotropic", {.characteristic = true},
                                             &halfIsoTable, &halfIsoFullSet};

// The mode's handle, registered on first use (once per process: a second registration of the
// same word is refused).
inline RenderMode halfIsoMode() {
    static const RenderMode mode = registerRenderMode(kHalfIsoSpec);
    return mode;
}

}  // namespace anicoat::test
