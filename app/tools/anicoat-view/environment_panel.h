// The viewer's environment panel: environment choice, rotation, intensity, background, ground,
// clear coat and tone curve, and alt+drag to turn the environment. While the view moves (a drag
// or an active widget) the environment is cut into few lights; once it is still, each frame
// renders again with 4× as many until the chosen count (docs/viewer.md).
#pragma once

#include <memory>
#include <string>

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
    bool draw(ShadingSettings& settings, const Mesh& mesh, ToneCurve& toneCurve, bool interactive, std::string& error);

    // Lights while the view moves and once it is still.
    static constexpr int kMovingLights = 4;

private:
    int m_choice = 0;  // 0: off, else environmentNames()[m_choice − 1]
    std::shared_ptr<const EnvironmentMap> m_env;
    float m_rotationDeg = 0.0f, m_intensity = 1.0f;
    int m_background = 2;  // BackgroundMode
    bool m_ground = true, m_coat = false;
    int m_tone = 1;        // ToneCurve
    int m_lights = 64;
    int m_lightsNow = 0;   // lights in the settings now
    double m_pointIntensity = -1.0;  // the point light's intensity before the environment took over
    bool m_applied = false;
};

}  // namespace anicoat
