// What the viewer shows, apart from the window: the open coating and the anisotropy sources,
// the model params with their undo history, the mesh, the shading settings, the modes and the
// split view, all on top of the shared CoatingRenderer. Every operation either succeeds or
// throws anicoat::Error leaving the previous state in place, so the window can show the error
// and carry on.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "anicoat/app/coating_renderer.h"
#include "anicoat/app/scene_file.h"
#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/dataset/coating.h"
#include "anicoat/core/dataset/image.h"
#include "anicoat/core/geometry/mesh.h"
#include "anicoat/core/shading/shading.h"
#include "anicoat/view/edit_pipeline.h"
#include "anicoat/view/hover_probe.h"
#include "anicoat/view/orbit_camera.h"
#include "anicoat/view/view_display.h"
#include "anicoat/view/view_state.h"

namespace anicoat {

// Wipe: both modes over the whole view, the first left of a movable line, the second right of it.
enum class CompareMode { Off, SideBySide, Difference, Wipe };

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

// Which model params are shown: the panel says so, since defaults, a file and a fit look alike.
enum class ParamsOrigin { Defaults, Loaded, Fitted, Edited };
const char* paramsOriginName(ParamsOrigin origin);  // "defaults", "loaded", "fitted", "edited"

// The params file that belongs to a coating folder: DIR/params.json, else the demo's layout
// (DIR/../../params/NAME.json for out/demo/coatings/NAME); empty when there is none.
std::filesystem::path findParamsFor(const std::filesystem::path& coatingDir);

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
    // the anisotropy sources. Params come from `params` when given, else findParamsFor(DIR),
    // else a fit of the coating's anisotropic slice (fitParams), else initialParams().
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
    // The difference view: |A − B| × 3 in grey (linear, shown with the exposure), or the relative
    // luminance difference in false colour (relativeDifference, 0..50 %).
    enum class DifferenceStyle { Grey3, Relative };
    void setDifferenceStyle(DifferenceStyle style) { m_diffStyle = style; }
    DifferenceStyle differenceStyle() const { return m_diffStyle; }
    bool falseColour() const {
        return m_renderedCompare == CompareMode::Difference && m_renderedDiffStyle == DifferenceStyle::Relative;
    }
    // Where the wipe line is, as a fraction of the view's width (clamped to [0, 1]).
    void setWipe(double fraction) { m_wipe = std::clamp(fraction, 0.0, 1.0); }
    double wipe() const { return m_wipe; }
    int wipeColumn(int width) const { return static_cast<int>(std::lround(m_wipe * width)); }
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
    void recordUndo(const AnisoModelParams& before) {
        m_history.push(before);
        m_origin = ParamsOrigin::Edited;
    }
    bool undo();  // false when nothing to undo
    bool redo();  // false when nothing to redo
    // Fits the model to the coating's own anisotropic slice (anicoat_fit, Filip et al. 2021,
    // Sec. 7) with the current lobe type and symmetry; one undo step. ValueError when the coating
    // has no anisotropic slice, FitError when the fit fails (params unchanged).
    void fitParams();
    double lastFitMs() const { return m_lastFitMs; }
    ParamsOrigin paramsOrigin() const { return m_origin; }
    // The file the shown params were loaded from (empty unless loaded), and why the coating
    // opened with what it did ("fit failed: ...").
    const std::filesystem::path& paramsFile() const { return m_paramsFile; }
    const std::string& paramsNote() const { return m_paramsNote; }
    // Whether the current mode (or the comparison mode) reads the model params: a mode that needs
    // the model (parametric), and one that takes an anisotropic slice (shift, weight) when the
    // anisotropy source is the model (RenderModeNeeds).
    bool modelInUse() const;
    bool modeUsesModel(RenderMode mode) const;
    void resetParams();  // back to the params the coating opened with (undoable)
    void saveParams(const std::filesystem::path& path) const;
    void loadParams(const std::filesystem::path& path);  // undoable
    const EditHistory& history() const { return m_history; }

    ShadingSettings& settings() { return m_settings; }
    OrbitCamera& camera() { return m_camera; }
    void fitCamera();
    // The pose a view of aspect width/height renders with: the camera's, moved back when the view
    // is narrower than tall so that what fills the vertical field of view also fits the
    // horizontal one (the camera distance is defined for aspect >= 1, as `anicoat render`'s).
    CameraPose viewPose(double aspect) const;
    // The pose of the last rendered view (slot 0).
    const CameraPose& renderedPose() const { return m_renderedPose; }

    // Display exposure (EV). A coating or mesh opens with autoExposureEv of its first full frame,
    // as `anicoat render` does without --exposure; setExposure ends that.
    double exposureEv = 0.0;
    void setExposure(double ev) {
        exposureEv = ev;
        m_autoExposure = false;
    }
    bool autoExposurePending() const { return m_autoExposure; }
    ToneCurve toneCurve = ToneCurve::Clip;  // applied when presenting

