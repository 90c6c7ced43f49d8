// Anisotropy transfer between coatings (Filip et al. 2021, Sec. 8.4), from a measured
// anisotropic slice or from model params.
#pragma once

#include "anicoat/core/dataset/coating.h"
#include "anicoat/core/geometry/grid.h"
#include "anicoat/core/model/aniso_params.h"

namespace anicoat {

// The source's azimuthal modulation M(θh, φh) = B_A,src(θh, φh) / B_A,src(θh, φ*_src), relative
// to its characteristic azimuth φ* (characteristicAzimuthIndex, kDefaultAzimuthRule), resampled onto the target's
// grid, is applied to the target's retro-reflective column B_C,target(θh, θd = 0) (luminance of
// the characteristic images at θd index 0) times `intensity`. The characteristic images are
// untouched; its azimuth label phi_h becomes the target-grid azimuth nearest φ*_src, where the
// new slice equals B_C (so the composition B_C·B_A/B_A(φ*) stays consistent). Any full
// reference set of the target is dropped.
Coating transferAnisotropy(const AngularGrid& sourceGrid, const AnisotropicSlice& source, const Coating& target,
                           double intensity = 1.0);
Coating transferAnisotropy(const AnisoModelParams& source, const Coating& target, double intensity = 1.0);

}  // namespace anicoat
