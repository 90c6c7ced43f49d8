// What a render is of, shared by the GL renderer and the CPU reference: camera, point light,
// anisotropy axis, clear coat, ground, background, tone curve and the environment's lights
// (ShadingSettings).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "anicoat/core/shading/environment.h"

namespace anicoat {

struct Camera {
    glm::dvec3 eye{0.0, 0.6, 4.2};
    glm::dvec3 target{0.0, 0.0, 0.0};
    glm::dvec3 up{0.0, 1.0, 0.0};
    double fovYDeg = 30.0;  // vertical field of view
    void validate() const;
};

// A point light: radiance = BRDF · cosθi · intensity / r², r in scene units.
struct PointLight {
    glm::dvec3 position{2.5, 3.0, 4.0};
    double intensity = 30.0;
    void validate() const;
};

struct AlignmentField;  // alignment_field.h

enum class AnisotropyAxis {
    UvTangent,       // the mesh's tangent (∂P/∂u)
    WorldDirection,  // a world direction projected onto the tangent plane
};

// A dielectric top interface over the coating (clear coat): it reflects the prefiltered
// environment with exact Fresnel (fresnelDielectric) and the coating beneath receives what it
// transmits, (1 − F(cosθi)) (1 − F(cosθo)) per light. Off for data whose images already contain
// the top-surface reflection (measured coatings: Coating::includesTopReflection).
struct ClearCoat {
    bool enabled = false;
    double ior = 1.5;
    double roughness = 0.03;  // GGX α of the reflection lobe: picks the prefiltered level
    void validate() const;
};

// What fills the pixels no surface covers.
enum class BackgroundMode {
    Colour,       // ShadingSettings::background
    Environment,  // the environment map seen through the pixel
    Blurred,      // the environment at a coarse prefiltered level (kBlurredBackgroundLevel)
};
inline constexpr double kBlurredBackgroundLevel = 5.0;
const char* backgroundModeName(BackgroundMode mode);          // colour, env, blur
BackgroundMode parseBackgroundMode(const std::string& name);  // throws ValueError listing the names
// The cast shadow's penumbra: that of an area light of angular radius 1 / 3 (about 18°, a
// studio softbox seen from the ground).
inline constexpr double kGroundShadowSoftness = 3.0;

// The display tone curve after exposure (PNG output and the viewer; EXR stays linear): clip
// (clamp to [0, 1]), ACES (Narkowicz 2015's fit of the ACES RRT + ODT), AgX (Sobotka's AgX base
// in Wrensch's polynomial fit, 2023). Each maps linear scene values to linear display values
// in [0, 1]; the sRGB transfer follows.
enum class ToneCurve { Clip, Aces, Agx };
const char* toneCurveName(ToneCurve curve);
ToneCurve parseToneCurve(const std::string& name);  // throws ValueError listing the names
// One channel triple through the curve.
glm::dvec3 applyToneCurve(ToneCurve curve, const glm::dvec3& linear);

// A ground plane under the object (y = its lowest point) with a soft contact shadow: the
// ambient occlusion of the object's bounding ellipsoid (the analytic occlusion of a sphere,
// Quilez 2014, in the ellipsoid's normalized frame) and each light's cast shadow of the same
// ellipsoid (cpu_render.h ellipsoidShadow); radiance = albedo/π · Σ lights' cosine irradiance ·
// shadow · (1 − occlusion)², fading into the background beyond `radius` × the object size.
struct GroundPlane {
    bool enabled = false;
    double albedo = 0.15;
    double height = 0.0;                      // y of the plane
    glm::dvec3 centre{0.0}, halfExtent{1.0};  // the object's bounding box (the occluder)
    double fadeRadius = 4.0;                  // in bounding radii
    void validate() const;
};

struct ShadingSettings {
    Camera camera;
    PointLight light;
    double alignmentDeg = 0.0;  // rotation of the anisotropy tangent about the normal
    AnisotropyAxis axis = AnisotropyAxis::UvTangent;
    glm::dvec3 axisDirection{0.0, 0.0, 1.0};  // for WorldDirection
    double metresPerUnit = 0.01;              // physical size of one scene unit
    glm::dvec3 background{0.0, 0.0, 0.0};     // linear RGB where no surface is hit
    // Environment lighting (environment.h): the directional lights it was cut into, shaded
    // like the point light and added to it; the map itself for the coat and the background.
    std::vector<DirectionalLight> lights;
    // The environment's low-frequency rest that `lights` miss (environmentRemainder), shaded as
    // its SH irradiance × the coating's directional albedo at the view angle (tableAlbedo).
    ShCoefficients lightRemainder{};
    std::shared_ptr<const EnvironmentMap> environment;
    double environmentRotationDeg = 0.0;  // about +y, as the lights were made
    double environmentIntensity = 1.0;
    ClearCoat coat;
    BackgroundMode backgroundMode = BackgroundMode::Colour;
    GroundPlane ground;
    // An alignment field (alignment_field.h) replaces axis / axisDirection when set; alignmentDeg
    // is added to its rotation. Shared and immutable, so copies of the settings stay cheap.
    std::shared_ptr<const AlignmentField> field;
    // Stochastic tiling and footprint variance (tile_sampling.h); false: the plain repeated
    // tile and its mip chain (the tile mean at a distance).
    bool footprintStatistics = true;
    void validate() const;
};

}  // namespace anicoat
