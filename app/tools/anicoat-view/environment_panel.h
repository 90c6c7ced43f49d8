// The viewer's environment panel: environment choice, rotation, intensity, background, ground,
// clear coat and tone curve, and alt+drag to turn the environment. While the view moves (a drag
// or an active widget) the environment is cut into few lights plus its smooth remainder; once it
// is still, each frame adds one batch of lights to a running mean until it holds the chosen
// count (progressive refinement, docs/viewer.md).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "anicoat/core/shading/environment.h"
#include "anicoat/core/geometry/mesh.h"
#include "anicoat/core/shading/shading.h"

namespace anicoat {

class EnvironmentPanel {
public:
    // Draws the "Environment" section into the current ImGui window and applies it to
    // `settings` (lights, map, coat, background, ground) and `toneCurve`. Returns true when the
    // scene must be rendered again; a map that fails to load leaves the previous one and sets
    // `error`.
    // `sceneChanged`: something else changed the image this frame (refinement starts again).
    bool draw(ShadingSettings& settings, const Mesh& mesh, ToneCurve& toneCurve, bool interactive, bool sceneChanged,
              std::string& error);
    // The index of this frame's render in the running mean (ViewerSession::setAccumulation), or
    // -1 for a plain render.
    int accumulation() const { return m_accumulation; }
    // True while batches remain: the window keeps rendering instead of waiting for events.
    bool refining() const { return m_env && m_pending; }

    // Lights while the view moves, and per refinement batch.
    static constexpr int kMovingLights = 1;
    static constexpr int kBatchLights = 16;

private:
    // draw's steps.
    bool drawControls(std::string& error);  // the section's widgets; true when one changed
    bool turnByDrag();                      // alt+drag outside the panel; true when it turned
    void clearEnvironment(ShadingSettings& s);
    void applyEnvironment(ShadingSettings& s, const Mesh& mesh, bool changed, bool lost);
    void chooseLights(ShadingSettings& s, bool restart);
    ShCoefficients remainderOf(const std::vector<DirectionalLight>& lights) const;

    int m_choice = 0;  // 0: off, else environmentNames()[m_choice − 1]
    std::shared_ptr<const EnvironmentMap> m_env;
    float m_rotationDeg = 0.0f, m_intensity = 1.0f;
    int m_background = 2;  // BackgroundMode
    bool m_ground = true, m_coat = false;
    int m_tone = 1;  // ToneCurve
    int m_lights = 64;
    std::vector<std::vector<DirectionalLight>> m_batches;  // environmentLightBatches
    std::vector<ShCoefficients> m_batchRemainders;
    std::vector<DirectionalLight> m_moving;
    ShCoefficients m_envSh{};      // environmentSh of the map as set
    bool m_pending = false;        // batches remain to be rendered
    bool m_showingMoving = false;  // the last render was the moving frame
    int m_batchLights = 0;         // the count the batches were cut for
    int m_next = 0;                // the next batch to render
    int m_accumulation = -1;
    double m_pointIntensity = -1.0;  // the point light's intensity before the environment took over
    bool m_applied = false;
};

}  // namespace anicoat
