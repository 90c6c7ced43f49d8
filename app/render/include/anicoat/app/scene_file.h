// A scene as one versioned JSON file, written by anicoat-view ("Save scene", `save-scene`) and
// rendered by `anicoat render --scene FILE` at any size, so that the picture in the viewer and the
// one from the command line are the same render. One JSON section per concern (coating, mesh,
// camera, lights, mode, alignment with its field, exposure and tone curve, background, environment
// with coat and ground, image); a new concern adds a section.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "anicoat/app/gl_context.h"
#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/dataset/image.h"
#include "anicoat/core/shading/shading.h"

namespace anicoat {

constexpr int kSceneFileVersion = 1;

struct SceneFile {
    std::filesystem::path coating;  // the coating folder
    std::string mesh = "sphere";    // sphere, car or a .gltf/.glb path
    RenderMode mode = RenderMode::Shift;
    // Where the shift mode's anisotropic slice comes from: the coating's own, or `model`.
    bool anisotropyFromModel = false;
    std::optional<AnisoModelParams> model;  // the parametric mode's params (required by it)
    ShadingSettings settings;               // camera, light, alignment and axis, scale, background
    double exposureEv = 0.0;                // display exposure of PNG output
    std::string tone = "srgb";              // tone curve after exposure: clip, aces, agx ("srgb" = clip)
    int width = 512, height = 512;          // the size it was saved at: render's default size
    int supersample = 1;                    // image.supersample: 2 = the viewer's anti-aliasing (2 × 2 samples)

    // ValueError naming the field.
    void validate() const;
};

// Paths are written as given (absolute when the viewer saves) and read relative to `baseDir`
// when relative. sceneFromJson throws FormatError naming `fileName` and the field.
nlohmann::json sceneToJson(const SceneFile& scene);
SceneFile sceneFromJson(const nlohmann::json& j, const std::filesystem::path& baseDir, const std::string& fileName);

SceneFile loadSceneFile(const std::filesystem::path& path);                     // IoError / FormatError
void saveSceneFile(const std::filesystem::path& path, const SceneFile& scene);  // atomic; IoError
// The scene's tone curve (ValueError naming the accepted words).
ToneCurve sceneToneCurve(const SceneFile& scene);

// Loads the scene's coating and mesh and renders it at width × height through a CoatingRenderer
// in the context current now: linear RGB, rows top to bottom. Throws Error naming what failed.
Image renderSceneFile(const SceneFile& scene, int width, int height, GlGetProcAddress getProcAddress);

}  // namespace anicoat
