// anicoat render / anicoat figure: headless renders through OSMesa (Mesa llvmpipe).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>
#include <CLI/CLI.hpp>

#include "anicoat/app/coating_renderer.h"
#include "anicoat/app/headless_context.h"
#include "anicoat/app/scene.h"
#include "anicoat/app/scene_file.h"
#include "anicoat/core/shading/alignment_field.h"
#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/shading/environment.h"
#include "anicoat/core/util/enum_names.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/plot/plot.h"
#include "commands.h"
#include "video_writer.h"

namespace anicoat::cli {

namespace {

struct RenderArgs {
    std::string coating, mode, params, mesh = "sphere", camera, light, size = "512x512", out = "render.png", sweep;
    std::string scene;
    bool sizeSet = false;
    std::string axis, alignmentField;
    double fps = 24.0;
    bool lossless = false;
    double alignment = 0.0;
    bool alignmentSet = false;
    double exposure = NAN;
    double scale = NAN;
    bool verbose = false;
    // The virtual environment (docs/renderer.md, "Environment").
    std::string env, background, ground, tonemap, coat = "auto";
    double envRotate = 0.0, envIntensity = 1.0;
    int samples = 64, supersample = 1;
    bool colourTrue = false;
};

std::vector<double> parseNumbers(const std::string& text, std::size_t count, const std::string& option) {
    std::vector<double> v;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        try {
            std::size_t used = 0;
            v.push_back(std::stod(item, &used));
            if (used != item.size()) throw std::invalid_argument(item);
        } catch (const std::exception&) {
            throw ValueError(option + ": '" + item + "' is not a number");
        }
        if (!std::isfinite(v.back())) throw ValueError(option + ": values must be finite");
    }
    if (v.size() != count)
        throw ValueError(option + " needs " + std::to_string(count) + " comma-separated numbers, got " +
                         std::to_string(v.size()));
    return v;
}

void parseSize(const std::string& text, int& w, int& h) {
    const auto x = text.find('x');
    try {
        if (x == std::string::npos) throw std::invalid_argument(text);
        w = std::stoi(text.substr(0, x));
        h = std::stoi(text.substr(x + 1));
    } catch (const std::exception&) {
        throw ValueError("--size must be WxH, e.g. 512x512 (got '" + text + "')");
    }
    if (w < 1 || h < 1 || w > 16384 || h > 16384) throw ValueError("--size must be between 1x1 and 16384x16384");
}

bool isExr(const std::filesystem::path& p) {
    std::string e = p.extension().string();
    for (auto& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (e == ".exr") return true;
    if (e == ".png") return false;
    throw ValueError("--out must end in .exr or .png (got " + p.string() + ")");
}

// Loaded coating, mesh, settings and a renderer ready for one mode.
struct Session {
    HeadlessContext context;
    std::unique_ptr<CoatingRenderer> renderer;
    Coating coating;
    SceneMesh mesh;
    ShadingSettings settings;
    std::optional<AnisoModelParams> params;
    bool colourTrue = false;  // shift/parametric tables with colour-true gains
};

// --background env|blur|R,G,B (linear).
void parseBackground(const std::string& text, ShadingSettings& st) {
    if (text == "env") {
        st.backgroundMode = BackgroundMode::Environment;
    } else if (text == "blur") {
        st.backgroundMode = BackgroundMode::Blurred;
    } else {
        const auto v = parseNumbers(text, 3, "--background env|blur|r,g,b");
        if (v[0] < 0.0 || v[1] < 0.0 || v[2] < 0.0) throw ValueError("--background: colour values must be >= 0");
        st.backgroundMode = BackgroundMode::Colour;
        st.background = {v[0], v[1], v[2]};
    }
}

bool parseOnOff(const std::string& text, const std::string& option) {
    if (text == "on") return true;
    if (text == "off") return false;
    throw ValueError(option + " must be on or off (got '" + text + "')");
}

// With --env: the median-cut lights replace the default point light (an explicit --light
// stays), the background is the blurred environment and the ground is on, unless told
// otherwise; the coat follows the coating's manifest (auto: on only for data without the
// top-surface reflection, with or without --env: it also gives the point light its highlight).
void applyEnvironmentArgs(const RenderArgs& a, Session& s) {
    ShadingSettings& st = s.settings;
    if (a.samples < 1 || a.samples > 4096) throw ValueError("--samples must be in 1..4096");
    if (a.supersample < 1 || a.supersample > 4) throw ValueError("--supersample must be 1..4");
    if (!std::isfinite(a.envRotate)) throw ValueError("--env-rotate must be finite");
    if (!(a.envIntensity >= 0.0) || !std::isfinite(a.envIntensity)) throw ValueError("--env-intensity must be >= 0");
    const bool hasEnv = !a.env.empty();
    if (hasEnv) {
        st.environment = loadEnvironment(a.env);
        st.environmentRotationDeg = a.envRotate;
        st.environmentIntensity = a.envIntensity;
        st.lights = environmentLights(*st.environment, a.samples, degToRad(a.envRotate), a.envIntensity);
        st.lightRemainder = environmentRemainder(*st.environment, st.lights, degToRad(a.envRotate), a.envIntensity);
        if (a.light.empty()) st.light.intensity = 0.0;
        st.backgroundMode = BackgroundMode::Blurred;
        st.ground = groundUnder(s.mesh.mesh);
    } else if (a.background == "env" || a.background == "blur") {
        throw ValueError("--background env/blur need --env");
    }
    if (!a.background.empty()) parseBackground(a.background, st);
    if (!a.ground.empty()) {
        st.ground = groundUnder(s.mesh.mesh);
        st.ground.enabled = parseOnOff(a.ground, "--ground");
    }
    if (a.coat == "auto") st.coat.enabled = !s.coating.topSurfaceReflection.value_or(true);
    else st.coat.enabled = parseOnOff(a.coat, "--coat auto|on|off");
}

ToneCurve toneCurveOf(const RenderArgs& a) {
    if (!a.tonemap.empty()) return parseToneCurve(a.tonemap);
    return a.env.empty() ? ToneCurve::Clip : ToneCurve::Aces;
}

void applySceneArgs(const RenderArgs& a, Session& s) {
    int fw = 1, fh = 1;
    parseSize(a.size, fw, fh);
    s.settings = defaultSettings(s.mesh, static_cast<double>(fw) / fh);
    if (!a.camera.empty()) {
        const auto v = parseNumbers(a.camera, 10, "--camera eye,target,up,fov");
        s.settings.camera = Camera{{v[0], v[1], v[2]}, {v[3], v[4], v[5]}, {v[6], v[7], v[8]}, v[9]};
    }
    if (!a.light.empty()) {
        const auto v = parseNumbers(a.light, 4, "--light x,y,z,intensity");
        s.settings.light = PointLight{{v[0], v[1], v[2]}, v[3]};
    }
    if (a.alignmentSet) s.settings.alignmentDeg = a.alignment;
    if (!std::isnan(a.scale)) s.settings.metresPerUnit = a.scale;
    if (!a.axis.empty()) {
        if (a.axis == "uv") {
            s.settings.axis = AnisotropyAxis::UvTangent;
        } else {
            const auto v = parseNumbers(a.axis, 3, "--axis uv|x,y,z");
            s.settings.axis = AnisotropyAxis::WorldDirection;
            s.settings.axisDirection = {v[0], v[1], v[2]};
        }
    }
    applyEnvironmentArgs(a, s);
    if (!a.alignmentField.empty())
        s.settings.field = std::make_shared<AlignmentField>(loadAlignmentField(a.alignmentField));
    s.settings.validate();
}

void openSession(const RenderArgs& a, Session& s, bool needFull) {
    LoadOptions lo;
    lo.loadFull = needFull;
    s.coating = loadCoating(a.coating, lo);
    if (!a.params.empty()) s.params = loadParams(a.params);
    s.colourTrue = a.colourTrue;
    s.mesh = loadSceneMesh(a.mesh);
    applySceneArgs(a, s);
    RendererOptions ro;
    ro.uploadFullSet = needFull;
    s.renderer = std::make_unique<CoatingRenderer>(HeadlessContext::getProcAddress(), ro);
    if (a.verbose)
        for (const auto& line : s.renderer->shaderLog()) std::cerr << "anicoat: shader " << line << "\n";
    const UploadSummary u = s.renderer->setCoating(s.coating);
    if (a.verbose)
        std::cerr << "anicoat: uploaded in " << u.uploadMs << " ms, " << u.gpuBytes / (1024.0 * 1024.0) << " MiB ("
                  << s.renderer->limits().renderer << ")\n";
    s.renderer->setMesh(s.mesh.mesh);
    s.renderer->setSettings(s.settings);
}

void useMode(Session& s, RenderMode mode) {
    if (!renderModeSpec(mode).needs.tilesAlone())  // setCoating has set the others' tables
        s.renderer->setTable(mode, modeTable(s.coating, mode, s.params ? &*s.params : nullptr, s.colourTrue));
    s.renderer->setMode(mode);
}

// `coverage`, when given, receives 1 for the output pixels the object covers (at least half of
// their samples).
Image renderOnce(Session& s, int w, int h, int supersample = 1, std::vector<unsigned char>* coverage = nullptr) {
    s.renderer->setSettings(s.settings);
    if (!s.renderer->render(w * supersample, h * supersample)) throw Error("render failed: " + s.renderer->lastError());
    std::vector<unsigned char> full;
    const Image img = s.renderer->readPixels(0, coverage ? &full : nullptr);
    if (coverage) {
        coverage->assign(static_cast<std::size_t>(w) * h, 0);
        const int k = supersample, fw = w * k;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                int n = 0;
                for (int yy = 0; yy < k; ++yy)
                    for (int xx = 0; xx < k; ++xx) n += full[static_cast<std::size_t>(y * k + yy) * fw + x * k + xx];
                (*coverage)[static_cast<std::size_t>(y) * w + x] = 2 * n >= k * k;
            }
    }
    return downsampleBox(img, supersample);
}

// Automatic exposure: over the whole image as before; with an environment over the object
// only, so that a bright sky or floor does not darken it.
double exposureFor(const Session& s, const Image& img, const std::vector<unsigned char>& coverage) {
    if (!s.settings.environment) return autoExposureEv(img);
    bool any = false;
    for (unsigned char c : coverage) any = any || c;
    return any ? autoExposureEv(img, coverage) : autoExposureEv(img);
}

void writeImage(const std::filesystem::path& out, const Image& linear, double ev, ToneCurve curve) {
    if (isExr(out)) writeExr(out, linear, PixelStorage::Float);
    else writePng8(out, toDisplay(linear, ev, curve));
}

RenderMode defaultMode(const Coating& c) {
    if (c.full) return RenderMode::Reference;
    if (c.anisotropic && c.characteristic) return RenderMode::Shift;
    return RenderMode::Isotropic;
}

// What a sweep turns: the camera about the target, the alignment, the light, the environment.
enum class SweepTarget { Orbit, Alignment, Light, EnvRotate };
constexpr auto kSweepTargets = enumNames<SweepTarget>("--sweep", {{SweepTarget::Orbit, "orbit"},
                                                                  {SweepTarget::Alignment, "alignment"},
                                                                  {SweepTarget::Light, "light"},
                                                                  {SweepTarget::EnvRotate, "env-rotate"}});
static_assert(kSweepTargets.unique());

// --sweep orbit|alignment|light|env-rotate FROM:TO:STEP (or WHAT:FROM:TO:STEP).
struct Sweep {
    SweepTarget what = SweepTarget::Orbit;
    std::string word;  // what's name, as given
    double from = 0, to = 0, step = 0;
    int frames = 0;
};

Sweep parseSweep(const std::string& text) {
    std::string t = text;
    for (auto& c : t)
        if (c == ' ') c = ':';
    const auto colon = t.find(':');
    if (colon == std::string::npos) throw ValueError("--sweep must be orbit|alignment|light|env-rotate FROM:TO:STEP");
    Sweep sw;
    sw.word = t.substr(0, colon);
    std::string range = t.substr(colon + 1);
    for (auto& c : range)
        if (c == ':') c = ',';
    sw.what = kSweepTargets.parse(sw.word);  // "--sweep 'spin' is not one of orbit, alignment, light, env-rotate"
    const auto r = parseNumbers(range, 3, "--sweep " + sw.word + " FROM:TO:STEP");
    sw.from = r[0], sw.to = r[1], sw.step = r[2];
    if (sw.step == 0.0 || (sw.to - sw.from) / sw.step < 0.0)
        throw ValueError("--sweep: STEP must move FROM towards TO");
    const double n = std::floor((sw.to - sw.from) / sw.step + 1e-9) + 1;
    if (n > 10000) throw ValueError("--sweep: more than 10000 frames");
    sw.frames = static_cast<int>(n);
    return sw;
}

// The settings of sweep frame i: the alignment angle (turning a field with it), the light or the
// camera (orbit) turned about the vertical through the camera target.
ShadingSettings sweepFrame(const ShadingSettings& base, const Sweep& sw, int i) {
    ShadingSettings s = base;
    const double v = sw.from + i * sw.step;
    auto turn = [&](const glm::dvec3& pos) {
        const glm::dvec3 c = base.camera.target, p = pos - c;
        const double an = degToRad(v);
        return c + glm::dvec3(std::cos(an) * p.x + std::sin(an) * p.z, p.y, -std::sin(an) * p.x + std::cos(an) * p.z);
    };
    switch (sw.what) {
        case SweepTarget::Alignment: s.alignmentDeg = v; break;
        case SweepTarget::Light: s.light.position = turn(base.light.position); break;
        case SweepTarget::Orbit: s.camera.eye = turn(base.camera.eye); break;
        case SweepTarget::EnvRotate: {
            // The environment's lights were cut at base's rotation: turn each back into the map's
            // frame and out again at this frame's rotation (exact, whatever the convention).
            s.environmentRotationDeg = v;
            const double from = degToRad(base.environmentRotationDeg), to = degToRad(v);
            for (DirectionalLight& l : s.lights) l.direction = envToWorld(envToLocal(l.direction, from), to);
            break;
        }
    }
    return s;
}

// --scene FILE: everything from the scene file (anicoat-view's "Save scene"), at --size when given
// and the scene's own size otherwise.
void runSceneRender(const RenderArgs& a) {
    const SceneFile scene = loadSceneFile(a.scene);
    int w = scene.width, h = scene.height;
    if (a.sizeSet) parseSize(a.size, w, h);
    const std::filesystem::path out = a.out;
    isExr(out);
    HeadlessContext context;
    const Image img = renderSceneFile(scene, w, h, HeadlessContext::getProcAddress());
    const double ev = std::isnan(a.exposure) ? scene.exposureEv : a.exposure;
    writeImage(out, img, ev, a.tonemap.empty() ? sceneToneCurve(scene) : parseToneCurve(a.tonemap));
    std::cout << out.string() << ": scene " << a.scene << ", " << renderModeName(scene.mode) << ", " << w << "x" << h
              << ", exposure " << ev << " EV\n";
}

void runRender(const RenderArgs& a) {
    if (!a.scene.empty()) return runSceneRender(a);
    if (a.coating.empty()) throw ValueError("render needs --coating DIR or --scene FILE");
    int w = 0, h = 0;
    parseSize(a.size, w, h);
    const std::filesystem::path out = a.out;
    // Bad output names and sweeps fail before anything is loaded.
    if (a.sweep.empty()) {
        isExr(out);
    } else {
        sequenceFormat(out);
        parseSweep(a.sweep);
    }
    // The mode decides whether the full set is read at all (it is 24× the other slices).
    RenderMode mode = RenderMode::Reference;
    bool needFull = true;
    if (!a.mode.empty()) {
        mode = parseRenderMode(a.mode);
        needFull = renderModeSpec(mode).needs.full;
    }
    Session s;
    openSession(a, s, needFull);
    if (a.mode.empty()) mode = defaultMode(s.coating);
    if (renderModeSpec(mode).needs.model && !s.params)
        throw ValueError(std::string("--mode ") + renderModeName(mode) + " needs --params P.json");
    useMode(s, mode);

    const ToneCurve curve = toneCurveOf(a);
    if (a.sweep.empty()) {
        std::vector<unsigned char> coverage;
        const Image img = renderOnce(s, w, h, a.supersample, &coverage);
        const double ev = std::isnan(a.exposure) ? exposureFor(s, img, coverage) : a.exposure;
        writeImage(out, img, ev, curve);
        std::cout << out.string() << ": " << renderModeName(mode) << ", " << w << "x" << h << ", exposure " << ev
                  << " EV";
        if (s.settings.environment)
            std::cout << ", environment " << s.settings.environment->name << " (" << s.settings.lights.size()
                      << " lights), coat " << (s.settings.coat.enabled ? "on" : "off") << ", " << toneCurveName(curve);
        std::cout << "\n";
        return;
    }
    const Sweep sw = parseSweep(a.sweep);
    if (sw.what == SweepTarget::EnvRotate && !s.settings.environment)
        throw ValueError("--sweep env-rotate needs --env");
    const SequenceFormat format = sequenceFormat(out);
    const ShadingSettings base = s.settings;
    // One exposure for the whole sequence: --exposure, else the darkest of the frames' automatic
    // exposures, so that no frame clips more than its own still render would. Without
    // --exposure the frames are kept (linear) until all are rendered.
    const double bytes = static_cast<double>(w) * h * 3 * 4 * sw.frames;
    if (std::isnan(a.exposure) && bytes > 4.0 * (1ull << 30))
        throw ValueError("--sweep: " + std::to_string(sw.frames) + " frames of " + a.size +
                         " need more than 4 GiB to choose one exposure; give --exposure");
    double ev = a.exposure;
    std::vector<Image> held;
    std::vector<std::vector<unsigned char>> heldCoverage;
    std::unique_ptr<VideoWriter> video;
    auto emit = [&](const Image& linear, int i) {
        if (format == SequenceFormat::Png) {
            const auto name = pngFrameName(out, i);
            if (i == 0 && !name.parent_path().empty()) std::filesystem::create_directories(name.parent_path());
            writePng8(name, toDisplay(linear, ev, curve));
            return;
        }
        if (!video) video = std::make_unique<VideoWriter>(out, format, w, h, VideoOptions{a.fps, a.lossless});
        video->addFrame(toDisplay(linear, ev, curve));
    };
    for (int i = 0; i < sw.frames; ++i) {
        s.settings = sweepFrame(base, sw, i);
        std::vector<unsigned char> coverage;
        Image img = renderOnce(s, w, h, a.supersample, &coverage);
        if (!std::isnan(a.exposure)) {
            emit(img, i);
        } else {
            held.push_back(std::move(img));
            heldCoverage.push_back(std::move(coverage));
        }
    }
    if (std::isnan(a.exposure)) {
        ev = INFINITY;
        for (std::size_t i = 0; i < held.size(); ++i) ev = std::min(ev, exposureFor(s, held[i], heldCoverage[i]));
        for (int i = 0; i < sw.frames; ++i) emit(held[static_cast<std::size_t>(i)], i);
    }
    if (video) video->finish();
    std::cout << sw.frames << " frames (" << sw.word << " " << sw.from << " to " << sw.to << ") ";
    if (format == SequenceFormat::Png)
        std::cout << pngFrameName(out, 0).string() << " … " << pngFrameName(out, sw.frames - 1).string();
    else std::cout << out.string() << " at " << a.fps << " fps" << (a.lossless ? " (lossless)" : "");
    std::cout << ", exposure " << ev << " EV\n";
}

// Paper Fig. 14: reference, isotropic, shift, parametric side by side, each non-reference panel
// with |mode − reference| × 3 as an inset in its lower right corner.
void runFigure(const RenderArgs& a) {
    if (a.coating.empty()) throw ValueError("figure needs --coating DIR");
    int w = 0, h = 0;
    parseSize(a.size, w, h);
    Session s;
    openSession(a, s, true);
    if (!s.coating.full) throw ValueError("figure needs a coating with its full reference set");
    std::vector<RenderMode> modes{RenderMode::Reference, RenderMode::Isotropic, RenderMode::Shift};
    if (s.params) modes.push_back(RenderMode::Parametric);
    else std::cerr << "anicoat: no --params: the parametric panel is left out\n";
    std::vector<Image> panels;
    std::vector<unsigned char> coverage;
    for (RenderMode m : modes) {
        useMode(s, m);
        panels.push_back(renderOnce(s, w, h, a.supersample, panels.empty() ? &coverage : nullptr));
    }
    const double ev = std::isnan(a.exposure) ? exposureFor(s, panels[0], coverage) : a.exposure;
    // Difference insets in false colour: |mode − reference| luminance over the reference's
    // highlight level (the 99.5th-percentile luminance that the automatic exposure maps to 0.8),
    // 0 … kDiffMax, with the scale under the figure.
    constexpr double kDiffMax = 0.25;
    const double highlight = 0.8 / std::exp2(autoExposureEv(panels[0]));
    const char* labels[] = {"(a) reference", "(b) isotropic", "(c) shift", "(d) parametric"};
    const int gap = 4;
    const int figW = static_cast<int>(modes.size()) * (w + gap) - gap;
    const Image scale = plot::colorScale(figW, plot::ColorMap::Viridis, 0.0, kDiffMax,
                                         "inset: |mode − reference| luminance / reference highlight");
    Image fig(figW, h + scale.height(), 3, 1.0f);
    const int iw = w / 3, ih = h / 3;
    auto lum = [](const Image& im, int x, int y) {
        return 0.2126 * im.at(x, y, 0) + 0.7152 * im.at(x, y, 1) + 0.0722 * im.at(x, y, 2);
    };
    for (std::size_t k = 0; k < panels.size(); ++k) {
        Image disp = toDisplay(panels[k], ev, toneCurveOf(a));
        const int x0 = static_cast<int>(k) * (w + gap);
        if (k > 0) {
            // The inset: 3:1 box average of the relative difference, framed by a white border.
            for (int y = 0; y < ih; ++y)
                for (int x = 0; x < iw; ++x) {
                    double d = 0.0;
                    for (int yy = 0; yy < 3; ++yy)
                        for (int xx = 0; xx < 3; ++xx)
                            d += std::fabs(lum(panels[k], 3 * x + xx, 3 * y + yy) -
                                           lum(panels[0], 3 * x + xx, 3 * y + yy));
                    const plot::Rgb c = plot::mapColor(plot::ColorMap::Viridis, d / 9.0 / highlight / kDiffMax);
                    const bool border = x == 0 || y == 0 || x == iw - 1 || y == ih - 1;
                    const float rgb[3] = {c.r, c.g, c.b};
                    for (int ch = 0; ch < 3; ++ch) disp.at(w - iw + x, h - ih + y, ch) = border ? 1.0f : rgb[ch];
                }
        }
        plot::labelPanel(disp, labels[static_cast<std::size_t>(modes[k] == RenderMode::Parametric ? 3 : k)]);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < 3; ++c) fig.at(x0 + x, y, c) = disp.at(x, y, c);
    }
    for (int y = 0; y < scale.height(); ++y)
        for (int x = 0; x < figW; ++x)
            for (int c = 0; c < 3; ++c) fig.at(x, h + y, c) = scale.at(x, y, c);
    writePng8(a.out, fig);
    std::cout << a.out << ": ";
    for (RenderMode m : modes) std::cout << renderModeName(m) << " ";
    std::cout << "(insets |mode - reference| / highlight, false colour 0 to " << kDiffMax << "), exposure " << ev
              << " EV\n";
}

