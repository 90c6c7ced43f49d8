// The render table of each mode for a coating (the render-mode policy): the builtin modes' table
// builders, which go through the framework (composition, shift table) and the model, and
// modeTable, which checks a mode's needs and calls its builder, builtin or registered.
#pragma once

#include <vector>

#include <glm/vec3.hpp>

#include "anicoat/core/dataset/coating.h"
#include "anicoat/core/framework/render_mode.h"
#include "anicoat/core/shading/render_table.h"

namespace anicoat {

// The table of a mode for a coating: the mode's builder (RenderModeSpec::table) after the checks
// of what it needs (RenderModeNeeds). The builtins go through the framework (composition.h,
// shift_table.h): weighting s = B/B_C(iT) with B composed from B_C and B_A (0 where B_C is 0);
// shift from buildShiftTable(B_C, B); parametric the same with B_A evaluated from `params`
// (aniso_model.h). Throws ValueError naming the mode and what it lacks (the full set, the
// characteristic or anisotropic slice, model params), FormatError from the builder, ValueError
// for a handle that is no mode. With `colourTrue`, shift and parametric tables carry colour-true
// gains (colourTrueGains).
struct AnisoModelParams;
RenderTable modeTable(const Coating& coating, RenderMode mode, const AnisoModelParams* params = nullptr,
                      bool colourTrue = false);
// The directional albedo ∫ f(ωi, ωo) cosθi dωi of a table over its tile means, at
// cosθo = (k + ½) / kAlbedoSamples (k = 0 … kAlbedoSamples − 1), averaged over the view azimuth:
// what the environment's smooth remainder (ShadingSettings::lightRemainder) is shaded with.
// `means` per image of the table's source (tileMeans).
inline constexpr int kAlbedoSamples = 16;
std::vector<glm::vec3> tableAlbedo(const AngularGrid& grid, const RenderTable& table,
                                   const std::vector<glm::vec3>& means);
// Linear in cosθo between the samples, clamped at the ends (environment_lighting.glsl alike).
glm::dvec3 albedoAt(const std::vector<glm::vec3>& albedo, double cosTheta_o);
// Modes a coating can render without params, in renderModes() order: those whose needs its
// slices meet (reference needs the full set; iso, weight and shift the characteristic slice,
// weight and shift also the anisotropic slice) and that do not need the model.
std::vector<RenderMode> availableModes(const Coating& coating);

}  // namespace anicoat
