#include "anicoat/view/viewer_session.h"

#include "anicoat/app/scene.h"
#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/util/enum_names.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/fit/fit_model.h"

#include <cmath>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "anicoat/core/geometry/angles.h"

namespace anicoat {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

}  // namespace

namespace {

constexpr auto kParamsOrigins = enumNames<ParamsOrigin>("params origin", {{ParamsOrigin::Defaults, "defaults"},
                                                                          {ParamsOrigin::Loaded, "loaded"},
                                                                          {ParamsOrigin::Fitted, "fitted"},
                                                                          {ParamsOrigin::Edited, "edited"}});
static_assert(kParamsOrigins.unique());

}  // namespace

const char* paramsOriginName(ParamsOrigin origin) { return kParamsOrigins.name(origin).data(); }

std::filesystem::path findParamsFor(const std::filesystem::path& coatingDir) {
    std::error_code ec;
    const std::filesystem::path own = coatingDir / "params.json";
    if (std::filesystem::is_regular_file(own, ec)) return own;
    // `anicoat demo` writes coatings/NAME and the fit of each to params/NAME.json beside them.
    const std::filesystem::path dir = coatingDir.lexically_normal();
    const std::string name = (dir.has_filename() ? dir : dir.parent_path()).filename().string();
    const std::filesystem::path parent = (dir.has_filename() ? dir : dir.parent_path()).parent_path();
    if (!name.empty() && parent.filename() == "coatings") {
        const std::filesystem::path demo = parent.parent_path() / "params" / (name + ".json");
        if (std::filesystem::is_regular_file(demo, ec)) return demo;
    }
    return {};
}

ViewerSession::ViewerSession(GlGetProcAddress getProcAddress, RendererOptions options)
    : m_renderer(std::make_unique<CoatingRenderer>(getProcAddress, std::move(options))),
      m_scaled(getProcAddress),
      m_falseDisplay(getProcAddress) {
    // A dark grey, not black: surface points facing away from the light render black and stay
    // distinguishable from the background (the window tests rely on it).
    m_settings.background = {0.03, 0.03, 0.035};
    setMesh("sphere");
}

void ViewerSession::openCoating(const std::filesystem::path& dir, const std::optional<std::filesystem::path>& params) {
    Coating c = loadCoating(dir);
    std::optional<AnisoModelParams> p;
    const std::filesystem::path file = params ? *params : findParamsFor(dir);
    if (!file.empty()) p = anicoat::loadParams(file);
    if (c.name.empty()) c.name = dir.filename().string();
    setCoating(std::move(c), dir);
    if (p) {
        setParams(*p, false);
        m_openedParams = *p;
        m_origin = m_openedOrigin = ParamsOrigin::Loaded;
        m_paramsFile = file;
    } else if (m_coating->anisotropic) {
        // No params beside the coating: its own fit (about 20 ms) rather than the model's
        // defaults, which look like nothing measured.
        try {
            fitParams();
            m_history.clear();
            m_openedParams = m_params;
            m_openedOrigin = ParamsOrigin::Fitted;
        } catch (const std::exception& e) {
            m_paramsNote = std::string("fit failed: ") + e.what();
        }
    }
}

void ViewerSession::fitParams() {
    if (!m_coating) throw ValueError("no coating is open");
    if (!m_coating->anisotropic)
        throw ValueError("coating '" + m_coating->name + "' has no anisotropic slice to fit the model to");
    const auto t0 = Clock::now();
    fit::FitOptions o;
    o.lobe = m_params.lobe;
    o.symmetric = m_params.symmetric;
    if (m_params.lobe.usesNu()) o.nu = m_params.nu;
    const fit::FitResult r = fit::fitAnisotropicSlice(m_coating->grid, m_coating->anisotropic->values, o);
    setParams(r.params);
    m_lastFitMs = msSince(t0);
    m_origin = ParamsOrigin::Fitted;
    m_paramsFile.clear();
    m_paramsNote.clear();
}

bool ViewerSession::modeUsesModel(RenderMode mode) const {
    const RenderModeNeeds& needs = renderModeSpec(mode).needs;
    return needs.model || (needs.anisotropic && m_source.kind == AnisotropySource::Kind::Model);
}

