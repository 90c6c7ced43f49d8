#include "anicoat/app/scene_file.h"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "anicoat/app/coating_renderer.h"
#include "anicoat/app/scene.h"
#include "anicoat/core/shading/alignment_field.h"
#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/atomic_file.h"
#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/shading/environment.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/util/json_limits.h"

namespace anicoat {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json vec(const glm::dvec3& v) { return json::array({v.x, v.y, v.z}); }

// Reads a field of the scene, FormatError naming the file and the JSON path when it is missing or
// of the wrong type.
class Reader {
public:
    Reader(const json& root, std::string fileName) : m_root(root), m_file(std::move(fileName)) {}

    [[noreturn]] void fail(const std::string& field, const std::string& what) const {
        throw FormatError(m_file + ": " + field + ": " + what);
    }
    const json& section(const char* name) const {
        if (!m_root.contains(name) || !m_root[name].is_object()) fail(name, "missing or not an object");
        return m_root[name];
    }
    double number(const json& obj, const std::string& field, const char* key) const {
        if (!obj.contains(key) || !obj[key].is_number()) fail(field + "." + key, "missing or not a number");
        const double v = obj[key].get<double>();
        if (!std::isfinite(v)) fail(field + "." + key, "not finite");
        return v;
    }
    std::string text(const json& obj, const std::string& field, const char* key) const {
        if (!obj.contains(key) || !obj[key].is_string()) fail(field + "." + key, "missing or not a string");
        return obj[key].get<std::string>();
    }
    glm::dvec3 vec3(const json& obj, const std::string& field, const char* key) const {
        if (!obj.contains(key) || !obj[key].is_array() || obj[key].size() != 3)
            fail(field + "." + key, "missing or not an array of 3 numbers");
        glm::dvec3 v;
        for (int i = 0; i < 3; ++i) {
            if (!obj[key][i].is_number()) fail(field + "." + key, "not an array of 3 numbers");
            v[i] = obj[key][i].get<double>();
        }
        return v;
    }

private:
    const json& m_root;
    std::string m_file;
};

}  // namespace

void SceneFile::validate() const {
    if (coating.empty()) throw ValueError("scene: coating.dir is empty");
    if (mesh.empty()) throw ValueError("scene: mesh.name is empty");
    if (renderModeSpec(mode).needs.model && !model)
        throw ValueError(std::string("scene: mode ") + renderModeName(mode) + " needs mode.model params");
    if (anisotropyFromModel && !model) throw ValueError("scene: mode.anisotropy model needs mode.model params");
    if (model) model->validate();
    if (tone != "srgb") (void)sceneToneCurve(*this);  // ValueError naming the accepted words
    if (!std::isfinite(exposureEv)) throw ValueError("scene: exposure.ev must be finite");
    if (width < 1 || height < 1 || width > 16384 || height > 16384)
        throw ValueError("scene: image size must be within 1x1 .. 16384x16384");
    if (supersample != 1 && supersample != 2) throw ValueError("scene: image.supersample must be 1 or 2");
    settings.validate();
}

json sceneToJson(const SceneFile& s) {
    s.validate();
    json j;
    j["version"] = kSceneFileVersion;
    j["coating"] = {{"dir", s.coating.string()}};
    j["mesh"] = {{"name", s.mesh}};
    const Camera& c = s.settings.camera;
    j["camera"] = {{"eye", vec(c.eye)}, {"target", vec(c.target)}, {"up", vec(c.up)}, {"fovYDeg", c.fovYDeg}};
    j["lights"] = json::array(
        {{{"type", "point"}, {"position", vec(s.settings.light.position)}, {"intensity", s.settings.light.intensity}}});
    json mode = {{"name", renderModeName(s.mode)}, {"anisotropy", s.anisotropyFromModel ? "model" : "own"}};
    if (s.model) mode["model"] = paramsToJson(*s.model);
    j["mode"] = mode;
    json align = {{"deg", s.settings.alignmentDeg}, {"metresPerUnit", s.settings.metresPerUnit}};
    if (s.settings.axis == AnisotropyAxis::UvTangent) align["axis"] = "uv";
    else align["axis"] = vec(s.settings.axisDirection);
    if (s.settings.field) align["field"] = json::parse(alignmentFieldToJson(*s.settings.field));
    j["alignment"] = align;
    j["exposure"] = {{"ev", s.exposureEv}, {"tone", s.tone}};
    if (const auto& env = s.settings.environment) {
        // The lights are stored as the count they were cut into: median cut is deterministic, so
        // the same map, count, rotation and intensity give the same lights (environment.h).
        const GroundPlane& g = s.settings.ground;
        const ClearCoat& coat = s.settings.coat;
        j["environment"] = {{"name", env->name},
                            {"rotationDeg", s.settings.environmentRotationDeg},
                            {"intensity", s.settings.environmentIntensity},
                            {"lights", s.settings.lights.size()},
                            {"background", backgroundModeName(s.settings.backgroundMode)},
                            {"coat", {{"on", coat.enabled}, {"ior", coat.ior}, {"roughness", coat.roughness}}},
                            {"ground",
                             {{"on", g.enabled},
                              {"albedo", g.albedo},
                              {"height", g.height},
                              {"centre", vec(g.centre)},
                              {"halfExtent", vec(g.halfExtent)},
                              {"fadeRadius", g.fadeRadius}}}};
    }
    j["background"] = {{"rgb", vec(s.settings.background)}};
    j["image"] = {{"width", s.width}, {"height", s.height}, {"supersample", s.supersample}};
    return j;
}

