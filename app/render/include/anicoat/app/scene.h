// Scene helpers shared by `anicoat render`, `anicoat figure` and the viewer: named meshes
// (sphere, car, any glTF), default camera and light that frame a mesh, and the display
// transform (exposure and sRGB, applied to PNG output only; EXR stays linear).
#pragma once

#include <filesystem>
#include <string>

#include "anicoat/core/dataset/image.h"
#include "anicoat/core/geometry/mesh.h"
#include "anicoat/core/shading/shading.h"

namespace anicoat {

enum class MeshKind { Sphere, Car, File, Panel };

struct SceneMesh {
    Mesh mesh;
    MeshKind kind = MeshKind::Sphere;
};

// "sphere" (radius 1 at the origin), "car" (models/car.gltf: standing on the ground plane
// y = 0, front at +x), "panel" (makeSpeedShape, lowest point on y = 0) or a .gltf/.glb path.
// Throws IoError / FormatError naming the file.
SceneMesh loadSceneMesh(const std::string& spec);

// models/<name>: $ANICOAT_MODEL_DIR, models/ next to the executable, the source tree's models/.
// Throws IoError listing the places searched.
std::filesystem::path findModel(const std::string& name);

// Settings that frame the mesh: camera on a fixed direction per kind at the distance where the
// mesh fills the frame of that aspect (fitCamera; the sphere: its bounding sphere), light above right of the camera with intensity r² (irradiance ≈ 1 at the
// centre), the anisotropy axis (sphere: uv tangent; car: across its length, Filip & Kolafová
// 2018) and the physical scale (sphere 1 cm per unit, so that a 2 cm sphere shows its sparkle; car and files 1 m per unit).
ShadingSettings defaultSettings(const SceneMesh& mesh, double aspect = 1.0);

// The camera looking at the mesh's centre (of its bounds) from `direction` (any length), at
// the distance where its vertices fill 92 % of the field of view
// (vertical fovYDeg, horizontal from `aspect` = width / height), whichever is tighter.
Camera fitCamera(const Mesh& mesh, const glm::dvec3& direction, double fovYDeg, double aspect = 1.0);

// Exposure (EV, ×2^EV) that maps the 99.5th percentile of non-zero luminance to 0.8.
double autoExposureEv(const Image& linear);
// The same over the pixels where `mask` is non-zero (all pixels when none is).
double autoExposureEv(const Image& linear, const std::vector<unsigned char>& mask);

// Linear HDR → display values in [0, 1]: ×2^EV, the tone curve (clip: clamp), sRGB transfer
// (IEC 61966-2-1).
Image toDisplay(const Image& linear, double exposureEv, ToneCurve curve = ToneCurve::Clip);

// The ground plane under a mesh (its lowest point, its bounding box as the occluder), enabled.
GroundPlane groundUnder(const Mesh& mesh);

// K × K supersampling: the box average of each K × K block (width and height divisible by K).
Image downsampleBox(const Image& image, int factor);

}  // namespace anicoat
