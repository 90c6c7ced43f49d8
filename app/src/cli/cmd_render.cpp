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

#include "anicoat/app/coating_renderer.h"
#include "anicoat/app/headless_context.h"
#include "anicoat/app/scene.h"
#include "anicoat/core/aniso_model.h"
#include "anicoat/core/dataset.h"
#include "anicoat/core/error.h"
#include "anicoat/core/image_io.h"
#include "cli/commands.h"

namespace anicoat::cli {

namespace {

struct RenderArgs {
    std::string coating, mode, params, mesh = "sphere", camera, light, size = "512x512", out = "render.png", sweep;
    std::string axis;
    double alignment = 0.0;
    bool alignmentSet = false;
    double exposure = NAN;
    double scale = NAN;
    bool verbose = false;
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
};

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
    s.settings.validate();
}

void openSession(const RenderArgs& a, Session& s, bool needFull) {
    LoadOptions lo;
    lo.loadFull = needFull;
    s.coating = loadCoating(a.coating, lo);
    if (!a.params.empty()) s.params = loadParams(a.params);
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
    if (mode != RenderMode::Reference && mode != RenderMode::Isotropic)
        s.renderer->setTable(mode, modeTable(s.coating, mode, s.params ? &*s.params : nullptr));
    s.renderer->setMode(mode);
}

Image renderOnce(Session& s, int w, int h) {
    s.renderer->setSettings(s.settings);
    if (!s.renderer->render(w, h)) throw Error("render failed: " + s.renderer->lastError());
    return s.renderer->readPixels();
}

void writeImage(const std::filesystem::path& out, const Image& linear, double ev) {
    if (isExr(out)) writeExr(out, linear, PixelStorage::Float);
    else writePng8(out, toDisplay(linear, ev));
}

RenderMode defaultMode(const Coating& c) {
    if (c.full) return RenderMode::Reference;
    if (c.anisotropic && c.characteristic) return RenderMode::Shift;
    return RenderMode::Isotropic;
}

std::filesystem::path frameName(const std::filesystem::path& out, int index) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "_%04d", index);
    return out.parent_path() / (out.stem().string() + buf + out.extension().string());
}

void runRender(const RenderArgs& a) {
    int w = 0, h = 0;
    parseSize(a.size, w, h);
    const std::filesystem::path out = a.out;
    isExr(out);
    // The mode decides whether the full set is read at all (it is 24× the other slices).
    RenderMode mode = RenderMode::Reference;
    bool needFull = true;
    if (!a.mode.empty()) {
        mode = parseRenderMode(a.mode);
        needFull = mode == RenderMode::Reference;
    }
    Session s;
    openSession(a, s, needFull);
    if (a.mode.empty()) mode = defaultMode(s.coating);
    if (mode == RenderMode::Parametric && !s.params) throw ValueError("--mode parametric needs --params P.json");
    useMode(s, mode);

    if (a.sweep.empty()) {
        const Image img = renderOnce(s, w, h);
        const double ev = std::isnan(a.exposure) ? autoExposureEv(img) : a.exposure;
        writeImage(out, img, ev);
        std::cout << out.string() << ": " << renderModeName(mode) << ", " << w << "x" << h << ", exposure "
                  << ev << " EV\n";
        return;
    }
    // --sweep alignment|light FROM:TO:STEP (degrees; light: azimuth about the target's y axis).
    const auto colon = a.sweep.find(':');
    if (colon == std::string::npos) throw ValueError("--sweep must be alignment|light FROM:TO:STEP");
    const std::string what = a.sweep.substr(0, colon);
    std::string range = a.sweep.substr(colon + 1);
    for (auto& c : range)
        if (c == ':') c = ',';
    const auto r = parseNumbers(range, 3, "--sweep " + what + " FROM:TO:STEP");
    if (what != "alignment" && what != "light") throw ValueError("--sweep must be alignment or light, got " + what);
    if (r[2] == 0.0 || (r[1] - r[0]) / r[2] < 0.0) throw ValueError("--sweep: STEP must move FROM towards TO");
    const int frames = static_cast<int>(std::floor((r[1] - r[0]) / r[2] + 1e-9)) + 1;
    if (frames > 10000) throw ValueError("--sweep: more than 10000 frames");
    const ShadingSettings base = s.settings;
    double ev = a.exposure;
    for (int i = 0; i < frames; ++i) {
        const double v = r[0] + i * r[2];
        s.settings = base;
        if (what == "alignment") {
            s.settings.alignmentDeg = v;
        } else {
            const glm::dvec3 c = base.camera.target, p = base.light.position - c;
            const double an = degToRad(v);
            s.settings.light.position = c + glm::dvec3(std::cos(an) * p.x + std::sin(an) * p.z, p.y,
                                                       -std::sin(an) * p.x + std::cos(an) * p.z);
        }
        const Image img = renderOnce(s, w, h);
        if (std::isnan(ev)) ev = autoExposureEv(img);  // the first frame's exposure for all frames
        writeImage(frameName(out, i), img, ev);
    }
    std::cout << frames << " frames " << frameName(out, 0).string() << " … " << frameName(out, frames - 1).string()
              << ", exposure " << ev << " EV\n";
}

