// What the viewer shows, apart from the window: the open coating and the anisotropy sources,
// the model params with their undo history, the mesh, the shading settings, the modes and the
// split view, all on top of the shared CoatingRenderer. Every operation either succeeds or
// throws anicoat::Error leaving the previous state in place, so the window can show the error
// and carry on.
#pragma once

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "anicoat/app/coating_renderer.h"
#include "anicoat/core/aniso_model.h"
#include "anicoat/core/coating.h"
#include "anicoat/core/image.h"
#include "anicoat/core/mesh.h"
#include "anicoat/core/shading.h"
#include "edit_pipeline.h"
#include "orbit_camera.h"
#include "view_display.h"
#include "view_state.h"

namespace anicoat {

enum class CompareMode { Off, SideBySide, Difference };

// Where the shift and weighting modes take their anisotropic slice from.
struct AnisotropySource {
    enum class Kind { Own, Model, Coating } kind = Kind::Own;
    std::size_t coating = 0;  // index into ViewerSession::sources() for Kind::Coating
};

// A coating that can lend its anisotropy (Filip et al. 2021, Sec. 8.4).
struct SourceCoating {
    std::string name;
    std::filesystem::path dir;
    Coating coating;  // grid, characteristic metadata and anisotropic slice; images dropped
};

// Times of the last frame, milliseconds.
struct FrameTimes {
    double tablesMs = 0.0;   // slice evaluation, composition, shift tables and their upload
    double renderMs = 0.0;   // GL render of every view (to glFinish)
    double composeMs = 0.0;  // read-back and split / difference composition (screenshots)
};

class ViewerSession {
public:
    // The renderer is built in the context current now (the window's).
    ViewerSession(GlGetProcAddress getProcAddress, RendererOptions options = {});

    // Loads a coating folder (FormatError / IoError; the previous coating stays) and adds it to
    // the anisotropy sources. Params come from `params` when given, else DIR/params.json when
    // present, else initialParams().
    void openCoating(const std::filesystem::path& dir, const std::optional<std::filesystem::path>& params = {});
    // Shows an in-memory coating (tests, benchmarks).
    void setCoating(Coating coating, const std::filesystem::path& dir = {});
    bool hasCoating() const { return m_coating.has_value(); }
    const Coating* coating() const { return m_coating ? &*m_coating : nullptr; }
    const std::filesystem::path& coatingDir() const { return m_coatingDir; }
    const std::string& coatingSummary() const { return m_summary; }

    // "sphere", "car" or a glTF path (loadSceneMesh); FormatError / IoError and the previous mesh
    // stays. Camera, light, axis and scale take the mesh's defaults (defaultSettings).
    void setMesh(const std::string& which);
    const std::string& meshName() const { return m_meshName; }
    const Mesh& mesh() const { return m_mesh; }

    void setMode(RenderMode mode);  // ValueError when the mode is unavailable for this coating
    RenderMode mode() const { return m_mode; }
    bool modeAvailable(RenderMode mode) const;
    void setCompare(CompareMode compare, RenderMode other);  // ValueError as setMode
    CompareMode compare() const { return m_compare; }
    RenderMode compareMode() const { return m_compareMode; }

    void setAnisotropySource(AnisotropySource source);  // ValueError when it does not exist
    const AnisotropySource& anisotropySource() const { return m_source; }
    const std::vector<SourceCoating>& sources() const { return m_sources; }

    // Model edits: each validates, pushes the previous params on the history and rebuilds the
    // tables that depend on them (ValueError and nothing changes when invalid).
    const AnisoModelParams& params() const { return m_params; }
    void setParams(const AnisoModelParams& params, bool recordUndo = true);
    // A script/panel edit: a field of setParam, or lobe=NAME, symmetric=0|1.
    void editParam(const std::string& name, const std::string& value);
    // Records `before` as one undo step without rebuilding (a slider drag records on release).
    void recordUndo(const AnisoModelParams& before) { m_history.push(before); }
    bool undo();    // false when nothing to undo
    void resetParams();  // back to the params the coating opened with (undoable)
    void saveParams(const std::filesystem::path& path) const;
    void loadParams(const std::filesystem::path& path);  // undoable
    const EditHistory& history() const { return m_history; }

