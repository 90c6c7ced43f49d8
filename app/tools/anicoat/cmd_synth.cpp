// anicoat synth: list the synthetic coating presets or write one as a coating dataset.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>
#include <CLI/CLI.hpp>

#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/util/json_limits.h"
#include "anicoat/core/synth/synth.h"
#include "commands.h"

namespace anicoat::cli {

namespace {

struct SynthArgs {
    std::string preset;
    std::string out;
    std::string paramsFile;
    bool list = false;
    bool full = false;
    bool coatFree = false;
    int size = 150;
    std::uint64_t seed = 1;
    std::string phiRule = azimuthRuleName(kDefaultAzimuthRule);
};

SynthParams readParamsFile(const std::filesystem::path& path, const SynthParams& base) {
    const nlohmann::json j = readJsonFile(path);  // depth- and size-bounded
    // Keys in the file override the preset's values.
    nlohmann::json merged = base.toJson();
    if (!j.is_object()) throw FormatError("synth parameters '" + path.string() + "' must be a JSON object");
    for (auto it = j.begin(); it != j.end(); ++it) merged[it.key()] = it.value();
    try {
        return SynthParams::fromJson(merged);
    } catch (const ValueError& e) {
        throw ValueError(path.string() + ": " + e.what());
    } catch (const nlohmann::json::exception& e) {
        throw FormatError(path.string() + ": a parameter has the wrong type (" + e.what() + ")");
    }
}

}  // namespace

void addSynthCommands(CLI::App& app, int& rc) {
    auto a = std::make_shared<SynthArgs>();
    CLI::App* cmd = app.add_subcommand("synth", "Write a synthetic effect coating (flake simulation) as a dataset");
    cmd->add_option("PRESET", a->preset, "Preset name (see --list)");
    cmd->add_flag("--list", a->list, "List the presets, one per line, and exit");
    cmd->add_option("--out", a->out, "Output coating folder (written atomically)");
    cmd->add_flag("--full", a->full, "Also write the full theta_h x theta_d x phi_h reference set (2160 images)");
    cmd->add_option("--size", a->size, "Tile size in pixels (square, 42 um pitch)")->check(CLI::Range(1, 4096));
    cmd->add_option("--seed", a->seed, "Random seed; the same seed gives the same bytes");
    cmd->add_flag("--coat-free", a->coatFree,
                  "Write the coat-free form: no top-surface reflection, no interface transmission (the renderer's "
                  "clear coat adds both; manifest top_surface_reflection false)");
    cmd->add_option("--phi-rule", a->phiRule,
                    "How phi* (the characteristic slice's azimuth) is chosen from the anisotropic slice: log-median, "
                    "or log-mean (the paper's rule; docs/framework.md)")
        ->capture_default_str();
    cmd->add_option("--params", a->paramsFile,
                    "JSON file whose keys override the preset's parameters (docs/synthetic-coatings.md)");
    cmd->callback([a, &rc] {
        if (a->list) {
            for (const SynthPresetInfo& p : synthPresets())
                std::cout << std::left << std::setw(30) << p.name << (p.aligned ? "aligned    " : "isotropic  ")
                          << (p.topReflection ? "coat-included  " : "coat-free      ") << p.description << "\n";
            rc = 0;
            return;
        }
        if (a->preset.empty()) throw ValueError("synth: give a PRESET (see 'anicoat synth --list') or --list");
        if (a->out.empty()) throw ValueError("synth: --out DIR is required");
        SynthParams params = synthPreset(a->preset);
        if (!a->paramsFile.empty()) params = readParamsFile(a->paramsFile, params);
        if (a->coatFree) params.topReflection = false;
        SynthOptions o;
        o.sizePx = a->size;
        o.seed = a->seed;
        o.full = a->full;
        o.azimuthRule = parseAzimuthRule(a->phiRule);
        Coating c = synthesizeCoating(params, a->preset, o);
        c.provenance["preset"] = a->preset;
        if (!a->paramsFile.empty()) c.provenance["paramsFile"] = a->paramsFile;
        saveCoating(c, a->out);
        std::cout << a->out << ": " << a->preset << ", " << o.sizePx << "x" << o.sizePx << " px, characteristic phi_h "
                  << c.provenance["characteristicPhiHDeg"].get<double>() << " deg" << (o.full ? ", full set" : "")
                  << "\n";
        rc = 0;
    });
}

}  // namespace anicoat::cli