// Paper Fig. 14: reference, isotropic, shift, parametric side by side, each non-reference panel
// with |mode − reference| × 3 as an inset in its lower right corner.
void runFigure(const RenderArgs& a) {
    int w = 0, h = 0;
    parseSize(a.size, w, h);
    Session s;
    openSession(a, s, true);
    if (!s.coating.full) throw ValueError("figure needs a coating with its full reference set");
    std::vector<RenderMode> modes{RenderMode::Reference, RenderMode::Isotropic, RenderMode::Shift};
    if (s.params) modes.push_back(RenderMode::Parametric);
    else std::cerr << "anicoat: no --params: the parametric panel is left out\n";
    std::vector<Image> panels;
    for (RenderMode m : modes) {
        useMode(s, m);
        panels.push_back(renderOnce(s, w, h));
    }
    const double ev = std::isnan(a.exposure) ? autoExposureEv(panels[0]) : a.exposure;
    const int gap = 4;
    Image fig(static_cast<int>(modes.size()) * (w + gap) - gap, h, 3, 1.0f);
    const int iw = w / 3, ih = h / 3;
    for (std::size_t k = 0; k < panels.size(); ++k) {
        const Image disp = toDisplay(panels[k], ev);
        const int x0 = static_cast<int>(k) * (w + gap);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < 3; ++c) fig.at(x0 + x, y, c) = disp.at(x, y, c);
        if (k == 0) continue;
        // The inset: the difference ×3 in linear space, shown with the same exposure, downscaled
        // 3:1 by box averaging, framed by a 1-pixel white border.
        Image diff(w, h, 3);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < 3; ++c)
                    diff.at(x, y, c) = 3.0f * std::fabs(panels[k].at(x, y, c) - panels[0].at(x, y, c));
        const Image dd = toDisplay(diff, ev);
        for (int y = 0; y < ih; ++y)
            for (int x = 0; x < iw; ++x)
                for (int c = 0; c < 3; ++c) {
                    float v = 0.0f;
                    for (int yy = 0; yy < 3; ++yy)
                        for (int xx = 0; xx < 3; ++xx) v += dd.at(3 * x + xx, 3 * y + yy, c);
                    const bool border = x == 0 || y == 0 || x == iw - 1 || y == ih - 1;
                    fig.at(x0 + w - iw + x, h - ih + y, c) = border ? 1.0f : v / 9.0f;
                }
    }
    writePng8(a.out, fig);
    std::cout << a.out << ": ";
    for (RenderMode m : modes) std::cout << renderModeName(m) << " ";
    std::cout << "(insets |mode - reference| x3), exposure " << ev << " EV\n";
}

void addSceneOptions(CLI::App* cmd, RenderArgs& a) {
    cmd->add_option("--coating", a.coating, "Coating folder")->required();
    cmd->add_option("--params", a.params, "Anisotropy model params JSON (for the parametric mode)");
    cmd->add_option("--mesh", a.mesh, "sphere, car or a .gltf/.glb file")->capture_default_str();
    cmd->add_option("--camera", a.camera,
                    "eye,target,up,fov: 3+3+3 coordinates and the vertical fov in degrees (default frames the mesh)");
    cmd->add_option("--light", a.light, "x,y,z,intensity of the point light (radiance = BRDF cos I / r^2)");
    cmd->add_option("--alignment", a.alignment, "Rotation of the anisotropy axis about the normal, degrees (car default 90: across its length)")
        ->each([&a](const std::string&) { a.alignmentSet = true; });
    cmd->add_option("--axis", a.axis, "Anisotropy axis: uv (mesh tangent) or a world direction x,y,z projected on "
                                      "the surface (default: sphere uv, car across its length)");
    cmd->add_option("--scale", a.scale, "Metres per scene unit (sets the sparkle size; default sphere 0.01, car 1)");
    cmd->add_option("--size", a.size, "Image size WxH")->capture_default_str();
    cmd->add_option("--exposure", a.exposure, "Exposure in EV for PNG output (default: automatic)");
    cmd->add_flag("--verbose", a.verbose, "Report the shader files used, upload time and memory");
}

}  // namespace

void addRenderCommands(CLI::App& app, int& rc) {
    auto a = std::make_shared<RenderArgs>();
    CLI::App* render = app.add_subcommand("render", "Render a coating headless (OSMesa) to EXR (linear) or PNG");
    addSceneOptions(render, *a);
    render->add_option("--mode", a->mode,
                       "reference, shift, iso, weight or parametric (default: reference when the full set exists, "
                       "else shift)");
    render->add_option("--out", a->out, "Output .exr (linear HDR) or .png (exposure + sRGB)")->capture_default_str();
    render->add_option("--sweep", a->sweep,
                       "alignment|light FROM:TO:STEP in degrees: writes OUT_0000… frames (light: azimuth about the "
                       "vertical through the target)");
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