    ShadingSettings& settings() { return m_settings; }
    OrbitCamera& camera() { return m_camera; }
    void fitCamera();
    double exposureEv = 0.0;
    ToneCurve toneCurve = ToneCurve::Clip;  // applied when presenting

    // Renders the current view into the renderer's own targets, without reading it back: slot 0
    // the mode, slot 1 the comparison mode (each half the width when side by side). `dragging`:
    // a reduced frame during a drag, which draws the sphere with dragSphereSegments(height)
    // segments; full frames always draw the mesh as loaded. Never throws: on failure returns
    // false and sets lastError().
    bool renderViews(int width, int height, bool dragging = false);
    // Draws the rendered views into `framebuffer` over (0, 0, width, height) with exposure and
    // sRGB, side by side or as the ×3 difference (CoatingRenderer::present). A view smaller than
    // the framebuffer (a drag) is presented at its own size and scaled up (ScaledDisplay).
    // Never throws.
    bool present(unsigned framebuffer, int width, int height);
    // Reads the rendered views back and composes them into frame() (linear RGB, rows top to
    // bottom, side by side or the ×3 difference). Never throws; false when nothing is rendered.
    bool readFrame();
    // renderViews + readFrame (tests, benchmarks).
    bool renderFrame(int width, int height);
    const Image& frame() const { return m_frame; }
    const std::string& lastError() const { return m_lastError; }
    const FrameTimes& frameTimes() const { return m_times; }
    int viewWidth() const { return m_viewW; }    // size of the last renderViews
    int viewHeight() const { return m_viewH; }

    // Reads back the last rendered views (readFrame) and writes them: .exr linear (float), .png
    // with exposure and sRGB. IoError / ValueError.
    void screenshot(const std::filesystem::path& path);

    CoatingRenderer& renderer() { return *m_renderer; }

private:
    // The tables of the shift, weighting and parametric modes, computed without touching the
    // renderer (so a failure changes nothing), then uploaded.
    struct Tables {
        std::optional<RenderTable> shift, weighting, parametric;
    };
    Tables computeTables(const Coating& coating, const EditPipeline& pipeline, const AnisotropySource& source,
                         const AnisoModelParams& params, bool sourceTables, bool paramTables) const;
    void uploadTables(const Tables& tables);
    bool renderSlot(RenderMode mode, int slot, int width, int height);

    std::unique_ptr<CoatingRenderer> m_renderer;
    ScaledDisplay m_scaled;
    std::optional<Coating> m_coating;  // the full set is dropped once uploaded
    std::filesystem::path m_coatingDir;
    std::string m_summary;
    EditPipeline m_pipeline;
    std::vector<SourceCoating> m_sources;
    AnisotropySource m_source;

    AnisoModelParams m_params;
    AnisoModelParams m_openedParams;
    EditHistory m_history;

    Mesh m_mesh;
    std::string m_meshName;
    int m_dragSegments = 0;  // sphere segments uploaded for a drag; 0: m_mesh is uploaded
    ShadingSettings m_settings;
    OrbitCamera m_camera;
    RenderMode m_mode = RenderMode::Shift;
    CompareMode m_compare = CompareMode::Off;
    RenderMode m_compareMode = RenderMode::Isotropic;

    Image m_frame;
    int m_viewW = 0, m_viewH = 0;
    CompareMode m_renderedCompare = CompareMode::Off;  // what the targets hold
    std::string m_lastError;
    mutable FrameTimes m_times;  // timing only; written by the const table computation
};

}  // namespace anicoat
