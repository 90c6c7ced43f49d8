// Validation of a reconstructed image set against the full reference (Filip et al. 2021,
// Sec. 8.1, Fig. 14): per-image RMSE, relative BRDF error and sparkle fidelity, aggregated per θh,
// near and off specular and overall, plus the paper's 3× difference images. Used by
// `anicoat compare`, the demo report and the renderer's comparison figure.
#pragma once

#include <cstddef>
#include <filesystem>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "anicoat/core/dataset/coating.h"
#include "anicoat/core/geometry/grid.h"
#include "anicoat/core/dataset/image.h"

namespace anicoat {

// Whether two grids are the same within `toleranceDeg` per angle (the dataset format's 1e-6°:
// a grid a Python writer stored as 14.999999999999998 equals the paper's 15).
bool gridsAgree(const AngularGrid& a, const AngularGrid& b, double toleranceDeg = 1e-6);

struct CompareOptions {
    // θh at or below which an image counts as near specular; 10° as the sparkle check of the
    // synthetic coatings (issue 3) uses.
    double nearSpecularDeg = 10.0;
    // Radius of the periodic box filter whose residual is the "high-frequency" part of an image:
    // 2 px (a 5 × 5 window, 0.2 mm at 42 µm/px) keeps single-flake sparkle and drops shading.
    int highPassRadiusPx = 2;
    // The band a sparkle fidelity must fall in to count as faithful.
    double fidelityLow = 0.7;
    double fidelityHigh = 1.4;
    // Throws ValueError for a negative angle, a radius < 1 or an empty band.
    void validate() const;
};

struct ImageComparison {
    std::size_t ih = 0, id = 0, ip = 0;
    double rmse = 0.0;                // RGB, over all pixels and channels, 1/sr
    double brdfReconstruction = 0.0;  // mean luminance
    double brdfReference = 0.0;
    double relativeBrdfError = 0.0;  // |B_rec − B_ref| / B_ref (guarded)
    double hfReconstruction = 0.0;   // high-frequency energy (mean square of the residual)
    double hfReference = 0.0;
    double sparkleFidelity = 0.0;  // hfReconstruction / hfReference; NaN when the reference is flat
    bool nearSpecular = false;
};

struct ComparisonAggregate {
    std::size_t images = 0;
    double meanRmse = 0.0;
    double meanRelativeBrdfError = 0.0;
    double maxRelativeBrdfError = 0.0;
    double medianSparkleFidelity = 0.0;   // over images with a defined fidelity
    double fractionFidelityInBand = 0.0;  // share of those within [fidelityLow, fidelityHigh]
    // exp(mean |ln fidelity|): the typical factor by which the sparkle energy is off (1 = exact).
    // The median alone hides a two-sided spread, since the images at φ* all sit at 1.
    double typicalFidelityFactor = 0.0;
};

struct ComparisonReport {
    AngularGrid grid;
    CompareOptions options;
    std::vector<ImageComparison> images;          // fullIndex layout
    std::vector<ComparisonAggregate> perTheta_h;  // one per θh
    ComparisonAggregate nearSpecular, offSpecular, overall;

    nlohmann::json toJson() const;
};

// Writes report.toJson() to `path` atomically (temporary file, then rename); IoError naming
// the file on failure.
void saveComparisonJson(const ComparisonReport& report, const std::filesystem::path& path);

// Throws FormatError when the sets do not match the grid or each other image by image.
ComparisonReport compareSets(const AngularGrid& grid, const FullSet& reconstruction, const FullSet& reference,
                             const CompareOptions& options = {});

// Aggregate of any subset of per-image comparisons.
ComparisonAggregate aggregate(const std::vector<ImageComparison>& images, const CompareOptions& options);

// RMSE between two images of the same shape over all pixels and channels (FormatError otherwise).
double imageRmse(const Image& a, const Image& b);

// Mean square of the luminance minus its periodic box-filtered copy (window 2·radius + 1).
double highFrequencyEnergy(const Image& image, int radiusPx);

// Display image of 3 × |reconstruction − reference| (the paper's insets), exposed so that the
// reference's mean luminance maps to 0.5: differences read relative to the image's own level.
inline constexpr double kDifferenceGain = 3.0;
Image differenceImage(const Image& reconstruction, const Image& reference, double gain = kDifferenceGain);

}  // namespace anicoat
