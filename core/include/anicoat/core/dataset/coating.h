// The in-memory coating: its grid, tile geometry and the slices of its SVBRDF
// (Filip et al. 2021, Sec. 4 and 6). Values are BRDF in 1/sr without the cosine factor, linear
// Rec.709 RGB for images and luminance for the anisotropic slice.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "anicoat/core/dataset/provenance.h"
#include "anicoat/core/geometry/grid.h"
#include "anicoat/core/geometry/halfdiff.h"
#include "anicoat/core/dataset/image.h"

namespace anicoat {

// Characteristic SVBRDF slice: θh × θd images at one azimuth φh = phi_h.
struct CharacteristicSlice {
    double phi_h = 0.0;         // radians
    std::vector<Image> images;  // index grid.charIndex(ih, id)
    // Angles actually realised by the instrument, one per image; empty when they are nominal.
    std::vector<HalfDiff> actual;
};

// Anisotropic BRDF slice: θh × φh luminance values at θd = 0 (retro-reflection).
struct AnisotropicSlice {
    std::vector<double> values;    // index grid.anisoIndex(ih, ip)
    std::vector<HalfDiff> actual;  // as above
};

// The complete θh × θd × φh reference set.
struct FullSet {
    std::vector<Image> images;  // index grid.fullIndex(ih, id, ip)
};

struct Coating {
    std::string name;
    AngularGrid grid = AngularGrid::paperDefault();
    int tileWidthPx = 150;
    int tileHeightPx = 150;
    double pixelPitchUm = 42.0;
    Provenance provenance;
    // Whether the images already hold the reflection of the coating's top (clear-coat) surface
    // (manifest field "top_surface_reflection"; absent: true, as for measured data and the
    // simulator, whose top interface is part of every image). The renderer's clear coat is for
    // data without it.
    std::optional<bool> topSurfaceReflection;

    std::optional<CharacteristicSlice> characteristic;
    std::optional<AnisotropicSlice> anisotropic;
    std::optional<FullSet> full;

    double tileSizeMm() const { return tileWidthPx * pixelPitchUm * 1e-3; }

    // Throws FormatError when the slices disagree with the grid or the tile size, or hold
    // NaN, infinite or negative values.
    void validate() const;
};

}  // namespace anicoat