bool ViewerSession::modelInUse() const {
    return modeUsesModel(m_mode) || (m_compare != CompareMode::Off && modeUsesModel(m_compareMode));
}

CameraPose ViewerSession::viewPose(double aspect) const {
    CameraPose p = m_camera.pose();
    if (aspect > 0.0 && aspect < 1.0) {
        // The bounding sphere that fits the vertical half-angle a fits the horizontal half-angle
        // b = atan(aspect · tan a) at the distance ratio sin a / sin b.
        const double a = 0.5 * degToRad(p.fovYDeg), b = std::atan(aspect * std::tan(a));
        p.eye = p.target + (p.eye - p.target) * (std::sin(a) / std::sin(b));
    }
    return p;
}

void ViewerSession::setCoating(Coating coating, const std::filesystem::path& dir) {
    coating.validate();
    if (!coating.characteristic) throw FormatError("coating '" + coating.name + "' has no characteristic slice");
    EditPipeline pipeline(coating);
    const std::string summary = describeCoating(coating);
    const AnisoModelParams params = initialParams(coating);
    AnisotropySource source = m_source;
    if (source.kind == AnisotropySource::Kind::Own && !coating.anisotropic) source.kind = AnisotropySource::Kind::Model;
    if (source.kind == AnisotropySource::Kind::Coating && source.coating >= m_sources.size())
        source.kind = AnisotropySource::Kind::Own;
    if (source.kind == AnisotropySource::Kind::Own && !coating.anisotropic) source.kind = AnisotropySource::Kind::Model;
    const Tables tables = computeTables(coating, pipeline, source, params, true, true);
    m_renderer->setCoating(coating);  // throws and keeps the previous upload
    coating.full.reset();             // on the GPU now; the CPU copy is not needed again

    m_coating = std::move(coating);
    m_coatingDir = dir;
    m_summary = summary;
    m_pipeline = std::move(pipeline);
    m_params = m_openedParams = params;
    m_origin = m_openedOrigin = ParamsOrigin::Defaults;
    m_paramsFile.clear();
    m_paramsNote.clear();
    m_autoExposure = true;
    m_history.clear();
    m_source = source;
    uploadTables(tables);

    SourceCoating src{m_coating->name, dir, *m_coating};
    src.coating.characteristic->images.clear();  // the anisotropic slice is all a source lends
    bool replaced = false;
    for (auto& s : m_sources)
        if (!dir.empty() && s.dir == dir) {
            s = src;
            replaced = true;
        }
    if (!replaced && src.coating.anisotropic) m_sources.push_back(std::move(src));

    if (!modeAvailable(m_mode)) m_mode = m_renderer->mode();
    m_renderer->setMode(m_mode);
    if (!modeAvailable(m_compareMode)) m_compare = CompareMode::Off;
}

void ViewerSession::setMesh(const std::string& which) {
    SceneMesh scene = loadSceneMesh(which);
    // Camera, light, axis, alignment (the car's 90°) and scale all come from defaultSettings, as
    // in `anicoat render`; only the viewer's background is its own.
    ShadingSettings s = defaultSettings(scene);
    s.background = m_settings.background;
    s.validate();
    m_renderer->setMesh(scene.mesh);  // FormatError keeps the previous mesh
    m_dragSegments = 0;
    m_mesh = std::move(scene.mesh);
    m_meshName = which;
    m_settings = s;
    m_camera.setFovYDeg(s.camera.fovYDeg);
    m_camera.setPose(s.camera.eye, s.camera.target);
    m_autoExposure = true;
}

void ViewerSession::fitCamera() {
    const Bounds b = meshBounds(m_mesh);
    m_camera.fit(b.min, b.max);
}

bool ViewerSession::modeAvailable(RenderMode mode) const { return m_renderer->hasMode(mode); }

void ViewerSession::setMode(RenderMode mode) {
    m_renderer->setMode(mode);
    m_mode = mode;
}

void ViewerSession::setCompare(CompareMode compare, RenderMode other) {
    if (compare != CompareMode::Off && !modeAvailable(other))
        throw ValueError(std::string("render mode ") + renderModeName(other) + " is not available");
    m_compare = compare;
    m_compareMode = other;
}

