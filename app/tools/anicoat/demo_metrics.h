// Image metrics of the demo report: the computational analogue of the paper's psychophysical
// study (Filip et al. 2021, Sec. 8.3) on rendered images.
#pragma once

#include "anicoat/core/dataset/image.h"

namespace anicoat::cli {

// Mean CIE 1976 colour difference ΔE*ab between two linear HDR renders of the same scene, over
// the pixels where either render is non-black (the object). Both are tone-mapped identically:
// scaled so that the reference's 99th-percentile luminance maps to 1, clipped, sRGB-encoded,
// then converted to CIELAB (D65 white). FormatError when the shapes differ.
double meanDeltaE76(const Image& render, const Image& reference);

// meanDeltaE76 after pooling both renders spatially (two passes of a box filter of the given
// radius, about a Gaussian of σ = radius): compares appearance, not individual flake positions.
inline constexpr int kPoolingRadiusPx = 2;
double pooledDeltaE76(const Image& render, const Image& reference, int radiusPx = kPoolingRadiusPx);

// The paper's 0–10 scale: 10 · d(model, reference) / d(isotropic, reference), where the
// subjects were told that isotropic vs reference is 10.
double relativeScore(double modelDistance, double isotropicDistance);

}  // namespace anicoat::cli
