// Anisotropy shifting in the SVBRDF (Filip et al. 2021, Sec. 6, step 4, Fig. 13): every target
// image (θh, θd, φh) is a scaled copy of one characteristic image at the same θd, chosen by
// luminance. The table (source index and scale per cell) is what the renderer's table-driven
// mode and live editing use; materializeShift expands it into the full image set.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "anicoat/core/dataset/coating.h"
#include "anicoat/core/geometry/grid.h"
#include "anicoat/core/util/half.h"

namespace anicoat {

enum class ShiftSearch {
    // The source is the characteristic image whose B_C(iS, θd) is the closest value at or above
    // the target B(iT, θd, φh), searched over all θh indices, below or above iT; ties go to the
    // index nearest iT, then to the lower index.
    Nearest,
    // The paper pseudocode's literal variant (Fig. 13, line 7): only indices iS < iT are
    // searched. Row iT = 0 has nothing below it and keeps its own image.
    BelowOnly,
};

// 4: a cell whose target is brighter than every source takes the brightest source scaled by at
// most 4×. Beyond that a scaled copy multiplies the brightest image's sparkle contrast into an
// implausible glare; such cells are counted (ShiftTable::cappedCells, gainLimitedCells) and on
// the synthetic presets they only occur at the specular peak (docs/framework.md).
inline constexpr double kDefaultShiftMaxGain = 4.0;

struct ShiftOptions {
    ShiftSearch search = ShiftSearch::Nearest;
    double maxGain = kDefaultShiftMaxGain;  // upper bound of s where no source is bright enough
    // A target that needs at most this gain over its own image B_C(iT, θd) keeps that image
    // (s = B / B_C(iT) ≤ ownGainTolerance) instead of jumping to a brighter θh. 1 is the paper's
    // rule; 1.25 lets an isotropic coating (φh variation below 1.25×) pass through unchanged.
    double ownGainTolerance = 1.0;
    // Throws ValueError unless maxGain and ownGainTolerance are finite and >= 1.
    void validate() const;
};

// One entry per target cell, AngularGrid::fullIndex(iT, id, ip) layout.
struct ShiftTable {
    AngularGrid grid;
    std::vector<std::uint16_t> source;  // iS: θh index into the characteristic slice (same θd)
    std::vector<float> scale;           // s = B(iT, θd, φh) / B_C(iS, θd), capped at maxGain
    std::size_t cappedCells = 0;        // cells where no source was at least as bright as the target
    std::size_t gainLimitedCells = 0;   // of those, cells where the cap bit (s = maxGain < wanted)
    // Per cell: kShiftCapped, kShiftGainLimited, kShiftGuarded bits (guarded: the composition
    // guard raised B_A(θh, φ*) of the cell's θh row; set by markGuardedRows).
    std::vector<std::uint8_t> flags;
    // Colour-true shifting (colourTrueGains): per cell an RGB factor applied on top of `scale`,
    // so that the image's mean colour is the composed colour. Empty = one scalar per cell (the
    // paper; what the renderer's table holds).
    std::vector<std::array<float, 3>> channelGain;

    std::size_t size() const { return source.size(); }
};

inline constexpr std::uint8_t kShiftCapped = 1, kShiftGainLimited = 2, kShiftGuarded = 4;

// Sets kShiftGuarded on every cell of the θh rows marked in `guardedRows` (one entry per θh).
void markGuardedRows(ShiftTable& table, const std::vector<bool>& guardedRows);

// Colour-true shifting: the shifted image s · S_C(iS) keeps its texture, but its mean chromaticity
// is that of the target's own characteristic image S_C(iT, θd) (the composed colour: the paper
// composes luminance only, so the colour of a cell is the characteristic slice's at (θh, θd), as
// the weighting baseline's). Per channel g_c = (C_c(iT) / Y(iT)) / (C_c(iS) / Y(iS)) from the mean
// RGB `bcRgb` (charIndex layout), so the Rec.709 luminance stays s · Y(iS) = B. Cells with a black
// own or source image keep g = 1. Throws ValueError when `bcRgb` disagrees with the grid.
void colourTrueGains(ShiftTable& table, const std::vector<std::array<double, 3>>& bcRgb);

// The table as CSV, one row per cell: cell, theta_h/theta_d/phi_h index, source theta_h index,
// gain (9 significant digits: a float round-trips), capped, guarded, and gain_r/g/b when the
// table is colour-true. Written atomically; IoError naming the file.
void saveShiftTableCsv(const ShiftTable& table, const std::filesystem::path& path);
// Reads such a file back onto `grid`; FormatError naming the file, line and field otherwise.
ShiftTable loadShiftTableCsv(const std::filesystem::path& path, const AngularGrid& grid);

// Builds the table from B_C (charIndex layout) and the composed B (fullIndex layout).
// Throws ValueError when sizes disagree with the grid or values are NaN, infinite or negative,
// or when a θd column of B_C is entirely zero while a target there is positive.
ShiftTable buildShiftTable(const AngularGrid& grid, const std::vector<double>& bc, const std::vector<double>& b,
                           const ShiftOptions& options = {});

// The shifted image set: image fullIndex(iT, id, ip) = s · S_C(iS, id) (times channelGain per
// channel when the table has it; RGB images only). Throws FormatError when
// the slice does not match the table's grid or its images differ in shape.
FullSet materializeShift(const CharacteristicSlice& slice, const ShiftTable& table);

// The same into an existing set: images that already have the slice's shape are overwritten
// in place (no allocation, no page faults: the steady state of live editing, where the table
// changes and the set is rebuilt); others are (re)allocated.
void materializeShiftInto(const CharacteristicSlice& slice, const ShiftTable& table, FullSet& out);

// A tile stored as IEEE half floats (util/half.h), channels interleaved as in Image: half the
// memory of a float tile. Exact for the dataset's tiles (its EXR files store half, so a loaded
// tile's floats are halves already); otherwise each value is rounded to the nearest half,
// relative error at most 2^-11 for normal values (2^-14 … 65504).
struct HalfTile {
    int width = 0, height = 0, channels = 0;
    std::vector<Half> values;
    bool sameShape(const HalfTile& o) const { return width == o.width && height == o.height && channels == o.channels; }
};
HalfTile toHalfTile(const Image& image);
Image toImage(const HalfTile& tile);
// The characteristic slice's images as half tiles (charIndex layout).
std::vector<HalfTile> toHalfTiles(const CharacteristicSlice& slice);

// materializeShiftInto from half tiles: into a float set (equal to materializing the slice
// rounded to half), or into half tiles, image = half(s · g_c · S_C(iS)) (what writing the float
// set to the dataset's half EXR stores: 278 MiB instead of 556 MiB at 150 × 150 RGB).
void materializeShiftInto(const std::vector<HalfTile>& slice, const ShiftTable& table, FullSet& out);
void materializeShiftInto(const std::vector<HalfTile>& slice, const ShiftTable& table, std::vector<HalfTile>& out);

}  // namespace anicoat
