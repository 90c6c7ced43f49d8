// Edits of the parametric anisotropy model (Filip et al. 2021, Sec. 8.2, Fig. 16). Each validates
// the result and throws ValueError naming the field when it leaves the bounds; `p` is unchanged then.
#pragma once

#include <string_view>

#include "anicoat/core/model/aniso_params.h"

namespace anicoat {

// setParam: a struct field name (a1, sigmaTheta1, ..., c, w, nu, rhoRef) or its JSON key;
// angles in degrees, w per degree, as in the file.
void setParam(AnisoModelParams& p, std::string_view name, double value);
// Multiplies the remapped amplitude a2 of the azimuthal highlight by k.
void scaleIntensity(AnisoModelParams& p, double k);
// Multiplies the azimuthal width σφ2 of the azimuthal highlight by k.
void scaleWidth(AnisoModelParams& p, double k);
// Rotates both lobes about the normal: μφ1 and μφ2 += angle (radians), wrapped to [0, 2π).
void rotate(AnisoModelParams& p, double angle);

}  // namespace anicoat