SceneFile sceneFromJson(const json& j, const fs::path& baseDir, const std::string& fileName) {
    if (!j.is_object()) throw FormatError(fileName + ": not a JSON object");
    const Reader r(j, fileName);
    if (!j.contains("version") || !j["version"].is_number_integer() || j["version"].get<int>() != kSceneFileVersion)
        r.fail("version", "must be " + std::to_string(kSceneFileVersion));
    SceneFile s;
    const fs::path dir = r.text(r.section("coating"), "coating", "dir");
    s.coating = dir.is_absolute() ? dir : baseDir / dir;
    s.mesh = r.text(r.section("mesh"), "mesh", "name");
    if (s.mesh != "sphere" && s.mesh != "car" && !fs::path(s.mesh).is_absolute()) s.mesh = (baseDir / s.mesh).string();

    const json& cam = r.section("camera");
    s.settings.camera = {r.vec3(cam, "camera", "eye"), r.vec3(cam, "camera", "target"), r.vec3(cam, "camera", "up"),
                         r.number(cam, "camera", "fovYDeg")};
    if (!j.contains("lights") || !j["lights"].is_array() || j["lights"].size() != 1)
        r.fail("lights", "must be an array of one point light");
    const json& light = j["lights"][0];
    if (!light.is_object() || !light.contains("type") || light["type"] != "point")
        r.fail("lights[0].type", "must be \"point\"");
    s.settings.light = {r.vec3(light, "lights[0]", "position"), r.number(light, "lights[0]", "intensity")};

    const json& mode = r.section("mode");
    try {
        s.mode = parseRenderMode(r.text(mode, "mode", "name"));
    } catch (const ValueError& e) {
        r.fail("mode.name", e.what());
    }
    const std::string aniso = mode.contains("anisotropy") ? r.text(mode, "mode", "anisotropy") : "own";
    if (aniso != "own" && aniso != "model") r.fail("mode.anisotropy", "must be own or model, not '" + aniso + "'");
    s.anisotropyFromModel = aniso == "model";
    if (mode.contains("model")) {
        try {
            s.model = paramsFromJson(mode["model"]);
        } catch (const FormatError& e) {
            r.fail("mode.model", e.what());
        }
    }

    const json& align = r.section("alignment");
    s.settings.alignmentDeg = r.number(align, "alignment", "deg");
    s.settings.metresPerUnit = r.number(align, "alignment", "metresPerUnit");
    if (align.contains("axis") && align["axis"].is_string()) {
        if (align["axis"] != "uv") r.fail("alignment.axis", "must be \"uv\" or [x, y, z]");
        s.settings.axis = AnisotropyAxis::UvTangent;
    } else {
        s.settings.axis = AnisotropyAxis::WorldDirection;
        s.settings.axisDirection = r.vec3(align, "alignment", "axis");
    }
    const json& exposure = r.section("exposure");
    s.exposureEv = r.number(exposure, "exposure", "ev");
    s.tone = exposure.contains("tone") ? r.text(exposure, "exposure", "tone") : "srgb";
    if (j.contains("background")) s.settings.background = r.vec3(r.section("background"), "background", "rgb");
    if (align.contains("field")) {
        if (!align["field"].is_object()) r.fail("alignment.field", "must be an alignment.json object");
        s.settings.field = std::make_shared<AlignmentField>(
            alignmentFieldFromJsonText(align["field"].dump(), baseDir, fileName + ": alignment.field"));
    }
    if (j.contains("environment")) {
        const json& e = r.section("environment");
        const std::string name = r.text(e, "environment", "name");
        s.settings.environment = loadEnvironment(name);
        s.settings.environmentRotationDeg = r.number(e, "environment", "rotationDeg");
        s.settings.environmentIntensity = r.number(e, "environment", "intensity");
        const double n = r.number(e, "environment", "lights");
        if (!(n >= 0 && n <= 4096) || n != std::floor(n)) r.fail("environment.lights", "must be an integer in 0..4096");
        if (n > 0) {
            s.settings.lights =
                environmentLights(*s.settings.environment, static_cast<int>(n),
                                  degToRad(s.settings.environmentRotationDeg), s.settings.environmentIntensity);
            s.settings.lightRemainder =
                environmentRemainder(*s.settings.environment, s.settings.lights,
                                     degToRad(s.settings.environmentRotationDeg), s.settings.environmentIntensity);
        }
        const std::string bg = r.text(e, "environment", "background");
        try {
            s.settings.backgroundMode = parseBackgroundMode(bg);
        } catch (const ValueError&) {
            r.fail("environment.background", "must be colour, env or blur, not '" + bg + "'");
        }
        if (!e.contains("coat") || !e["coat"].is_object()) r.fail("environment.coat", "missing or not an object");
        const json& coat = e["coat"];
        if (!coat.contains("on") || !coat["on"].is_boolean()) r.fail("environment.coat.on", "must be true or false");
        s.settings.coat = {coat["on"].get<bool>(), r.number(coat, "environment.coat", "ior"),
                           r.number(coat, "environment.coat", "roughness")};
        if (!e.contains("ground") || !e["ground"].is_object()) r.fail("environment.ground", "missing or not an object");
        const json& g = e["ground"];
        if (!g.contains("on") || !g["on"].is_boolean()) r.fail("environment.ground.on", "must be true or false");
        GroundPlane& gp = s.settings.ground;
        gp.enabled = g["on"].get<bool>();
        gp.albedo = r.number(g, "environment.ground", "albedo");
        gp.height = r.number(g, "environment.ground", "height");
        gp.centre = r.vec3(g, "environment.ground", "centre");
        gp.halfExtent = r.vec3(g, "environment.ground", "halfExtent");
        gp.fadeRadius = r.number(g, "environment.ground", "fadeRadius");
    }
    if (j.contains("image")) {
        const json& img = r.section("image");
        s.width = static_cast<int>(r.number(img, "image", "width"));
        s.height = static_cast<int>(r.number(img, "image", "height"));
        if (img.contains("supersample")) s.supersample = static_cast<int>(r.number(img, "image", "supersample"));
    }
    try {
        s.validate();
    } catch (const ValueError& e) {
        throw FormatError(fileName + ": " + e.what());
    }
    return s;
}