void ViewerSession::setAnisotropySource(AnisotropySource source) {
    if (!m_coating) throw ValueError("no coating is open");
    if (source.kind == AnisotropySource::Kind::Own && !m_coating->anisotropic)
        throw ValueError("coating '" + m_coating->name + "' has no anisotropic slice of its own");
    if (source.kind == AnisotropySource::Kind::Coating && source.coating >= m_sources.size())
        throw ValueError("anisotropy source " + std::to_string(source.coating + 1) + " does not exist (" +
                         std::to_string(m_sources.size()) + " coatings with an anisotropic slice are open)");
    uploadTables(computeTables(*m_coating, m_pipeline, source, m_params, true, false));
    m_source = source;
}

ViewerSession::Tables ViewerSession::computeTables(const Coating& coating, const EditPipeline& pipeline,
                                                   const AnisotropySource& source, const AnisoModelParams& params,
                                                   bool sourceTables, bool paramTables) const {
    const auto t0 = Clock::now();
    Tables t;
    const AngularGrid& g = coating.grid;
    if (paramTables || (sourceTables && source.kind == AnisotropySource::Kind::Model)) {
        // Filip et al. 2021, Sec. 7: the model's slice, composed and shifted like a measured one.
        const ShiftTable s = pipeline.shiftTable(pipeline.modelSlice(params));
        t.parametric = shiftRenderTable(g, s.source, s.scale);
    }
    if (sourceTables || source.kind == AnisotropySource::Kind::Model) {
        AnisotropySlice slice;
        switch (source.kind) {
            case AnisotropySource::Kind::Own: slice = pipeline.ownSlice(coating); break;
            case AnisotropySource::Kind::Model: slice = pipeline.modelSlice(params); break;
            case AnisotropySource::Kind::Coating:
                slice = EditPipeline::transferredSlice(m_sources.at(source.coating).coating, coating);
                break;
        }
        if (source.kind == AnisotropySource::Kind::Model && t.parametric) {
            t.shift = t.parametric;
        } else {
            const ShiftTable s = pipeline.shiftTable(slice);
            t.shift = shiftRenderTable(g, s.source, s.scale);
        }
        t.weighting = characteristicScaledTable(g, pipeline.weightingScale(slice));
    }
    m_times.tablesMs = msSince(t0);
    return t;
}

void ViewerSession::uploadTables(const Tables& tables) {
    const auto t0 = Clock::now();
    ++m_tablesVersion;
    if (tables.shift) m_renderer->setTable(RenderMode::Shift, *tables.shift);
    if (tables.weighting) m_renderer->setTable(RenderMode::Weighting, *tables.weighting);
    if (tables.parametric) m_renderer->setTable(RenderMode::Parametric, *tables.parametric);
    m_times.tablesMs += msSince(t0);
}

void ViewerSession::setParams(const AnisoModelParams& params, bool recordUndo) {
    params.validate();
    if (!m_coating) throw ValueError("no coating is open");
    uploadTables(computeTables(*m_coating, m_pipeline, m_source, params, false, true));
    if (recordUndo && !(m_params == params)) {
        m_history.push(m_params);
        m_origin = ParamsOrigin::Edited;
    }
    m_params = params;
}

void ViewerSession::editParam(const std::string& name, const std::string& value) {
    AnisoModelParams p = m_params;
    if (name == "lobe") {
        p.lobe = lobeTypeFromName(value);
    } else if (name == "symmetric") {
        if (value != "0" && value != "1" && value != "true" && value != "false")
            throw ValueError("edit: symmetric takes 0, 1, true or false, not '" + value + "'");
        p.symmetric = value == "1" || value == "true";
    } else {
        char* end = nullptr;
        const double v = std::strtod(value.c_str(), &end);
        if (value.empty() || *end != '\0') throw ValueError("edit: '" + value + "' is not a number for " + name);
        setParam(p, name, v);  // ValueError naming the field; p unchanged then
    }
    setParams(p);
}

bool ViewerSession::undo() {
    const auto before = m_history.undo(m_params);
    if (!before) return false;
    setParams(*before, false);
    m_origin = m_history.empty() ? m_openedOrigin : ParamsOrigin::Edited;
    return true;
}

