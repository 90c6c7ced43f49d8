// SynthParams: validation, JSON form and the built-in presets.
#include <cmath>
#include <set>
#include <string>
#include <nlohmann/json.hpp>

#include "anicoat/core/util/enum_names.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/synth/synth.h"

namespace anicoat {

namespace {

void requireRange(double v, double lo, double hi, const std::string& field) {
    if (!std::isfinite(v) || v < lo || v > hi)
        throw ValueError("synth parameter '" + field + "' = " + std::to_string(v) + " is outside [" +
                         std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

void requireRgb(const glm::dvec3& v, double lo, double hi, const std::string& field) {
    for (int c = 0; c < 3; ++c) requireRange(v[c], lo, hi, field + "[" + std::to_string(c) + "]");
}

constexpr auto kFlakeKinds = enumNames<FlakeKind>(
    "synth parameter 'flakes[].kind'",
    {{FlakeKind::Metallic, "metallic"}, {FlakeKind::Interference, "interference"}, {FlakeKind::Pearl, "pearl"}});
static_assert(kFlakeKinds.unique());

std::string kindName(FlakeKind k) { return std::string(kFlakeKinds.name(k)); }

FlakeKind kindFromName(const std::string& s) {
    if (const std::optional<FlakeKind> k = kFlakeKinds.find(s)) return *k;
    throw ValueError("synth parameter 'flakes[].kind' = '" + s + "' is not one of " + kFlakeKinds.list());
}

constexpr auto kSymmetries = enumNames<AlignmentSymmetry>(
    "synth parameter 'symmetry'",
    {{AlignmentSymmetry::OneSided, "one-sided"}, {AlignmentSymmetry::TwoSided, "two-sided"}});
static_assert(kSymmetries.unique());

AlignmentSymmetry symmetryFromName(const std::string& s) {
    if (const std::optional<AlignmentSymmetry> v = kSymmetries.find(s)) return *v;
    throw ValueError("synth parameter 'symmetry' = '" + s + "' is not one of " + kSymmetries.list());
}

nlohmann::json rgbJson(const glm::dvec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); }

glm::dvec3 rgbFrom(const nlohmann::json& j, const std::string& field) {
    if (!j.is_array() || j.size() != 3)
        throw ValueError("synth parameter '" + field + "' must be an array of 3 numbers");
    glm::dvec3 v;
    for (int c = 0; c < 3; ++c) {
        if (!j[c].is_number()) throw ValueError("synth parameter '" + field + "' must be an array of 3 numbers");
        v[c] = j[c].get<double>();
    }
    return v;
}

double numberFrom(const nlohmann::json& j, const std::string& field) {
    if (!j.is_number()) throw ValueError("synth parameter '" + field + "' must be a number");
    return j.get<double>();
}

void rejectUnknown(const nlohmann::json& j, const std::set<std::string>& known, const std::string& where) {
    if (!j.is_object()) throw ValueError("synth parameters: '" + where + "' must be a JSON object");
    for (auto it = j.begin(); it != j.end(); ++it)
        if (!known.count(it.key())) throw ValueError("synth parameters: unknown key '" + where + it.key() + "'");
}

}  // namespace

void SynthParams::validate() const {
    requireRange(binderIndex, 1.0, 2.5, "binderIndex");
    requireRange(glossRoughness, 0.005, 0.5, "glossRoughness");
    requireRange(surfaceSlopeDeg, 0.0, 10.0, "surfaceSlopeDeg");
    requireRgb(binderAbsorption, 0.0, 5.0, "binderAbsorption");
    requireRgb(baseColor, 0.0, 0.5, "baseColor");
    if (flakes.empty() || flakes.size() > 16)
        throw ValueError("synth parameter 'flakes' must hold 1 to 16 flake classes, not " +
                         std::to_string(flakes.size()));
    double total = 0.0;
    for (std::size_t i = 0; i < flakes.size(); ++i) {
        const FlakeClass& f = flakes[i];
        const std::string at = "flakes[" + std::to_string(i) + "].";
        requireRange(f.weight, 0.0, 1e6, at + "weight");
        total += f.weight;
        requireRgb(f.tint, 0.0, 1.0, at + "tint");
        requireRange(f.filmIndex, 1.0, 4.0, at + "filmIndex");
        requireRange(f.filmThicknessNm, 0.0, 2000.0, at + "filmThicknessNm");
        requireRange(f.filmThicknessSpreadNm, 0.0, 500.0, at + "filmThicknessSpreadNm");
        requireRange(f.roughnessDeg, 0.3, 20.0, at + "roughnessDeg");
        if (f.kind != FlakeKind::Metallic && !(f.filmThicknessNm > 0.0))
            throw ValueError("synth parameter '" + at + "filmThicknessNm' must be positive for " + kindName(f.kind) +
                             " flakes");
    }
    if (!(total > 0.0)) throw ValueError("synth parameter 'flakes[].weight' must not all be zero");
    requireRange(coverage, 0.0, 0.6, "coverage");
    requireRange(flakeSizeUm, 2.0, 200.0, "flakeSizeUm");
    requireRange(flakeSizeSpread, 0.0, 1.0, "flakeSizeSpread");
    requireRange(tiltSigmaDeg, 0.0, 40.0, "tiltSigmaDeg");
    requireRange(alignedFraction, 0.0, 1.0, "alignedFraction");
    requireRange(alignmentAzimuthDeg, -360.0, 360.0, "alignmentAzimuthDeg");
    requireRange(alignmentConcentration, 0.0, 200.0, "alignmentConcentration");
    requireRange(alignedTiltMeanDeg, -60.0, 60.0, "alignedTiltMeanDeg");
    requireRange(alignedTiltSigmaDeg, 0.0, 40.0, "alignedTiltSigmaDeg");
    requireRange(cloudiness, 0.0, 0.9, "cloudiness");
    requireRange(cloudScaleMm, 0.05, 100.0, "cloudScaleMm");
    requireRange(flowLines, 0.0, 0.9, "flowLines");
    requireRange(flowPeriodMm, 0.05, 100.0, "flowPeriodMm");
    requireRange(flowAzimuthDeg, -360.0, 360.0, "flowAzimuthDeg");
    if (cloudiness + flowLines > 0.95)
        throw ValueError(
            "synth parameters 'cloudiness' + 'flowLines' must stay below 0.95 (density must stay positive)");
}

nlohmann::json SynthParams::toJson() const {
    nlohmann::json j;
    j["binderIndex"] = binderIndex;
    j["glossRoughness"] = glossRoughness;
    j["topReflection"] = topReflection;
    j["surfaceSlopeDeg"] = surfaceSlopeDeg;
    j["binderAbsorption"] = rgbJson(binderAbsorption);
    j["baseColor"] = rgbJson(baseColor);
    nlohmann::json fl = nlohmann::json::array();
    for (const FlakeClass& f : flakes) {
        nlohmann::json c;
        c["kind"] = kindName(f.kind);
        c["weight"] = f.weight;
        c["tint"] = rgbJson(f.tint);
        c["filmIndex"] = f.filmIndex;
        c["filmThicknessNm"] = f.filmThicknessNm;
        c["filmThicknessSpreadNm"] = f.filmThicknessSpreadNm;
        c["roughnessDeg"] = f.roughnessDeg;
        fl.push_back(c);
    }
    j["flakes"] = fl;
    j["coverage"] = coverage;
    j["flakeSizeUm"] = flakeSizeUm;
    j["flakeSizeSpread"] = flakeSizeSpread;
    j["tiltSigmaDeg"] = tiltSigmaDeg;
    j["alignedFraction"] = alignedFraction;
    j["alignmentAzimuthDeg"] = alignmentAzimuthDeg;
    j["alignmentConcentration"] = alignmentConcentration;
    j["symmetry"] = std::string(kSymmetries.name(symmetry));
    j["alignedTiltMeanDeg"] = alignedTiltMeanDeg;
    j["alignedTiltSigmaDeg"] = alignedTiltSigmaDeg;
    j["cloudiness"] = cloudiness;
    j["cloudScaleMm"] = cloudScaleMm;
    j["flowLines"] = flowLines;
    j["flowPeriodMm"] = flowPeriodMm;
    j["flowAzimuthDeg"] = flowAzimuthDeg;
    return j;
}

SynthParams SynthParams::fromJson(const nlohmann::json& j) {
    static const std::set<std::string> known = {"binderIndex",
                                                "glossRoughness",
                                                "topReflection",
                                                "surfaceSlopeDeg",
                                                "binderAbsorption",
                                                "baseColor",
                                                "flakes",
                                                "coverage",
                                                "flakeSizeUm",
                                                "flakeSizeSpread",
                                                "tiltSigmaDeg",
                                                "alignedFraction",
                                                "alignmentAzimuthDeg",
                                                "alignmentConcentration",
                                                "symmetry",
                                                "alignedTiltMeanDeg",
                                                "alignedTiltSigmaDeg",
                                                "cloudiness",
                                                "cloudScaleMm",
                                                "flowLines",
                                                "flowPeriodMm",
                                                "flowAzimuthDeg"};
    static const std::set<std::string> knownFlake = {
        "kind", "weight", "tint", "filmIndex", "filmThicknessNm", "filmThicknessSpreadNm", "roughnessDeg"};
    rejectUnknown(j, known, "");
    SynthParams p;
    auto num = [&](const char* key, double& dst) {
        if (j.contains(key)) dst = numberFrom(j.at(key), key);
    };
    num("binderIndex", p.binderIndex);
    num("glossRoughness", p.glossRoughness);
    num("surfaceSlopeDeg", p.surfaceSlopeDeg);
    if (j.contains("topReflection")) {
        if (!j.at("topReflection").is_boolean())
            throw ValueError("synth parameter 'topReflection' must be true or false");
        p.topReflection = j.at("topReflection").get<bool>();
    }
    if (j.contains("binderAbsorption")) p.binderAbsorption = rgbFrom(j.at("binderAbsorption"), "binderAbsorption");
    if (j.contains("baseColor")) p.baseColor = rgbFrom(j.at("baseColor"), "baseColor");
    if (j.contains("flakes")) {
        const auto& fl = j.at("flakes");
        if (!fl.is_array()) throw ValueError("synth parameter 'flakes' must be an array");
        p.flakes.clear();
        for (std::size_t i = 0; i < fl.size(); ++i) {
            const std::string at = "flakes[" + std::to_string(i) + "].";
            rejectUnknown(fl[i], knownFlake, at);
            FlakeClass f;
            if (fl[i].contains("kind")) {
                if (!fl[i]["kind"].is_string()) throw ValueError("synth parameter '" + at + "kind' must be a string");
                f.kind = kindFromName(fl[i]["kind"].get<std::string>());
            }
            auto fnum = [&](const char* key, double& dst) {
                if (fl[i].contains(key)) dst = numberFrom(fl[i].at(key), at + key);
            };
            fnum("weight", f.weight);
            if (fl[i].contains("tint")) f.tint = rgbFrom(fl[i]["tint"], at + "tint");
            fnum("filmIndex", f.filmIndex);
            fnum("filmThicknessNm", f.filmThicknessNm);
            fnum("filmThicknessSpreadNm", f.filmThicknessSpreadNm);
            fnum("roughnessDeg", f.roughnessDeg);
            p.flakes.push_back(f);
        }
    }
    num("coverage", p.coverage);
    num("flakeSizeUm", p.flakeSizeUm);
    num("flakeSizeSpread", p.flakeSizeSpread);
    num("tiltSigmaDeg", p.tiltSigmaDeg);
    num("alignedFraction", p.alignedFraction);
    num("alignmentAzimuthDeg", p.alignmentAzimuthDeg);
    num("alignmentConcentration", p.alignmentConcentration);
    if (j.contains("symmetry")) {
        const auto& s = j.at("symmetry");
        if (!s.is_string())
            throw ValueError("synth parameter 'symmetry' must be a string, one of " + kSymmetries.list());
        p.symmetry = symmetryFromName(s.get<std::string>());
    }
    num("alignedTiltMeanDeg", p.alignedTiltMeanDeg);
    num("alignedTiltSigmaDeg", p.alignedTiltSigmaDeg);
    num("cloudiness", p.cloudiness);
    num("cloudScaleMm", p.cloudScaleMm);
    num("flowLines", p.flowLines);
    num("flowPeriodMm", p.flowPeriodMm);
    num("flowAzimuthDeg", p.flowAzimuthDeg);
    p.validate();
    return p;
}

// ---- presets -------------------------------------------------------------------------------

namespace {

FlakeClass metallic(glm::dvec3 tint, double roughnessDeg, double weight = 1.0) {
    FlakeClass f;
    f.kind = FlakeKind::Metallic;
    f.tint = tint;
    f.roughnessDeg = roughnessDeg;
    f.weight = weight;
    return f;
}

FlakeClass film(FlakeKind kind, double thicknessNm, double spreadNm, glm::dvec3 body, double roughnessDeg,
                double weight = 1.0) {
    FlakeClass f;
    f.kind = kind;
    f.filmThicknessNm = thicknessNm;
    f.filmThicknessSpreadNm = spreadNm;
    f.tint = body;
    f.roughnessDeg = roughnessDeg;
    f.weight = weight;
    return f;
}

SynthParams aligned(double fraction, double kappa, double tiltMean, double tiltSigma, double azimuthDeg,
                    double sizeUm) {
    SynthParams p;
    p.alignedFraction = fraction;
    p.alignmentConcentration = kappa;
    p.alignedTiltMeanDeg = tiltMean;
    p.alignedTiltSigmaDeg = tiltSigma;
    p.alignmentAzimuthDeg = azimuthDeg;
    p.flakeSizeUm = sizeUm;
    p.symmetry = AlignmentSymmetry::OneSided;
    return p;
}

struct PresetEntry {
    SynthPresetInfo info;
    SynthParams params;
};

std::vector<PresetEntry> makePresets() {
    std::vector<PresetEntry> v;
    {  // coating1 analogue: strongly aligned fine silver.
        SynthParams p = aligned(0.85, 8.0, 20.0, 6.0, 0.0, 20.0);
        p.flakes = {metallic({0.97, 0.97, 0.98}, 2.0)};
        p.coverage = 0.5;
        v.push_back(
            {{"aligned-silver", "strongly aligned silver aluminium flakes, 20 um, tilt 20 deg towards 0 deg", true},
             p});
    }
    {  // coating2 analogue: weaker alignment, gold tint, larger tilt, larger flakes.
        SynthParams p = aligned(0.7, 4.5, 21.0, 7.0, 90.0, 28.0);
        p.flakes = {metallic({1.0, 0.80, 0.45}, 2.5)};
        p.coverage = 0.5;
        p.cloudiness = 0.15;
        v.push_back(
            {{"aligned-gold", "moderately aligned gold-tinted metallic, 28 um, tilt 21 deg towards 90 deg", true}, p});
    }
    {  // coating3 analogue: coarse sparkling bronze, small tilt.
        SynthParams p = aligned(0.7, 4.0, 16.0, 7.0, 45.0, 40.0);
        p.flakes = {metallic({0.95, 0.62, 0.42}, 1.5)};
        p.coverage = 0.45;
        p.flowLines = 0.15;
        p.flowPeriodMm = 1.2;
        p.flowAzimuthDeg = 45.0;
        v.push_back(
            {{"aligned-bronze-coarse", "coarse sparkling bronze metallic, 40 um, tilt 16 deg towards 45 deg", true},
             p});
    }
    {  // coating4 analogue: aligned interference pigment mixed with silver, colour shifting.
        SynthParams p = aligned(0.75, 5.0, 19.0, 6.0, 135.0, 16.0);
        p.flakes = {film(FlakeKind::Interference, 200.0, 6.0, {0, 0, 0}, 2.0, 0.6),
                    metallic({0.9, 0.9, 0.95}, 2.0, 0.4)};
        p.coverage = 0.5;
        v.push_back(
            {{"aligned-violet-interference",
              "aligned violet-to-orange interference flakes with silver, 16 um, tilt 19 deg towards 135 deg", true},
             p});
    }
    {
        SynthParams p;
        p.flakes = {metallic({0.97, 0.97, 0.98}, 2.0)};
        p.flakeSizeUm = 12.0;
        p.coverage = 0.45;  // the placement slows down sharply towards jamming with many small flakes
        p.tiltSigmaDeg = 10.0;
        v.push_back({{"silver-fine", "isotropic fine silver metallic, 12 um flakes, fine sparkle", false}, p});
    }
    {
        SynthParams p;
        p.flakes = {metallic({0.97, 0.97, 0.98}, 1.5)};
        p.flakeSizeUm = 35.0;
        p.coverage = 0.45;
        p.tiltSigmaDeg = 12.0;
        v.push_back({{"silver-coarse", "isotropic coarse sparkling metallic, 35 um flakes", false}, p});
    }
    {
        SynthParams p;
        p.flakes = {film(FlakeKind::Interference, 260.0, 6.0, {0, 0, 0}, 1.5)};
        p.flakeSizeUm = 16.0;
        p.coverage = 0.5;
        p.tiltSigmaDeg = 10.0;
        v.push_back({{"interference-gonio",
                      "isotropic green-to-cyan interference pigment (TiO2 on mica), goniochromatic", false},
                     p});
    }
    {
        SynthParams p;
        p.flakes = {film(FlakeKind::Pearl, 60.0, 5.0, {0.6, 0.08, 0.05}, 1.8)};
        p.flakeSizeUm = 18.0;
        p.coverage = 0.5;
        p.tiltSigmaDeg = 10.0;
        p.baseColor = {0.03, 0.01, 0.01};
        v.push_back({{"pearl-red", "isotropic red pearl (coloured mica) with a soft white sheen", false}, p});
    }
    {
        SynthParams p;
        p.flakes = {metallic({0.97, 0.97, 0.98}, 2.5)};
        p.flakeSizeUm = 14.0;
        // Well below the jamming limit of the placement (≈ 0.55), so that the density field
        // really moves flakes around.
        p.coverage = 0.35;
        p.tiltSigmaDeg = 11.0;
        p.cloudiness = 0.5;
        p.cloudScaleMm = 2.5;
        p.flowLines = 0.3;
        p.flowPeriodMm = 1.5;
        p.flowAzimuthDeg = 30.0;
        v.push_back(
            {{"silver-cloudy", "isotropic silver with clouds and applicator flow lines (low frequencies)", false}, p});
    }
    for (PresetEntry& e : v) e.info.topReflection = e.params.topReflection;
    return v;
}

const std::vector<PresetEntry>& presetTable() {
    static const std::vector<PresetEntry> t = makePresets();
    return t;
}

}  // namespace

const std::vector<SynthPresetInfo>& synthPresets() {
    static const std::vector<SynthPresetInfo> infos = [] {
        std::vector<SynthPresetInfo> v;
        for (const auto& e : presetTable()) v.push_back(e.info);
        return v;
    }();
    return infos;
}

SynthParams synthPreset(const std::string& name) {
    std::string names;
    for (const auto& e : presetTable()) {
        if (e.info.name == name) return e.params;
        names += (names.empty() ? "" : ", ") + e.info.name;
    }
    throw ValueError("unknown synthetic coating preset '" + name + "'; valid presets: " + names);
}

}  // namespace anicoat