void addSceneOptions(CLI::App* cmd, RenderArgs& a) {
    cmd->add_option("--coating", a.coating, "Coating folder (required unless --scene)");
    cmd->add_option("--params", a.params, "Anisotropy model params JSON (for the parametric mode)");
    cmd->add_option("--mesh", a.mesh, "sphere, car or a .gltf/.glb file")->capture_default_str();
    cmd->add_option("--camera", a.camera,
                    "eye,target,up,fov: 3+3+3 coordinates and the vertical fov in degrees (default frames the mesh)");
    cmd->add_option("--light", a.light, "x,y,z,intensity of the point light (radiance = BRDF cos I / r^2)");
    cmd->add_option("--alignment", a.alignment,
                    "Rotation of the anisotropy axis about the normal, degrees (car default 90: across its length)")
        ->each([&a](const std::string&) { a.alignmentSet = true; });
    cmd->add_option("--axis", a.axis,
                    "Anisotropy axis: uv (mesh tangent) or a world direction x,y,z projected on "
                    "the surface (default: sphere uv, car across its length)");
    cmd->add_option("--alignment-field", a.alignmentField,
                    "alignment.json: a flake-alignment field over the surface (docs/alignment-fields.md); "
                    "--alignment turns it");
    cmd->add_option("--scale", a.scale, "Metres per scene unit (sets the sparkle size; default sphere 0.01, car 1)");
    cmd->add_option("--size", a.size, "Image size WxH")->capture_default_str()->each([&a](const std::string&) {
        a.sizeSet = true;
    });
    cmd->add_option("--exposure", a.exposure, "Exposure in EV for PNG output (default: automatic)");
    cmd->add_flag("--verbose", a.verbose, "Report the shader files used, upload time and memory");
    cmd->add_option("--env", a.env,
                    "Environment light: studio (procedural), a blender-data HDRI (city, courtyard, forest, interior, "
                    "night, sunrise, sunset, blender-studio) or an equirectangular .exr/.hdr file");
    cmd->add_option("--env-rotate", a.envRotate, "Environment rotation about the vertical, degrees");
    cmd->add_option("--env-intensity", a.envIntensity, "Environment radiance scale");
    cmd->add_option("--samples", a.samples, "Directional lights the environment is cut into (median cut)")
        ->capture_default_str();
    cmd->add_option("--background", a.background, "env, blur or a linear colour r,g,b (default with --env: blur)");
    cmd->add_option("--ground", a.ground, "on|off: ground plane with contact shadow (default: on with --env)");
    cmd->add_option("--coat", a.coat,
                    "auto|on|off: clear coat reflecting the environment (auto: on when the coating's manifest says "
                    "its images lack the top-surface reflection)")
        ->capture_default_str();
    cmd->add_option("--tonemap", a.tonemap, "aces, agx or clip for PNG output (default: aces with --env, else clip)");
    cmd->add_option("--supersample", a.supersample, "K x K supersampling (anti-aliasing), K = 1..4")
        ->capture_default_str();
    cmd->add_flag("--colour-true", a.colourTrue,
                  "shift and parametric modes: per-channel gains so each cell's mean colour is the composed colour "
                  "(docs/framework.md, colour-true shifting)");
}

}  // namespace

