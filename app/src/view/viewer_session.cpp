#include "viewer_session.h"

#include "anicoat/app/scene.h"
#include "anicoat/core/dataset.h"
#include "anicoat/core/error.h"
#include "anicoat/core/image_io.h"

namespace anicoat {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

}  // namespace

ViewerSession::ViewerSession(GlGetProcAddress getProcAddress, RendererOptions options)
    : m_renderer(std::make_unique<CoatingRenderer>(getProcAddress, std::move(options))), m_scaled(getProcAddress) {
    // A dark grey, not black: surface points facing away from the light render black and stay
    // distinguishable from the background (the window tests rely on it).
    m_settings.background = {0.03, 0.03, 0.035};
    setMesh("sphere");
}

void ViewerSession::openCoating(const std::filesystem::path& dir, const std::optional<std::filesystem::path>& params) {
    Coating c = loadCoating(dir);
    std::optional<AnisoModelParams> p;
    if (params) {
        p = anicoat::loadParams(*params);
    } else if (std::error_code ec; std::filesystem::is_regular_file(dir / "params.json", ec)) {
        p = anicoat::loadParams(dir / "params.json");
    }
    if (c.name.empty()) c.name = dir.filename().string();
    setCoating(std::move(c), dir);
    if (p) {
        setParams(*p, false);
        m_openedParams = *p;
    }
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
    ShadingSettings s = defaultSettings(scene);
    s.alignmentDeg = m_settings.alignmentDeg;
    s.background = m_settings.background;
    s.validate();
    m_renderer->setMesh(scene.mesh);  // FormatError keeps the previous mesh
    m_dragSegments = 0;
    m_mesh = std::move(scene.mesh);
    m_meshName = which;
    m_settings = s;
    m_camera.setFovYDeg(s.camera.fovYDeg);
    m_camera.setPose(s.camera.eye, s.camera.target);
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
        case AnisotropySource::Kind::Own:
            slice = pipeline.ownSlice(coating);
            break;
        case AnisotropySource::Kind::Model:
            slice = pipeline.modelSlice(params);
            break;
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
    if (tables.shift) m_renderer->setTable(RenderMode::Shift, *tables.shift);
    if (tables.weighting) m_renderer->setTable(RenderMode::Weighting, *tables.weighting);
    if (tables.parametric) m_renderer->setTable(RenderMode::Parametric, *tables.parametric);
    m_times.tablesMs += msSince(t0);
}

void ViewerSession::setParams(const AnisoModelParams& params, bool recordUndo) {
    params.validate();
    if (!m_coating) throw ValueError("no coating is open");
    uploadTables(computeTables(*m_coating, m_pipeline, m_source, params, false, true));
    if (recordUndo && !(m_params == params)) m_history.push(m_params);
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
    const auto before = m_history.undo();
    if (!before) return false;
    setParams(*before, false);
    return true;
}

void ViewerSession::resetParams() { setParams(m_openedParams); }

void ViewerSession::saveParams(const std::filesystem::path& path) const { anicoat::saveParams(path, m_params); }

void ViewerSession::loadParams(const std::filesystem::path& path) { setParams(anicoat::loadParams(path)); }

bool ViewerSession::renderSlot(RenderMode mode, int slot, int width, int height) {
    try {
        m_renderer->setMode(mode);
    } catch (const std::exception& e) {
        m_lastError = e.what();
        return false;
    }
    const bool ok = m_renderer->render(width, height, slot);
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
        const CameraPose pose = m_camera.pose();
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
    } else if (m_compare == CompareMode::Difference) {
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
    m_lastError.clear();
    return true;
}

bool ViewerSession::present(unsigned framebuffer, int width, int height) {
    if (m_viewW == 0) return false;
    const bool scaled = m_viewW < width || m_viewH < height;
    const unsigned target = scaled ? m_scaled.target(m_viewW, m_viewH) : framebuffer;
    const int w = target != framebuffer ? m_viewW : width, h = target != framebuffer ? m_viewH : height;
    CoatingRenderer::PresentOptions o;
    o.exposureEv = exposureEv;
    o.toneCurve = toneCurve;
    bool ok = true;
    if (m_renderedCompare == CompareMode::SideBySide) {
        o.slot = 0;
        ok = m_renderer->present(target, 0, 0, w / 2, h, o);
        o.slot = 1;
        ok = ok && m_renderer->present(target, w / 2, 0, w - w / 2, h, o);
    } else {
        o.slot = 0;
        o.differenceFrom = m_renderedCompare == CompareMode::Difference ? 1 : -1;
        ok = m_renderer->present(target, 0, 0, w, h, o);
    }
    if (ok && target != framebuffer) m_scaled.blitTo(framebuffer, width, height);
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
        if (m_renderedCompare == CompareMode::SideBySide)
            m_frame = sideBySide(a, m_renderer->readPixels(1));
        else if (m_renderedCompare == CompareMode::Difference)
            m_frame = differenceX3(a, m_renderer->readPixels(1));
        else
            m_frame = std::move(a);
    } catch (const std::exception& e) {
        m_lastError = e.what();
        return false;
    }
    m_times.composeMs = msSince(t0);
    return true;
}

bool ViewerSession::renderFrame(int width, int height) { return renderViews(width, height) && readFrame(); }

void ViewerSession::screenshot(const std::filesystem::path& path) {
    const auto ext = path.extension().string();
    if (ext != ".exr" && ext != ".png")
        throw ValueError("screenshot " + path.string() + ": the name must end in .png or .exr");
    if (!readFrame()) throw ValueError("screenshot " + path.string() + ": " + m_lastError);
    if (ext == ".exr")
        writeExr(path, m_frame, PixelStorage::Float);
    else
        writePng8(path, toDisplay(m_frame, exposureEv));
}

}  // namespace anicoat
