// anicoat import: a coating from one's own measured images.
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <CLI/CLI.hpp>

#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/import.h"
#include "anicoat/core/util/parse_number.h"
#include "commands.h"

namespace anicoat::cli {

namespace {

struct ImportArgs {
    std::string images, angles, out, name, crop;
    double pitch = 42.0, phi_d = 90.0, scale = 1.0;
    double phi_h = -1.0;
    bool noSrgb = false;
    std::string phiRule = azimuthRuleName(kDefaultAzimuthRule);
};

}  // namespace

void addImportCommands(CLI::App& app, int& rc) {
    auto a = std::make_shared<ImportArgs>();
    CLI::App* cmd = app.add_subcommand(
        "import", "Build a coating from a folder of HDR/PNG images and their angles (CSV or file names)");
    cmd->add_option("IMAGES", a->images, "Folder with the images (EXR, HDR, PNG, TIFF, JPEG)")->required();
    cmd->add_option("--out", a->out, "Coating folder to write")->required();
    cmd->add_option("--angles", a->angles,
                    "CSV with columns file,theta_h_deg,theta_d_deg,phi_h_deg[,phi_d_deg]; without it the angles "
                    "come from file names such as th05_td15_ph030.exr");
    cmd->add_option("--name", a->name, "Coating name (default: the folder's name)");
    cmd->add_option("--pixel-pitch-um", a->pitch, "Pixel pitch of the images in micrometres")->capture_default_str();
    cmd->add_option("--phi-d", a->phi_d, "phi_d in degrees when neither CSV nor names give it")->capture_default_str();
    cmd->add_option("--phi-h", a->phi_h, "phi_h in degrees for names that carry none");
    cmd->add_option("--scale", a->scale, "Factor from pixel values to BRDF in 1/sr")->capture_default_str();
    cmd->add_option("--crop", a->crop, "Crop X,Y,W,H in pixels (the uniform area of the sample)");
    cmd->add_option("--phi-rule", a->phiRule,
                    "A full set's characteristic slice is taken at phi* of its anisotropic slice by this rule: "
                    "log-median, or log-mean (the paper's rule)")
        ->capture_default_str();
    cmd->add_flag("--no-srgb", a->noSrgb, "PNG/JPEG/TIFF values are already linear (do not decode sRGB)");
    cmd->callback([a, &rc] {
        ImportOptions o;
        o.imagesDir = a->images;
        if (!a->angles.empty()) o.anglesCsv = a->angles;
        o.name = a->name;
        o.pixelPitchUm = a->pitch;
        o.phi_dDeg = a->phi_d;
        if (a->phi_h >= 0.0) o.phi_hDeg = a->phi_h;
        o.scale = a->scale;
        o.decodeSrgb = !a->noSrgb;
        o.azimuthRule = parseAzimuthRule(a->phiRule);
        if (!a->crop.empty()) {
            std::array<int, 4> c{};
            std::stringstream ss(a->crop);
            std::string cell;
            int n = 0;
            const char* names[] = {"X", "Y", "W", "H"};
            while (std::getline(ss, cell, ',')) {
                if (n == 4) throw ValueError("--crop '" + a->crop + "': expected X,Y,W,H (four integers)");
                c[n] = static_cast<int>(parseIntegerStrict(cell, std::string("--crop ") + names[n], 0, 1 << 30));
                ++n;
            }
            if (n != 4) throw ValueError("--crop '" + a->crop + "': expected X,Y,W,H (four integers)");
            o.crop = c;
        }
        ImportSummary s;
        const Coating c = importCoating(o, &s);
        saveCoating(c, a->out);
        const auto issues = validateDataset(a->out);
        if (!issues.empty()) throw FormatError(issues.front().message);
        std::cout << "imported " << s.description << "\nwrote " << a->out << "\n";
        rc = 0;
    });
}

}  // namespace anicoat::cli
