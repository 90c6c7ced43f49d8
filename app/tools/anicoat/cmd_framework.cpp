// anicoat reconstruct / compare: the anisotropy framework (Filip et al. 2021, Sec. 6 and 8.1).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <nlohmann/json.hpp>
#include <CLI/CLI.hpp>

#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/dataset/compare.h"
#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/framework/reconstruct.h"
#include "commands.h"

namespace anicoat::cli {

namespace fs = std::filesystem;

namespace {

struct ReconstructArgs {
    std::string in, out, method = "shift", search = "nearest", anisotropy, tableOut, composition = "paper";
    double maxGain = kDefaultShiftMaxGain;
    double ownTolerance = 1.0;
    int lowFreq = 0;
    std::optional<double> phiStar;
    double binderIndex = kDefaultBinderIndex;
    bool noFloor = false, colourTrue = false;
};

struct CompareArgs {
    std::string recon, reference, out;
    double nearDeg = 10.0;
    int radius = 2;
    bool noDiff = false;
};

// The anisotropic slice for `--anisotropy`: a coating folder (its anisotropic slice) or a
// parametric-model params file (evaluated on the target's grid).
Coating applyAnisotropySource(const Coating& target, const fs::path& source) {
    if (fs::is_directory(source)) {
        LoadOptions lo;
        lo.loadFull = false;
        const Coating src = loadCoating(source, lo);
        if (!src.anisotropic) throw FormatError(source.string() + ": the coating has no anisotropic slice");
        return withAnisotropy(target, *src.anisotropic, src.grid);
    }
    if (fs::is_regular_file(source)) {
        AnisotropicSlice s;
        s.values = evaluateSlice(loadParams(source), target.grid);
        return withAnisotropy(target, s, target.grid);
    }
    throw IoError(source.string() + ": no such coating folder or params file");
}

void printAggregate(const char* what, const ComparisonAggregate& a) {
    std::printf(
        "%-14s %5zu images  RMSE %.4g  rel. BRDF error mean %.4f max %.4f  sparkle fidelity median %.3f "
        "(in band %.0f%%, typically off by %.2fx)\n",
        what, a.images, a.meanRmse, a.meanRelativeBrdfError, a.maxRelativeBrdfError, a.medianSparkleFidelity,
        100.0 * a.fractionFidelityInBand, a.typicalFidelityFactor);
}

}  // namespace

// `reconstruct`: the full set from the two slices (shift, weight or iso), optionally with another
// anisotropic slice and the shift table as CSV.
static void addReconstructCommand(CLI::App& app, int& rc) {
    auto r = std::make_shared<ReconstructArgs>();
    CLI::App* rec = app.add_subcommand(
        "reconstruct",
        "Rebuild the full theta_h x theta_d x phi_h image set from the characteristic and anisotropic "
        "slices");
    rec->add_option("DIR", r->in, "Coating folder with a characteristic and an anisotropic slice")->required();
    rec->add_option("--out", r->out, "Coating folder to write (slices plus the reconstructed full set)")->required();
    rec->add_option("--method", r->method,
                    renderModeNames(true) +
                        " (shift: the paper's method, weight: the image weighting baseline, iso: the isotropic "
                        "baseline)")
        ->capture_default_str();
    rec->add_option("--search", r->search,
                    "Shift source search: nearest (all theta_h) or below (the pseudocode's "
                    "literal i_S < i_T)")
        ->capture_default_str();
    rec->add_option("--max-gain", r->maxGain, "Largest scale for cells no source is bright enough for")
        ->capture_default_str();
    rec->add_option("--own-gain-tolerance", r->ownTolerance,
                    "Keep a target's own image when it needs at most this gain (1 = the paper's rule)")
        ->capture_default_str();
    rec->add_option("--anisotropy", r->anisotropy,
                    "Take the anisotropic slice from another coating folder or from a "
                    "parametric-model params file (anicoat fit)");
    rec->add_option("--lowfreq-cutoff", r->lowFreq,
                    "Remove spatial frequencies up to K cycles per tile from the "
                    "characteristic tiles first (0 = off)")
        ->capture_default_str();
    rec->add_option("--table-out", r->tableOut,
                    "Write the shift table as CSV (cell, indices, source theta_h index, "
                    "gain, capped, guarded; gain_r/g/b with --colour-true)");
    rec->add_option("--phi-star", r->phiStar,
                    "Use this phi_h (deg, a grid value) as phi* instead of the azimuth "
                    "recorded with the characteristic slice");
    rec->add_option("--composition", r->composition,
                    "BRDF composition: paper (Fig. 11) or internal (azimuthal "
                    "ratio at the internal half vector under the binder)")
        ->capture_default_str();
    rec->add_option("--binder-index", r->binderIndex, "internal composition: refractive index of the binder (1 = none)")
        ->capture_default_str();
    rec->add_flag("--no-floor", r->noFloor,
                  "internal composition: keep the azimuth-independent floor inside the "
                  "azimuthal ratio");
    rec->add_flag("--colour-true", r->colourTrue,
                  "shift: per-channel gains so each image's mean colour is the "
                  "composed colour");
    rec->callback([r, &rc] {
        ReconstructOptions o;
        o.method = parseReconstructMethod(r->method);
        o.shift.search = parseShiftSearch(r->search);
        o.shift.maxGain = r->maxGain;
        o.shift.ownGainTolerance = r->ownTolerance;
        o.lowFreqCutoff = r->lowFreq;
        o.composition.rule = parseCompositionRule(r->composition);
        o.composition.binderIndex = r->binderIndex;
        o.composition.separateFloor = !r->noFloor;
        o.phiStarDeg = r->phiStar;
        o.colourTrue = r->colourTrue;
        o.validate();
        if (!r->tableOut.empty() && o.method != ReconstructMethod::Shift)
            throw ValueError("--table-out needs --method shift (the other methods have no shift table)");
        if (o.colourTrue && o.method != ReconstructMethod::Shift)
            throw ValueError("--colour-true needs --method shift (weight keeps the composed colour already)");
        LoadOptions lo;
        lo.loadFull = false;
        Coating input = loadCoating(r->in, lo);
        if (!r->anisotropy.empty()) input = applyAnisotropySource(input, r->anisotropy);
        ReconstructSummary s;
        const Coating out = reconstructCoating(input, o, &s);
        saveCoating(out, r->out);
        std::printf("%s: %zu images by %s", r->out.c_str(), s.cells, renderModeName(o.method));
        if (o.method == ReconstructMethod::Shift)
            std::printf(" (%s search; %zu cells without a bright enough source, %zu limited to gain %.3g)",
                        searchName(o.shift.search), s.cappedCells, s.gainLimitedCells, o.shift.maxGain);
        std::printf(", phi* = %.6g deg, %s composition\n",
                    out.provenance["reconstruction"]["phi_star_deg"].get<double>(),
                    compositionName(o.composition.rule));
        if (s.guardedRows > 0)
            std::fprintf(stderr,
                         "warning: %zu theta_h row(s) have B_A(theta_h, phi*) below the composition guard (%.3g x the "
                         "slice maximum); their ratios were limited\n",
                         s.guardedRows, kCompositionRelativeFloor);
        if (!r->tableOut.empty()) {
            saveShiftTableCsv(s.table, r->tableOut);
            std::printf("wrote %s\n", r->tableOut.c_str());
        }
        rc = 0;
    });
}

// `compare`: a reconstructed full set against a reference (RMSE, BRDF error, sparkle fidelity).
static void addCompareCommand(CLI::App& app, int& rc) {
    auto c = std::make_shared<CompareArgs>();
    CLI::App* cmp = app.add_subcommand(
        "compare", "Compare a reconstructed full set with a reference: RMSE, BRDF error, sparkle fidelity");
    cmp->add_option("RECON", c->recon, "Coating folder with the reconstructed full set")->required();
    cmp->add_option("REFERENCE", c->reference, "Coating folder with the reference full set")->required();
    cmp->add_option("--out", c->out, "Folder for compare.json and the 3x difference images (diff/*.png)");
    cmp->add_option("--near-specular-deg", c->nearDeg, "theta_h up to which an image counts as near specular")
        ->capture_default_str();
    cmp->add_option("--high-pass-radius", c->radius, "Box-filter radius in pixels whose residual is the sparkle")
        ->capture_default_str();
    cmp->add_flag("--no-diff-images", c->noDiff, "Write only compare.json");
    cmp->callback([c, &rc] {
        CompareOptions o;
        o.nearSpecularDeg = c->nearDeg;
        o.highPassRadiusPx = c->radius;
        o.validate();
        const Coating a = loadCoating(c->recon);
        const Coating b = loadCoating(c->reference);
        if (!a.full) throw FormatError(c->recon + ": the coating has no full set to compare");
        if (!b.full) throw FormatError(c->reference + ": the coating has no full reference set");
        if (!gridsAgree(a.grid, b.grid))
            throw FormatError(c->recon + " and " + c->reference + ": the angular grids disagree (beyond 1e-6 deg)");
        if (a.tileWidthPx != b.tileWidthPx || a.tileHeightPx != b.tileHeightPx)
            throw FormatError(c->recon + " and " + c->reference + ": the tile sizes disagree");
        const ComparisonReport rep = compareSets(a.grid, *a.full, *b.full, o);
        printAggregate("overall", rep.overall);
        printAggregate("near specular", rep.nearSpecular);
        printAggregate("off specular", rep.offSpecular);
        if (!c->out.empty()) {
            const fs::path dir(c->out);
            fs::create_directories(dir / "diff");
            saveComparisonJson(rep, dir / "compare.json");
            if (!c->noDiff)
                for (std::size_t i = 0; i < rep.images.size(); ++i) {
                    const ImageComparison& m = rep.images[i];
                    fs::path name = fullFileName(a.grid.theta_h[m.ih], a.grid.theta_d[m.id], a.grid.phi_h[m.ip]);
                    name.replace_extension(".png");
                    writePng8(dir / "diff" / name.filename(), differenceImage(a.full->images[i], b.full->images[i]));
                }
            std::printf("wrote %s\n", (dir / "compare.json").string().c_str());
        }
        rc = 0;
    });
}

void addFrameworkCommands(CLI::App& app, int& rc) {
    addReconstructCommand(app, rc);
    addCompareCommand(app, rc);
}

}  // namespace anicoat::cli
