// Building a coating from a folder of measured images (HDR or PNG) and their angles, so that
// one's own gonioreflectometer data enters anicoat with the same checks as a loaded coating.
#pragma once

#include <filesystem>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "anicoat/core/dataset/coating.h"
#include "anicoat/core/framework/characteristic.h"

namespace anicoat {

struct ImportOptions {
    std::filesystem::path imagesDir;                 // folder with the images
    std::optional<std::filesystem::path> anglesCsv;  // file,theta_h_deg,theta_d_deg,phi_h_deg[,phi_d_deg]
    std::string name;                                // coating name (default: the folder's name)
    double pixelPitchUm = 42.0;
    double phi_dDeg = 90.0;                  // used when neither the CSV nor the name gives φd
    std::optional<double> phi_hDeg;          // for file names that carry no φh
    double scale = 1.0;                      // multiplies pixel values into BRDF (1/sr)
    bool decodeSrgb = true;                  // PNG/JPEG values are sRGB-encoded: linearize
    std::optional<std::array<int, 4>> crop;  // x, y, width, height in pixels
    // A full set's characteristic slice is taken at φ* of its anisotropic slice by this rule.
    AzimuthRule azimuthRule = kDefaultAzimuthRule;
    void validate() const;
};

struct ImportSummary {
    std::size_t images = 0;
    bool characteristic = false;
    bool anisotropic = false;
    bool full = false;
    std::string description;  // one paragraph for the user
};

// Reads every image, places it on the grid its angles span and fills the slices it can:
// the characteristic slice from the one azimuth whose θh × θd set is complete (or, with a full
// set, at φ* of the anisotropic slice), the anisotropic slice from the images at θd = 0
// (luminance of each image's mean), and the full set when every (θh, θd, φh) is present.
// Throws IoError / FormatError naming the image or CSV line and what is wrong.
Coating importCoating(const ImportOptions& options, ImportSummary* summary = nullptr);

// Angles from a file name such as "th05_td15_ph030.exr" or "img_th5.0_td15_ph30.png"
// (degrees); false when the name carries no θh and θd.
bool anglesFromFileName(const std::string& fileName, double& theta_hDeg, double& theta_dDeg,
                        std::optional<double>& phi_hDeg, std::optional<double>& phi_dDeg);

}  // namespace anicoat
