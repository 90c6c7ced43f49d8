// Synthetic effect coatings: a physically based flake simulator (docs/synthetic-coatings.md).
// A clear binder over a black base holds effect-pigment flakes; each pixel of a tile sees its own
// random flakes, so the tile sparkles like a real coating under a microscope-resolution camera.
// It produces the full reference data and the two capture slices of Filip et al. 2021, Sec. 4.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json_fwd.hpp>

#include "anicoat/core/dataset/coating.h"
#include "anicoat/core/framework/characteristic.h"
#include "anicoat/core/geometry/grid.h"
#include "anicoat/core/geometry/halfdiff.h"
#include "anicoat/core/dataset/image.h"

namespace anicoat {

// Reflectance class of a flake (Maile et al. 2005 and Pfaff 2008 group effect pigments so).
enum class FlakeKind {
    Metallic,      // aluminium flake: conductor Fresnel, optionally tinted
    Interference,  // TiO2-coated mica: thin-film reflectance, colour changes with angle
    Pearl,         // thinly coated mica: weak white/coloured thin-film gloss plus body colour
};

// How the tilt azimuths of the aligned flakes are distributed around the alignment azimuth.
enum class AlignmentSymmetry {
    OneSided,  // flakes lean towards φ0 only: highlight at φ0, none at φ0 + 180° (paper Fig. 10)
    TwoSided,  // axial: flakes lean towards φ0 or φ0 + 180° with equal probability
};

struct FlakeClass {
    FlakeKind kind = FlakeKind::Metallic;
    double weight = 1.0;                 // share of the flakes (by number) in this class
    glm::dvec3 tint{1.0, 1.0, 1.0};      // Metallic: multiplies the aluminium reflectance;
                                         // Pearl: body colour (diffuse albedo of the flake)
    double filmIndex = 2.6;              // Interference/Pearl: refractive index of the TiO2 layer
    double filmThicknessNm = 0.0;        // Interference/Pearl: mean thickness of that layer
    double filmThicknessSpreadNm = 0.0;  // standard deviation of the thickness between flakes
    double roughnessDeg = 2.0;           // width σ of the flake's micro-roughness lobe
};

struct SynthParams {
    // Binder and top interface.
    double binderIndex = 1.5;  // refractive index of the clear binder
    // The binder surface, seen pixel by pixel: each pixel's patch of surface has its own mean
    // normal (surface texture on the scale of the pixel: binder telegraphing the flakes beneath,
    // short-wave waviness) and, within the pixel, a GGX micro-roughness (haze).
    double glossRoughness = 0.03;                // GGX α within a pixel (Walter et al. 2007)
    double surfaceSlopeDeg = 2.5;                // Rayleigh σ of the tilt of a pixel's mean surface normal
    glm::dvec3 binderAbsorption{0.0, 0.0, 0.0};  // optical depth of the binder layer per channel
    glm::dvec3 baseColor{0.02, 0.02, 0.02};      // diffuse albedo of the black base under the binder
    // Which form the images take (the manifest's "top_surface_reflection"). true: as measured,
    // the top interface's GGX reflection plus the layer beneath times the interface's Fresnel
    // transmission T(θi) T(θo). false, the coat-free form: the layer beneath alone, without the
    // top reflection and without T(θi) T(θo); the renderer's clear coat (shading.h ClearCoat)
    // supplies both (docs/renderer.md, "Clear coat").
    bool topReflection = true;

    // Flakes.
    std::vector<FlakeClass> flakes{FlakeClass{}};
    double coverage = 0.45;        // fraction of the area covered by flake discs (face-on), ≤ 0.6
    double flakeSizeUm = 20.0;     // median flake diameter
    double flakeSizeSpread = 0.3;  // σ of log(diameter)

    // Orientation. The isotropic population has a Rayleigh polar tilt (a 2D Gaussian of slopes)
    // and uniform azimuth; the aligned population a Gaussian signed tilt in the alignment plane.
    double tiltSigmaDeg = 10.0;           // isotropic population: Rayleigh σ of the tilt
    double alignedFraction = 0.0;         // share of aligned flakes; 0 = isotropic coating
    double alignmentAzimuthDeg = 0.0;     // φ0
    double alignmentConcentration = 4.0;  // von Mises κ of the tilt azimuth around φ0
    AlignmentSymmetry symmetry = AlignmentSymmetry::OneSided;
    double alignedTiltMeanDeg = 18.0;  // mean signed tilt towards φ0
    double alignedTiltSigmaDeg = 7.0;  // its standard deviation

    // Low-frequency non-uniformity.
    double cloudiness = 0.0;      // relative amplitude of smooth flake-density variation, [0, 1)
    double cloudScaleMm = 2.0;    // typical size of the clouds
    double flowLines = 0.0;       // amplitude of applicator flow lines (density and azimuth), [0, 1)
    double flowPeriodMm = 1.0;    // spacing of the flow lines
    double flowAzimuthDeg = 0.0;  // direction the lines run along

