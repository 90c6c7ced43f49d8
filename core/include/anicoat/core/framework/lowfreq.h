// Low-frequency removal (Filip et al. 2021, Sec. 4): the lowest spatial frequencies of a tile
// are taken out in Fourier space, keeping its mean, so that tiling a sample whose coating was
// applied non-uniformly shows no visible repetition. This is the only place that uses FFTW.
#pragma once

#include <vector>

#include "anicoat/core/dataset/image.h"

namespace anicoat {

// Zeroes every Fourier coefficient (kx, ky) ≠ (0, 0) with kx² + ky² ≤ cutoff² (frequencies in
// cycles per tile, on the periodic tile), channel by channel; the mean (DC term) is kept.
// Values that fall below 0 are clamped to 0 and the channel is then rescaled to its original
// mean, so a BRDF image stays non-negative and keeps its average. cutoff 0 leaves the image
// unchanged. Throws ValueError when cutoff < 0 or cutoff ≥ min(width, height) / 2 (that would
// remove most of the sparkle too).
void removeLowFrequencies(Image& image, int cutoff);

// The same for every image of a set, over both cores.
void removeLowFrequencies(std::vector<Image>& images, int cutoff);

// Spectral energy of an image's luminance (or single channel) in the band
// loCutoff² < kx² + ky² ≤ hiCutoff² (cycles per tile), normalised per pixel. Used by tests and
// the documentation to show what the removal takes out.
double bandEnergy(const Image& image, double loCutoff, double hiCutoff);

}  // namespace anicoat