bool ViewerSession::redo() {
    const auto after = m_history.redo(m_params);
    if (!after) return false;
    setParams(*after, false);
    m_origin = ParamsOrigin::Edited;
    return true;
}

void ViewerSession::resetParams() { setParams(m_openedParams); }

void ViewerSession::saveParams(const std::filesystem::path& path) const { anicoat::saveParams(path, m_params); }

void ViewerSession::loadParams(const std::filesystem::path& path) {
    setParams(anicoat::loadParams(path));
    m_origin = ParamsOrigin::Loaded;
    m_paramsFile = path;
}

bool ViewerSession::renderSlot(RenderMode mode, int slot, int width, int height) {
    try {
        m_renderer->setMode(mode);
    } catch (const std::exception& e) {
        m_lastError = e.what();
        return false;
    }
    const bool accumulate = m_accumulation >= 0 && slot == 0 && m_compare == CompareMode::Off;
    const bool ok = accumulate ? m_renderer->accumulate(width, height, slot, m_accumulation)
                               : m_renderer->render(width, height, slot);
    m_renderer->setMode(m_mode);
    if (!ok) m_lastError = m_renderer->lastError();
    return ok;
}

bool ViewerSession::renderViews(int width, int height, bool dragging) {
    if (width <= 1 || height <= 0) {
        m_lastError = "empty view";
        return false;
    }
    const int segments = dragging && m_meshName == "sphere" ? dragSphereSegments(height) : 0;
    if (segments != m_dragSegments) {
        try {
            m_renderer->setMesh(segments ? makeUvSphere(1.0, segments, segments / 2) : m_mesh);
            m_dragSegments = segments;
        } catch (const std::exception& e) {
            m_lastError = e.what();
            return false;
        }
    }
    try {
        const int slotW = m_compare == CompareMode::SideBySide ? width / 2 : width;
        const CameraPose pose = viewPose(double(slotW) / height);
        m_renderedPose = pose;
        ShadingSettings s = m_settings;
        s.camera.eye = pose.eye;
        s.camera.target = pose.target;
        s.camera.up = pose.up;
        s.camera.fovYDeg = pose.fovYDeg;
        m_renderer->setSettings(s);
    } catch (const std::exception& e) {
        m_lastError = e.what();
        return false;
    }
    const auto t0 = Clock::now();
    bool ok = false;
    if (m_compare == CompareMode::SideBySide) {
        ok = renderSlot(m_mode, 0, width / 2, height) && renderSlot(m_compareMode, 1, width - width / 2, height);
    } else if (m_compare == CompareMode::Difference || m_compare == CompareMode::Wipe) {
        ok = renderSlot(m_mode, 0, width, height) && renderSlot(m_compareMode, 1, width, height);
    } else {
        ok = renderSlot(m_mode, 0, width, height);
    }
    if (!ok) return false;
    m_renderer->finish();  // so that renderMs is the render's cost, not the time to queue it
    m_times.renderMs = msSince(t0);
    m_viewW = width;
    m_viewH = height;
    m_renderedCompare = m_compare;
    m_renderedDiffStyle = m_diffStyle;
    ++m_renderCount;
    m_lastError.clear();
    if (m_autoExposure && !dragging) {
        // autoExposureEv of the first full frame of the mode, as `anicoat render` computes it.
        try {
            // The background pixels do not count, as on `anicoat render`'s black background
            // (autoExposureEv skips zero luminance): the same exposure for the same view.
            Image img = m_renderer->readPixels(0);
            const glm::dvec3 bg = m_settings.background;
            for (int y = 0; y < img.height(); ++y)
                for (int x = 0; x < img.width(); ++x)
                    if (img.at(x, y, 0) == float(bg.x) && img.at(x, y, 1) == float(bg.y) &&
                        img.at(x, y, 2) == float(bg.z))
                        for (int c = 0; c < 3; ++c) img.at(x, y, c) = 0.0f;
            exposureEv = autoExposureEv(img);
        } catch (const std::exception&) {
            // keeps the previous exposure; the frame itself rendered
        }
        m_autoExposure = false;
    }
    if (falseColour()) {
        // Composed on the CPU (readFrame) and shown as an 8-bit image: once per render, not per frame.
        if (!readFrame()) return false;
        std::vector<unsigned char> rgba(static_cast<std::size_t>(m_frame.width()) * m_frame.height() * 4, 255);
        for (int y = 0; y < m_frame.height(); ++y)
            for (int x = 0; x < m_frame.width(); ++x)
                for (int c = 0; c < 3; ++c)
                    rgba[(static_cast<std::size_t>(y) * m_frame.width() + x) * 4 + c] =
                        static_cast<unsigned char>(std::lround(std::clamp(m_frame.at(x, y, c), 0.0f, 1.0f) * 255.0f));
        m_falseDisplay.upload(rgba, m_frame.width(), m_frame.height());
    }
    return true;
}

