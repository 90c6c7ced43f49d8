// Merging a bracket of raw exposures into one HDR BRDF tile (Debevec & Malik 1997 with a linear
// sensor): per sample, the Poisson maximum-likelihood radiance from every unclipped frame.
#pragma once

#include <cstddef>
#include <vector>

#include "anicoat/core/dataset/image.h"
#include "anicoat/device/instrument.h"
#include "anicoat/device/instrument_client.h"

namespace anicoat::device {

struct HdrResult {
    Image brdf;                      // 1/sr, linear RGB, without the cosine factor
    std::size_t clippedSamples = 0;  // saturated even in the shortest exposure (lower bounds)
    // Per-channel spatial mean before negative estimates (noise in black pixels) are clipped to
    // 0 for the image: the unbiased input of a BRDF value.
    std::vector<double> meanRgb;
    double meanLuminance() const;
};

// BRDF = Σ(DN − black) / Σ t over the frames where the sample is below the saturation level,
// divided by the calibration dnPerRadianceMs and cosθi. With shot noise the sum over frames is
// the maximum-likelihood estimate (each frame's DN ~ Poisson(L·t)), so no per-frame weights are
// needed. Throws FormatError when the frames disagree in size or cosθi is not positive.
HdrResult mergeBracket(const std::vector<Frame>& frames, const CameraSpec& camera, double cosTheta_i);

}  // namespace anicoat::device
