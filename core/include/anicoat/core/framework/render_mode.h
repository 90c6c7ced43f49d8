// The one vocabulary for how a coating's full θh × θd × φh image set is obtained: the measured
// reference, the framework's reconstructions (shift and the two baselines of Filip et al. 2021,
// Sec. 6) and the parametric model's shift table (Sec. 7). `anicoat render --mode`, `anicoat
// reconstruct --method`, the viewer and scene files all name modes through kRenderModes.
#pragma once

#include <array>
#include <string>
#include <string_view>

namespace anicoat {

enum class RenderMode {
    Reference,   // the full measured (or simulated) set
    Shift,       // Fig. 13: shifted, scaled characteristic images
    Isotropic,   // Fig. 14b: the characteristic slice for every azimuth
    Weighting,   // Fig. 12 right: each characteristic image weighted by the composed BRDF
    Parametric,  // Sec. 7: the shift table of the model's anisotropic slice
};

struct RenderModeInfo {
    RenderMode mode;
    std::string_view name;   // the word files and the command line use
    std::string_view alias;  // also accepted when parsing ("" = none)
    bool reconstructs;       // a method of reconstructCoating (from the two slices alone)
};

// Every mode once, in the order menus and help list them. A new mode is one row here, one
// case in modeTable (render_modes.h) and in any switch the compiler then points at.
inline constexpr std::array<RenderModeInfo, 5> kRenderModes{{
    {RenderMode::Reference, "reference", "", false},
    {RenderMode::Shift, "shift", "", true},
    {RenderMode::Isotropic, "iso", "isotropic", true},
    {RenderMode::Weighting, "weight", "weighting", true},
    {RenderMode::Parametric, "parametric", "", false},
}};

const char* renderModeName(RenderMode mode);
// The mode named `name` (or its alias); ValueError listing the names otherwise.
RenderMode parseRenderMode(const std::string& name);
// The names, comma separated ("reference, shift, iso, weight, parametric"); `reconstructOnly`
// keeps the modes reconstructCoating implements.
std::string renderModeNames(bool reconstructOnly = false);

}  // namespace anicoat
