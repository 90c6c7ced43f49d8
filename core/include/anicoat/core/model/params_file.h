// The params file of the parametric anisotropy model (versioned JSON) and the fit summary it
// carries next to the parameters.
#pragma once

#include <filesystem>
#include <span>

#include <nlohmann/json_fwd.hpp>

#include "anicoat/core/model/aniso_params.h"
#include "anicoat/core/model/lobes.h"

namespace anicoat {

// Version of the params file; paramsFromJson rejects any other.
inline constexpr int kAnisoParamsVersion = 1;

// How a fit went; written into the params file next to the parameters.
struct FitSummary {
    double cost = 0.0;          // ½ Σ r² in the remapped domain (Ceres' convention)
    double rmseRemapped = 0.0;  // RMSE of remapped values
    double rmseLinear = 0.0;    // RMSE of linear BRDF values, 1/sr
    int iterations = 0;         // LM iterations of the winning start
    double timeMs = 0.0;        // wall time of the whole fit, all starts
    int starts = 0;             // starts tried
    int winningStart = 0;       // index of the start that won (0 = data-driven first guess)
    bool converged = false;     // Ceres reported convergence for the winning start
};

// Versioned JSON: {"version", "lobe", "symmetric", "nu", "rhoRef", "params": {...}, "fit": {...}};
// angles in degrees (keys ending in Deg), w per degree ("wPerDeg").
nlohmann::json paramsToJson(const AnisoModelParams& p, const FitSummary* fit = nullptr);
// FormatError naming the field when one is missing, of the wrong type, out of bounds, when the
// lobe is not one of `lobes` or when the version is not kAnisoParamsVersion.
AnisoModelParams paramsFromJson(const nlohmann::json& j, std::span<const LobeType> lobes = kLobes);
// The fit summary of a params file, when it holds one.
bool fitSummaryFromJson(const nlohmann::json& j, FitSummary& out);

// IoError / FormatError naming the file.
AnisoModelParams loadParams(const std::filesystem::path& path, std::span<const LobeType> lobes = kLobes);
void saveParams(const std::filesystem::path& path, const AnisoModelParams& p,
                const FitSummary* fit = nullptr);  // atomic: temp file + rename

}  // namespace anicoat
