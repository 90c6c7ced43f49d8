// anicoat fit / edit / slice / transfer: the parametric anisotropy model (Filip et al. 2021, Sec. 7).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>
#include <CLI/CLI.hpp>

#include "anicoat/core/util/atomic_file.h"
#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/plot/plot.h"
#include "anicoat/fit/fit_model.h"
#include "commands.h"

namespace anicoat::cli {

namespace fs = std::filesystem;

namespace {

struct FitArgs {
    std::string coating, out, plotFile, lobe = "gaussian", rhoRef = "fit";
    bool symmetric = false, noPlot = false;
    int starts = 8, maxIterations = 100;
    std::uint64_t seed = 1;
    double nu = 4.0;
};

struct EditArgs {
    std::string params, out, set;
    double scaleIntensity = 1.0, scaleWidth = 1.0, rotateDeg = 0.0;
};

struct SliceArgs {
    std::string params, out, grid, coating, plotFile;
};

struct TransferArgs {
    std::string source, target, out;
    double intensity = 1.0;
};

fs::path defaultPlotPath(const fs::path& params) {
    fs::path p = params;
    p.replace_extension(".png");
    return p;
}

Coating loadSliceCoating(const std::string& dir) {
    LoadOptions o;
    o.loadFull = false;
    Coating c = loadCoating(dir, o);
    if (!c.anisotropic) throw FormatError(dir + ": the coating has no anisotropic slice to fit");
    return c;
}

void printSummary(const char* what, const AnisoModelParams& p, const FitSummary& s) {
    std::printf("%-10s %-9s cost %.6g  RMSE remapped %.5f  linear %.5g 1/sr  %d it  %d starts (best %d)  %.1f ms\n",
                what, lobeTypeName(p.lobe), s.cost, s.rmseRemapped, s.rmseLinear, s.iterations, s.starts,
                s.winningStart, s.timeMs);
}

// "NTH:STEP,NPH:STEP" in degrees, both axes from 0; φd is 90° as in the paper.
AngularGrid parseGrid(const std::string& spec) {
    unsigned nT = 0, nP = 0;
    double sT = 0, sP = 0;
    char c1 = 0, c2 = 0, c3 = 0;
    std::istringstream in(spec);
    if (!(in >> nT >> c1 >> sT >> c2 >> nP >> c3 >> sP) || c1 != ':' || c2 != ',' || c3 != ':')
        throw ValueError("--grid '" + spec + "': expected NTHETA:STEP_DEG,NPHI:STEP_DEG, e.g. 18:5,24:15");
    if (nT > kMaxAxisSamples || nP > kMaxAxisSamples)
        throw ValueError("--grid '" + spec + "': at most " + std::to_string(kMaxAxisSamples) + " samples per axis");
    AngularGrid g = AngularGrid::uniformDeg(nT, sT, 1, 15.0, nP, sP, 90.0);
    g.validate();
    return g;
}

void writeSliceCsv(const fs::path& path, const AngularGrid& g, const std::vector<double>& v) {
    {
        std::ostringstream out;
        out << "theta_h_deg,phi_h_deg,theta_d_deg,phi_d_deg,brdf\n";
        out.precision(17);
        for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
            for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip)
                out << radToDeg(g.theta_h[ih]) << ',' << radToDeg(g.phi_h[ip]) << ",0," << radToDeg(g.phi_d) << ','
                    << v[g.anisoIndex(ih, ip)] << '\n';
        writeFileAtomic(path, out.str());  // temporary sibling with pid+random, fsync, rename
    }
}

void addFit(CLI::App& app, int& rc) {
    auto a = std::make_shared<FitArgs>();
    CLI::App* cmd = app.add_subcommand("fit", "Fit the parametric anisotropy model to a coating's anisotropic slice");
    cmd->add_option("COATING", a->coating, "Coating folder with an anisotropic slice")->required();
    cmd->add_option("--out", a->out, "Params file to write (JSON)")->required();
    cmd->add_option("--lobe", a->lobe, "Lobe shape: " + lobeNames(kLobes) + ", or best (fit each, keep the best)")
        ->capture_default_str();
    cmd->add_flag("--symmetric", a->symmetric, "Mirror every lobe at mu + 180 deg (a two-fold symmetric material)");
    cmd->add_option("--plot", a->plotFile, "Fit figure PNG (default: the params path with .png)");
    cmd->add_flag("--no-plot", a->noPlot, "Do not write the fit figure");
    cmd->add_option("--starts", a->starts,
                    "Starts run to convergence (the data guesses, then the best-screened structured starts)")
        ->capture_default_str();
    cmd->add_option("--max-iterations", a->maxIterations, "Levenberg-Marquardt iterations per start")
        ->capture_default_str();
    cmd->add_option("--rho-ref", a->rhoRef,
                    "Remap reference: fit (fitted with the model), min (the slice minimum), or a value in 1/sr")
        ->capture_default_str();
    cmd->add_option("--seed", a->seed, "Seed of the perturbed starts")->capture_default_str();
    cmd->add_option("--nu", a->nu, "Student-t degrees of freedom (fixed)")->capture_default_str();
    cmd->callback([a, &rc] {
        const Coating c = loadSliceCoating(a->coating);
        fit::FitOptions o;
        o.symmetric = a->symmetric;
        o.multiStart = a->starts;
        o.maxIterations = a->maxIterations;
        o.seed = a->seed;
        o.nu = a->nu;
        if (a->rhoRef == "min") {
            o.rhoRef = defaultRhoRef(c.anisotropic->values);
        } else if (a->rhoRef != "fit") {
            double v = 0.0;
            std::size_t used = 0;
            try {
                v = std::stod(a->rhoRef, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used == 0 || used != a->rhoRef.size() || !std::isfinite(v) || v < 0.0)
                throw ValueError("--rho-ref '" + a->rhoRef + "': expected fit, min or a BRDF value >= 0 in 1/sr");
            o.rhoRef = v;
        }
        fit::FitResult best;
        if (a->lobe == "best") {
            const fit::BestLobeReport rep = fit::fitBestLobe(c.grid, c.anisotropic->values, o);
            for (const auto& f : rep.fits) printSummary("candidate", f.result.params, f.result.summary);
            best = rep.fits[rep.best].result;
            std::printf("best lobe: %s\n", lobeTypeName(rep.fits[rep.best].lobe));
        } else {
            o.lobe = lobeTypeFromName(a->lobe);
            best = fit::fitAnisotropicSlice(c.grid, c.anisotropic->values, o);
        }
        saveParams(a->out, best.params, &best.summary);
        printSummary("fit", best.params, best.summary);
        std::printf("params:    %s\n", a->out.c_str());
        if (!a->noPlot) {
            const fs::path png = a->plotFile.empty() ? defaultPlotPath(a->out) : fs::path(a->plotFile);
            plot::savePng(png, renderFitFigure(c.grid, c.anisotropic->values, best.params, &best.summary, c.name));
            std::printf("figure:    %s\n", png.string().c_str());
        }
        rc = 0;
    });
}

void addEdit(CLI::App& app, int& rc) {
    auto a = std::make_shared<EditArgs>();
    CLI::App* cmd = app.add_subcommand("edit", "Edit model params: set values, scale the highlight, rotate");
    cmd->add_option("PARAMS", a->params, "Params file to read")->required();
    cmd->add_option("--out", a->out, "Params file to write (default: overwrite PARAMS)");
    cmd->add_option("--set", a->set,
                    "name=value,... with angles in degrees and w per degree (a1, sigmaTheta1, muPhi1, sigmaPhi1, a2, "
                    "muTheta2, sigmaTheta2, muPhi2, sigmaPhi2, c, w, nu, rhoRef)");
    cmd->add_option("--scale-intensity", a->scaleIntensity, "Multiply the azimuthal highlight's amplitude a2")
        ->capture_default_str();
    cmd->add_option("--scale-width", a->scaleWidth, "Multiply the azimuthal highlight's width sigmaPhi2")
        ->capture_default_str();
    cmd->add_option("--rotate", a->rotateDeg, "Rotate both lobes about the normal by this many degrees")
        ->capture_default_str();
    cmd->callback([a, &rc] {
        AnisoModelParams p = loadParams(a->params);
        std::stringstream ss(a->set);
        std::string item;
        while (std::getline(ss, item, ',')) {
            if (item.empty()) continue;
            const auto eq = item.find('=');
            if (eq == std::string::npos) throw ValueError("--set '" + item + "': expected name=value");
            const std::string name = item.substr(0, eq), value = item.substr(eq + 1);
            double v = 0;
            try {
                std::size_t used = 0;
                v = std::stod(value, &used);
                if (used != value.size()) throw std::invalid_argument(value);
            } catch (const std::exception&) {
                throw ValueError("--set " + name + ": '" + value + "' is not a number");
            }
            setParam(p, name, v);
        }
        if (a->scaleIntensity != 1.0) scaleIntensity(p, a->scaleIntensity);
        if (a->scaleWidth != 1.0) scaleWidth(p, a->scaleWidth);
        if (a->rotateDeg != 0.0) rotate(p, degToRad(a->rotateDeg));
        const std::string out = a->out.empty() ? a->params : a->out;
        saveParams(out, p);  // an edited model carries no fit summary
        std::printf("params:    %s\n", out.c_str());
        rc = 0;
    });
}

void addSlice(CLI::App& app, int& rc) {
    auto a = std::make_shared<SliceArgs>();
    CLI::App* cmd = app.add_subcommand("slice", "Evaluate model params into an anisotropic slice at any resolution");
    cmd->add_option("PARAMS", a->params, "Params file")->required();
    cmd->add_option("--out", a->out, "CSV to write (the dataset's anisotropic.csv format)")->required();
    cmd->add_option("--grid", a->grid, "NTHETA:STEP_DEG,NPHI:STEP_DEG from 0 (default 18:5,24:15, the paper's)");
    cmd->add_option("--coating", a->coating, "Take the grid from this coating folder instead");
    cmd->add_option("--plot", a->plotFile, "Also write a heat map PNG of the slice (log10 BRDF)");
    cmd->callback([a, &rc] {
        const AnisoModelParams p = loadParams(a->params);
        AngularGrid g = AngularGrid::paperDefault();
        if (!a->grid.empty() && !a->coating.empty()) throw ValueError("slice: give --grid or --coating, not both");
        if (!a->grid.empty()) g = parseGrid(a->grid);
        if (!a->coating.empty()) {
            LoadOptions o;
            o.loadFull = false;
            g = loadCoating(a->coating, o).grid;
        }
        const std::vector<double> v = evaluateSlice(p, g);
        writeSliceCsv(a->out, g, v);
        std::printf("slice:     %s (%zu x %zu)\n", a->out.c_str(), g.nTheta_h(), g.nPhi_h());
        if (!a->plotFile.empty()) {
            std::vector<double> logV;
            for (double x : v) logV.push_back(std::log10(std::max(x, 1e-6)));
            plot::savePng(a->plotFile, plot::renderHeatMap(plot::anisoSliceHeatMap(g, std::move(logV),
                                                                                   "model slice, log10 BRDF", "log10"),
                                                           640, 420));
            std::printf("figure:    %s\n", a->plotFile.c_str());
        }
        rc = 0;
    });
}

void addTransfer(CLI::App& app, int& rc) {
    auto a = std::make_shared<TransferArgs>();
    CLI::App* cmd =
        app.add_subcommand("transfer", "Transfer anisotropy from a coating or params to an isotropic coating");
    cmd->add_option("--anisotropy", a->source, "Source: a coating folder (its anisotropic slice) or a params file")
        ->required();
    cmd->add_option("--to", a->target, "Target coating folder (its characteristic slice is used)")->required();
    cmd->add_option("--out", a->out, "Coating folder to write")->required();
    cmd->add_option("--intensity", a->intensity, "Scale of the new anisotropic slice")->capture_default_str();
    cmd->callback([a, &rc] {
        LoadOptions o;
        o.loadFull = false;
        const Coating target = loadCoating(a->target, o);
        Coating out;
        if (fs::is_directory(a->source)) {
            const Coating src = loadSliceCoating(a->source);
            out = transferAnisotropy(src.grid, *src.anisotropic, target, a->intensity);
            out.provenance["anisotropyTransfer"]["source"] = src.name;
        } else {
            out = transferAnisotropy(loadParams(a->source), target, a->intensity);
            out.provenance["anisotropyTransfer"]["source"] = a->source;
        }
        saveCoating(out, a->out);
        std::printf("coating:   %s (characteristic slice of %s at phi_h = %g deg, anisotropy from %s)\n",
                    a->out.c_str(), target.name.c_str(), radToDeg(out.characteristic->phi_h), a->source.c_str());
        rc = 0;
    });
}

}  // namespace

void addModelCommands(CLI::App& app, int& rc) {
    addFit(app, rc);
    addEdit(app, rc);
    addSlice(app, rc);
    addTransfer(app, rc);
}

}  // namespace anicoat::cli