void addRenderCommands(CLI::App& app, int& rc) {
    auto a = std::make_shared<RenderArgs>();
    CLI::App* render = app.add_subcommand("render", "Render a coating headless (OSMesa) to EXR (linear) or PNG");
    addSceneOptions(render, *a);
    render->add_option("--mode", a->mode,
                       renderModeNames() + " (default: reference when the full set exists, else shift)");
    render->add_option("--scene", a->scene,
                       "Scene JSON saved by anicoat-view: coating, mesh, camera, light, mode, "
                       "alignment, exposure (other scene options are ignored; --size, --out and "
                       "--exposure apply)");
    render->add_option("--out", a->out, "Output .exr (linear HDR) or .png (exposure + sRGB)")->capture_default_str();
    render
        ->add_option_function<std::vector<std::string>>(
            "--sweep",
            [a](const std::vector<std::string>& v) {
                a->sweep.clear();
                for (const auto& x : v) a->sweep += (a->sweep.empty() ? "" : ":") + x;
            },
            "orbit|alignment|light|env-rotate FROM:TO:STEP in degrees (orbit: camera, light: light azimuth "
            "about the vertical through the target); --out a .mp4, .webm, .webp video or PNG frames "
            "(DIR/frame_%04d.png, or NAME.png for NAME_0000.png …)")
        ->expected(1, 2);
    render->add_option("--fps", a->fps, "Frames per second of a sweep video")->capture_default_str();
    render->add_flag("--lossless", a->lossless, "Lossless video encoding (frames decode to the PNGs exactly)");
    render->callback([a, &rc] {
        runRender(*a);
        rc = 0;
    });

    auto f = std::make_shared<RenderArgs>();
    f->size = "384x384";
    f->out = "figure.png";
    CLI::App* figure = app.add_subcommand(
        "figure", "Fig. 14 layout: reference, iso, shift, parametric with |difference| x3 insets, one PNG");
    addSceneOptions(figure, *f);
    figure->add_option("--out", f->out, "Output PNG")->capture_default_str();
    figure->callback([f, &rc] {
        runFigure(*f);
        rc = 0;
    });
}

}  // namespace anicoat::cli
