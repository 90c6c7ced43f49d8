// The one vocabulary for how a coating's full θh × θd × φh image set is obtained: the measured
// reference, the framework's reconstructions (shift and the two baselines of Filip et al. 2021,
// Sec. 6) and the parametric model's shift table (Sec. 7). A mode is one RenderModeSpec; the
// builtin ones are the rows of builtinRenderModes() and registerRenderMode adds one from outside
// core. `anicoat render --mode`, `anicoat reconstruct --method`, the viewer and scene files name,
// list and build modes through that registry (renderModes()).
#pragma once

#include <compare>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace anicoat {

struct AnisoModelParams;
struct Coating;
struct FullSet;
struct ReconstructContext;  // reconstruct.h
struct ReconstructSummary;  // reconstruct.h
struct RenderTable;         // render_table.h

// A render mode: a handle on one row of the registry, compared, ordered and hashed by that row,
// so that tables can be keyed by it. The builtins are the named constants below (the rows of
// builtinRenderModes() in this order); a registered mode's handle is what registerRenderMode
// returns, or parseRenderMode of its name.
class RenderMode {
public:
    constexpr explicit RenderMode(std::uint16_t id) : m_id(id) {}
    constexpr std::uint16_t id() const { return m_id; }
    friend constexpr bool operator==(RenderMode, RenderMode) = default;
    friend constexpr auto operator<=>(RenderMode, RenderMode) = default;

    static const RenderMode Reference;   // the full measured (or simulated) set
    static const RenderMode Shift;       // Fig. 13: shifted, scaled characteristic images
    static const RenderMode Isotropic;   // Fig. 14b: the characteristic slice for every azimuth
    static const RenderMode Weighting;   // Fig. 12 right: each characteristic image weighted by the composed BRDF
    static const RenderMode Parametric;  // Sec. 7: the shift table of the model's anisotropic slice

private:
    std::uint16_t m_id;
};

inline constexpr RenderMode RenderMode::Reference{0};
inline constexpr RenderMode RenderMode::Shift{1};
inline constexpr RenderMode RenderMode::Isotropic{2};
inline constexpr RenderMode RenderMode::Weighting{3};
inline constexpr RenderMode RenderMode::Parametric{4};

// What a mode's table is built from. modeTable checks these before it calls the mode's builder
// and names what is missing; the renderer and the viewer ask them instead of naming modes.
struct RenderModeNeeds {
    bool full = false;            // the full set (the table shows full-set images)
    bool characteristic = false;  // the characteristic slice (the table shows its images)
    bool anisotropic = false;     // an anisotropic slice: the coating's own (the viewer may use another source's)
    bool model = false;           // the parametric model's params

    // Neither a slice nor the model: the table follows from the tiles and the grid, so the GL
    // renderer builds it itself when it uploads a coating (CoatingRenderer::setCoating).
    constexpr bool tilesAlone() const { return !anisotropic && !model; }
};

// What a table builder gets beside the coating (modeTable's arguments).
struct ModeTableInputs {
    const AnisoModelParams* params = nullptr;  // non-null when needs.model
    bool colourTrue = false;                   // colour-true gains, for modes that have them (shift_table.h)
};

// The table of the mode for a coating that has what `needs` lists (already checked).
using ModeTableBuilder = RenderTable (*)(const Coating& coating, const ModeTableInputs& inputs);
// A reconstruction method's full set from the two slices and the composed BRDF (reconstruct.h);
// it fills what it measured into the summary.
using ModeReconstructor = FullSet (*)(const ReconstructContext& context, ReconstructSummary& summary);

// One render mode.
struct RenderModeSpec {
    RenderMode mode{0};      // the registry's handle (registerRenderMode assigns it)
    std::string_view name;   // the word files and the command line use
    std::string_view alias;  // also accepted when parsing ("" = none)
    RenderModeNeeds needs;
    ModeTableBuilder table = nullptr;
    // Non-null: a method of reconstructCoating (from the two slices alone).
    ModeReconstructor reconstruct = nullptr;

    bool reconstructs() const { return reconstruct != nullptr; }
};

// The builtin modes, once, in the order menus and help list them: reference, shift, iso, weight,
// parametric (core/src/shading/render_modes.cpp, beside their table builders).
std::span<const RenderModeSpec> builtinRenderModes();

// Adds a mode and returns its handle; the name and alias are copied. ValueError when the name is
// empty, the name or alias is already a word of another mode, or the spec has no table builder.
// Registration is expected before use, like registerKinematics: lookups and registration take
// one lock, so both are safe from any thread, but a list taken with renderModes() does not see a
// mode registered after it, and code that lists modes once (the CLI help, a menu built once)
// shows only those registered by then. Modes are never removed.
RenderMode registerRenderMode(const RenderModeSpec& spec);
// Every mode, the builtins first, then the registered ones in registration order.
std::vector<RenderModeSpec> renderModes();
// The mode's row; ValueError "unknown render mode" for a handle that is no row.
const RenderModeSpec& renderModeSpec(RenderMode mode);

const char* renderModeName(RenderMode mode);  // "?" for a handle that is no row
// The mode named `name` (or its alias); ValueError listing the names otherwise.
RenderMode parseRenderMode(const std::string& name);
// The names, comma separated ("reference, shift, iso, weight, parametric", then the registered
// ones); `reconstructOnly` keeps the modes reconstructCoating implements.
std::string renderModeNames(bool reconstructOnly = false);

}  // namespace anicoat

template <>
struct std::hash<anicoat::RenderMode> {
    std::size_t operator()(anicoat::RenderMode m) const noexcept { return m.id(); }
};