bool ViewerSession::present(unsigned framebuffer, int x0, int y0, int width, int height) {
    if (m_viewW == 0) return false;
    if (falseColour()) {
        m_falseDisplay.blitTo(framebuffer, x0, y0, width, height);
        return true;
    }
    const bool scaled = m_viewW < width || m_viewH < height;
    const unsigned target = scaled ? m_scaled.target(m_viewW, m_viewH) : framebuffer;
    const int w = target != framebuffer ? m_viewW : width, h = target != framebuffer ? m_viewH : height;
    const int ox = target != framebuffer ? 0 : x0, oy = target != framebuffer ? 0 : y0;
    CoatingRenderer::PresentOptions o;
    o.exposureEv = exposureEv;
    o.toneCurve = toneCurve;
    bool ok = true;
    if (m_renderedCompare == CompareMode::SideBySide) {
        o.slot = 0;
        ok = m_renderer->present(target, ox, oy, w / 2, h, o);
        o.slot = 1;
        ok = ok && m_renderer->present(target, ox + w / 2, oy, w - w / 2, h, o);
    } else if (m_renderedCompare == CompareMode::Wipe) {
        // Each mode over the whole view, drawn only on its side of the line.
        const int split = wipeColumn(w);
        o.slot = 0;
        m_scaled.scissor(true, ox, oy, split, h);
        ok = m_renderer->present(target, ox, oy, w, h, o);
        o.slot = 1;
        m_scaled.scissor(true, ox + split, oy, w - split, h);
        ok = ok && m_renderer->present(target, ox, oy, w, h, o);
        m_scaled.scissor(false);
    } else {
        o.slot = 0;
        o.differenceFrom = m_renderedCompare == CompareMode::Difference ? 1 : -1;
        ok = m_renderer->present(target, ox, oy, w, h, o);
    }
    if (ok && target != framebuffer) m_scaled.blitTo(framebuffer, x0, y0, width, height);
    if (!ok) m_lastError = m_renderer->lastError();
    return ok;
}

bool ViewerSession::readFrame() {
    if (m_viewW == 0) {
        m_lastError = "nothing rendered yet";
        return false;
    }
    const auto t0 = Clock::now();
    try {
        Image a = m_renderer->readPixels(0);
        if (m_renderedCompare == CompareMode::SideBySide) m_frame = sideBySide(a, m_renderer->readPixels(1));
        else if (falseColour()) m_frame = relativeDifference(a, m_renderer->readPixels(1));
        else if (m_renderedCompare == CompareMode::Difference) m_frame = differenceX3(a, m_renderer->readPixels(1));
        else if (m_renderedCompare == CompareMode::Wipe)
            m_frame = wipeCompose(a, m_renderer->readPixels(1), wipeColumn(a.width()));
        else m_frame = std::move(a);
    } catch (const std::exception& e) {
        m_lastError = e.what();
        return false;
    }
    m_times.composeMs = msSince(t0);
    return true;
}