    // Renders the current view into the renderer's own targets, without reading it back: slot 0
    // the mode, slot 1 the comparison mode (each half the width when side by side). `dragging`:
    // a reduced frame during a drag, which draws the sphere with dragSphereSegments(height)
    // segments; full frames always draw the mesh as loaded. Never throws: on failure returns
    // false and sets lastError().
    bool renderViews(int width, int height, bool dragging = false);
    // Progressive refinement (EnvironmentPanel): index >= 0 makes the next single-view render
    // the index-th of a running mean (CoatingRenderer::accumulate); -1 (the default) renders
    // plainly. Compare views always render plainly.
    void setAccumulation(int index) { m_accumulation = index; }
    // Draws the rendered views into `framebuffer` over (0, 0, width, height) with exposure and
    // sRGB, side by side or as the ×3 difference (CoatingRenderer::present). A view smaller than
    // the framebuffer (a drag) is presented at its own size and scaled up (ScaledDisplay).
    // Never throws.
    bool present(unsigned framebuffer, int width, int height) { return present(framebuffer, 0, 0, width, height); }
    // The same into the rectangle (x, y, width, height) of `framebuffer` (GL window coordinates).
    bool present(unsigned framebuffer, int x, int y, int width, int height);
    // Reads the rendered views back and composes them into frame() (linear RGB, rows top to
    // bottom, side by side or the ×3 difference). Never throws; false when nothing is rendered.
    bool readFrame();
    // renderViews + readFrame (tests, benchmarks).
    bool renderFrame(int width, int height);
    const Image& frame() const { return m_frame; }
    const std::string& lastError() const { return m_lastError; }
    const FrameTimes& frameTimes() const { return m_times; }
    int viewWidth() const { return m_viewW; }  // size of the last renderViews
    int viewHeight() const { return m_viewH; }

    // Reads back the last rendered views (readFrame) and writes them: .exr linear (float), .png
    // with exposure and sRGB; the false-colour difference is display values in both.
    // IoError / ValueError.
    void screenshot(const std::filesystem::path& path);

    // What is under pixel (px, py) of the last rendered view (pixel units of viewWidth() ×
    // viewHeight(), rows from the top; each half of a split view is its own view): the hit on the
    // mesh as loaded, its lookup angles and the mean BRDF B of the grid cell, of the model when
    // the mode shows the model, else of the anisotropy source. `half` receives 0 or 1.
    ProbeResult probe(double px, double py, int* half = nullptr);

    // The angles of every pixel of the last rendered view, at most `maxSide` pixels on its
    // longer side (cached until the next render); empty for a side-by-side view.
    const AngleMap& angleMap(int maxSide);
    std::size_t renderCount() const { return m_renderCount; }  // renders so far (cache keys)

    // The scene as `anicoat render --scene` renders it: the last rendered camera pose, the light,
    // mesh, mode, model, alignment and exposure, at the last rendered size. ValueError when
    // nothing is rendered or the anisotropy comes from another coating (not in scene files yet).
    SceneFile sceneFile() const;
    void saveScene(const std::filesystem::path& path) const { saveSceneFile(path, sceneFile()); }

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
    int m_accumulation = -1;
    int m_dragSegments = 0;  // sphere segments uploaded for a drag; 0: m_mesh is uploaded
    ShadingSettings m_settings;
    OrbitCamera m_camera;
    RenderMode m_mode = RenderMode::Shift;
    CompareMode m_compare = CompareMode::Off;
    RenderMode m_compareMode = RenderMode::Isotropic;
    double m_wipe = 0.5;
    DifferenceStyle m_diffStyle = DifferenceStyle::Grey3;
    DifferenceStyle m_renderedDiffStyle = DifferenceStyle::Grey3;
    ScaledDisplay m_falseDisplay;  // the false-colour difference, uploaded after each render

    AngleMap m_angleMap;
    std::size_t m_renderCount = 0, m_angleMapRender = ~std::size_t(0);
    std::vector<double> m_meanBrdf;  // B for probe(), rebuilt when m_tablesVersion moves on
    std::size_t m_tablesVersion = 0, m_meanBrdfVersion = ~std::size_t(0);
    ParamsOrigin m_origin = ParamsOrigin::Defaults;
    ParamsOrigin m_openedOrigin = ParamsOrigin::Defaults;
    std::filesystem::path m_paramsFile;
    std::string m_paramsNote;
    double m_lastFitMs = 0.0;
    bool m_autoExposure = true;

    Image m_frame;
    CameraPose m_renderedPose;
    int m_viewW = 0, m_viewH = 0;
    CompareMode m_renderedCompare = CompareMode::Off;  // what the targets hold
    std::string m_lastError;
    mutable FrameTimes m_times;  // timing only; written by the const table computation
};

}  // namespace anicoat