SceneFile loadSceneFile(const fs::path& path) {
    // Depth- and size-limited (json_limits.h): IoError / FormatError naming the file.
    const json j = readJsonFile(path);
    const fs::path base = fs::absolute(path).parent_path();
    return sceneFromJson(j, base, path.string());
}

void saveSceneFile(const fs::path& path, const SceneFile& scene) {
    writeFileAtomic(path, sceneToJson(scene).dump(2) + "\n");  // validates first
}

ToneCurve sceneToneCurve(const SceneFile& scene) {
    // "srgb": the plain exposure + sRGB of version-1 files written before the tone curves.
    if (scene.tone == "srgb") return ToneCurve::Clip;
    try {
        return parseToneCurve(scene.tone);
    } catch (const ValueError&) {
        throw ValueError("scene: exposure.tone '" + scene.tone + "' is not one of srgb, clip, aces, agx");
    }
}

Image renderSceneFile(const SceneFile& scene, int width, int height, GlGetProcAddress getProcAddress) {
    scene.validate();
    LoadOptions lo;
    const RenderModeSpec& spec = renderModeSpec(scene.mode);
    lo.loadFull = spec.needs.full;
    const Coating coating = loadCoating(scene.coating, lo);
    const SceneMesh mesh = loadSceneMesh(scene.mesh);
    RendererOptions ro;
    ro.uploadFullSet = lo.loadFull;
    CoatingRenderer renderer(getProcAddress, ro);
    renderer.setCoating(coating);
    renderer.setMesh(mesh.mesh);
    renderer.setSettings(scene.settings);
    const AnisoModelParams* params = scene.model ? &*scene.model : nullptr;
    if (scene.anisotropyFromModel && spec.needs.anisotropic) {
        // The model as the shift mode's anisotropy is the parametric mode's table (Sec. 7); no
        // other mode's table takes the model in place of the coating's slice yet.
        if (scene.mode != RenderMode::Shift)
            throw ValueError("scene: mode " + std::string(spec.name) +
                             " with the model's anisotropy is not rendered headless yet");
        renderer.setTable(RenderMode::Shift, modeTable(coating, RenderMode::Parametric, params));
    } else if (!spec.needs.tilesAlone()) {  // setCoating has set the others' tables
        renderer.setTable(scene.mode, modeTable(coating, scene.mode, params));
    }
    renderer.setMode(scene.mode);
    renderer.setSupersample(scene.supersample);
    if (!renderer.render(width, height)) throw Error("render failed: " + renderer.lastError());
    return renderer.readPixels();
}

}  // namespace anicoat