ProbeResult ViewerSession::probe(double px, double py, int* half) {
    if (half) *half = 0;
    if (!m_coating || m_viewW == 0) return {};
    int w = m_viewW;
    RenderMode mode = m_mode;
    if (m_renderedCompare == CompareMode::SideBySide) {
        const int left = m_viewW / 2;
        if (px >= left) {
            px -= left;
            w = m_viewW - left;
            mode = m_compareMode;
            if (half) *half = 1;
        } else {
            w = left;
        }
    }
    // After an edit (or a new source): B of the model or of the source, Sec. 6 step 3.
    const bool model = modeUsesModel(mode) || !m_coating->anisotropic;
    const std::size_t key = 2 * m_tablesVersion + (model ? 1 : 0);
    if (m_meanBrdfVersion != key) {
        AnisotropySlice slice;
        if (model || m_source.kind == AnisotropySource::Kind::Model) slice = m_pipeline.modelSlice(m_params);
        else if (m_source.kind == AnisotropySource::Kind::Coating)
            slice = EditPipeline::transferredSlice(m_sources.at(m_source.coating).coating, *m_coating);
        else slice = m_pipeline.ownSlice(*m_coating);
        m_meanBrdf = m_pipeline.composed(slice);
        m_meanBrdfVersion = key;
    }
    ShadingSettings s = m_settings;
    s.camera = {m_renderedPose.eye, m_renderedPose.target, m_renderedPose.up, m_renderedPose.fovYDeg};
    return probeView(m_mesh, s, w, m_viewH, px, py, m_coating->grid, m_meanBrdf);
}

const AngleMap& ViewerSession::angleMap(int maxSide) {
    if (m_angleMapRender == m_renderCount) return m_angleMap;
    m_angleMapRender = m_renderCount;
    m_angleMap = {};
    if (!m_coating || m_viewW == 0 || m_renderedCompare == CompareMode::SideBySide || maxSide <= 0) return m_angleMap;
    const double k = std::min(1.0, double(maxSide) / std::max(m_viewW, m_viewH));
    ShadingSettings s = m_settings;
    s.camera = {m_renderedPose.eye, m_renderedPose.target, m_renderedPose.up, m_renderedPose.fovYDeg};
    m_angleMap = anicoat::angleMap(m_mesh, s, std::max(1, int(std::lround(m_viewW * k))),
                                   std::max(1, int(std::lround(m_viewH * k))));
    return m_angleMap;
}

SceneFile ViewerSession::sceneFile() const {
    if (!m_coating || m_viewW == 0) throw ValueError("save scene: nothing is rendered yet");
    if (m_coatingDir.empty()) throw ValueError("save scene: the coating has no folder");
    if (m_source.kind == AnisotropySource::Kind::Coating && renderModeSpec(m_mode).needs.anisotropic)
        throw ValueError("save scene: an anisotropy transferred from another coating is not stored in scene files");
    SceneFile f;
    std::error_code ec;
    const auto abs = std::filesystem::absolute(m_coatingDir, ec);
    f.coating = ec ? m_coatingDir : abs.lexically_normal();
    f.mesh = m_meshName;
    if (f.mesh != "sphere" && f.mesh != "car") {
        const auto m = std::filesystem::absolute(f.mesh, ec);
        if (!ec) f.mesh = m.lexically_normal().string();
    }
    f.mode = m_mode;
    f.anisotropyFromModel = m_source.kind == AnisotropySource::Kind::Model;
    f.model = m_params;
    f.settings = m_settings;
    f.settings.camera = {m_renderedPose.eye, m_renderedPose.target, m_renderedPose.up, m_renderedPose.fovYDeg};
    f.exposureEv = exposureEv;
    f.tone = toneCurveName(toneCurve);
    f.width = m_renderedCompare == CompareMode::SideBySide ? m_viewW / 2 : m_viewW;
    f.height = m_viewH;
    f.supersample = m_renderer->supersample();
    return f;
}

bool ViewerSession::renderFrame(int width, int height) { return renderViews(width, height) && readFrame(); }

void ViewerSession::screenshot(const std::filesystem::path& path) {
    const auto ext = path.extension().string();
    if (ext != ".exr" && ext != ".png")
        throw ValueError("screenshot " + path.string() + ": the name must end in .png or .exr");
    if (!readFrame()) throw ValueError("screenshot " + path.string() + ": " + m_lastError);
    if (ext == ".exr") writeExr(path, m_frame, PixelStorage::Float);
    else writePng8(path, falseColour() ? m_frame : toDisplay(m_frame, exposureEv, toneCurve));
}

}  // namespace anicoat
