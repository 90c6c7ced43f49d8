// The angular grid's JSON form, the one codec of the dataset manifest (coating.json) and the
// capture manifest (capture.json): {"theta_h_deg": [...], "theta_d_deg": [...], "phi_h_deg": [...],
// "phi_d_deg": x}, degrees with 12 significant digits so that grids defined in degrees round-trip.
#pragma once

#include <string>

#include <nlohmann/json_fwd.hpp>

#include "anicoat/core/geometry/grid.h"

namespace anicoat {

nlohmann::json gridToJson(const AngularGrid& grid);

// Reads a grid object found at the field path `where` ("grid"). Throws FormatError naming the
// field ("field 'grid.theta_h_deg[3]' must be a number, is string"; missing fields, non-finite
// numbers and axes of more than kMaxAxisSamples values likewise). The grid is not validate()d:
// callers report an inconsistent grid in their own terms.
AngularGrid gridFromJson(const nlohmann::json& grid, const std::string& where = "grid");

}  // namespace anicoat