    // Throws ValueError naming the field when a value is outside its range.
    void validate() const;
    // Degrees in JSON, as everywhere at the edges. fromJson rejects unknown keys (ValueError);
    // missing keys keep their defaults.
    nlohmann::json toJson() const;
    static SynthParams fromJson(const nlohmann::json& j);
};

struct SynthPresetInfo {
    std::string name;
    std::string description;
    bool aligned = false;
    bool topReflection = true;  // SynthParams::topReflection of the preset's parameters
};

// Built-in coatings: magnetically aligned analogues of the paper's coating1–4 and isotropic ones.
const std::vector<SynthPresetInfo>& synthPresets();
// Throws ValueError listing the valid names when `name` is unknown.
SynthParams synthPreset(const std::string& name);

// One tile of simulated coating; deterministic for (params, size, pitch, seed). The tile is
// periodic: flakes that cross an edge continue on the opposite side, so tiles repeat seamlessly.
// The flakes are built once in the constructor; the const methods are thread-safe.
// The model's native pitch is 42 µm (the paper's camera; the binder surface tilts per 42 µm
// patch); a coarser pixel is the box average of the ⌈pitch / 42 µm⌉² sub-pixels inside it, so
// that it integrates over the flakes and surface patches it covers.
class FlakeCoatingModel {
public:
    static constexpr double kNativePitchUm = 42.0;
    static constexpr double kMaxPitchUm = 10000.0;
    static constexpr double kMaxSubPixels = 16777216.0;  // 4096², the memory of a 4096² tile at 42 µm

    FlakeCoatingModel(const SynthParams& p, int widthPx, int heightPx, double pixelPitchUm, std::uint64_t seed);

    int width() const { return m_width; }
    int height() const { return m_height; }
    double pixelPitchUm() const { return m_pixelPitchUm; }
    int subPixels() const { return m_sub; }  // sub-pixels per pixel and axis (1 up to 42 µm)
    const SynthParams& params() const { return m_params; }
    // Number of flakes visible in the tile.
    std::size_t flakeCount() const { return m_flakeCount; }

    // BRDF (1/sr, no cosine), linear Rec.709 RGB, of pixel (x, y) for local unit directions
    // (z = normal, x = the φ = 0 axis of the capture; both point away from the surface).
    // Zero when either direction is below the surface.
    glm::dvec3 evalPixel(int x, int y, const glm::dvec3& wi, const glm::dvec3& wo) const;
    Image renderImage(const glm::dvec3& wi, const glm::dvec3& wo) const;  // whole tile, RGB
    Image renderImage(const HalfDiff& hd) const;                          // via fromHalfDiff
    // Spatial mean RGB of renderImage without materializing it.
    glm::dvec3 meanRgb(const glm::dvec3& wi, const glm::dvec3& wo) const;

    struct Prepared;  // direction-dependent terms shared by all pixels (synth.cpp)

private:
    glm::dvec3 evalPrepared(std::size_t pixel, const Prepared& prep) const;
    glm::dvec3 evalSubPixel(std::size_t subPixel, const Prepared& prep) const;

    SynthParams m_params;
    int m_width = 0;
    int m_height = 0;
    double m_pixelPitchUm = 0.0;
    int m_sub = 1;
    std::size_t m_flakeCount = 0;

    // Per sub-pixel (pixel when m_sub is 1) the visible flakes, contiguous: flakes m_pixelStart[p] .. m_pixelStart[p+1]-1.
    std::vector<std::uint32_t> m_pixelStart;
    std::vector<float> m_normal;             // 3 per flake entry, unit, z > 0
    std::vector<float> m_weight;             // area fraction of the pixel / cos(tilt)
    std::vector<float> m_kappa;              // lobe concentration 1/σ²
    std::vector<float> m_lobeNorm;           // normalisation of the spherical Gaussian lobe
    std::vector<float> m_cosCut;             // lobe cut-off: h·m below this contributes < 1e-4 of the peak
    std::vector<std::uint16_t> m_table;      // reflectance table row of the flake (class, thickness bin)
    std::vector<float> m_uncovered;          // per pixel: fraction not covered by flakes
    std::vector<glm::vec3> m_body;           // per pixel: Σ area × body albedo of pearl flakes
    std::vector<glm::vec3> m_surfaceNormal;  // per pixel: mean normal of the binder surface

    // Reflectance tables: row r, column c holds the RGB reflectance at cos θ = c / (kCos − 1).
    std::vector<glm::vec3> m_reflectance;
    std::size_t m_tableRows = 0;
};

struct SynthOptions {
    int sizePx = 150;
    double pixelPitchUm = 42.0;
    std::uint64_t seed = 1;
    bool full = false;
    AngularGrid grid = AngularGrid::paperDefault();
    // How φ* is chosen from the anisotropic slice (characteristic.h); LogMean is the paper's rule.
    AzimuthRule azimuthRule = kDefaultAzimuthRule;

    void validate() const;  // ValueError naming the option
};

// Anisotropic slice (luminance of the mean image at θd = 0, every θh × φh), characteristic
// slice at φ* = characteristicAzimuthIndex(grid, anisotropic, azimuthRule), and the
// full θh×θd×φh set when options.full. provenance records name/params/seed.
Coating synthesizeCoating(const SynthParams& p, const std::string& name, const SynthOptions& o);

}  // namespace anicoat
