#include "environment_panel.h"

#include <algorithm>
#include <cmath>

#include <imgui.h>

#include "anicoat/app/scene.h"
#include "anicoat/core/geometry/angles.h"

namespace anicoat {

bool EnvironmentPanel::draw(ShadingSettings& s, const Mesh& mesh, ToneCurve& toneCurve, bool interactive,
                            bool sceneChanged, std::string& error) {
    bool changed = drawControls(error);
    toneCurve = m_env ? static_cast<ToneCurve>(m_tone) : ToneCurve::Clip;
    if (turnByDrag()) changed = true;
    const ImGuiIO& io = ImGui::GetIO();
    const bool moving = interactive || (m_env && io.KeyAlt && ImGui::IsMouseDown(ImGuiMouseButton_Left));
    // Progressive refinement: while moving, kMovingLights median-cut lights and the smooth
    // remainder; once still, each frame renders the next batch of environmentLightBatches
    // (kBatchLights lights each, drawn from the cut into the chosen count) and the renderer folds
    // it into the running mean, which after the last batch is the render with all the lights.
    m_accumulation = -1;
    // ViewerSession::setMesh resets the settings: apply again whenever they lost the environment.
    const bool lost = m_env && s.environment != m_env;
    if (!m_env) {
        clearEnvironment(s);
        m_applied = true;
        return changed;
    }
    const bool restart = changed || sceneChanged || moving || lost || !m_applied;
    if (!restart && !m_pending) return false;  // converged
    // Held still while a widget is active: the moving frame is already shown.
    if (restart && !changed && !sceneChanged && !lost && m_applied && m_showingMoving) return false;
    applyEnvironment(s, mesh, changed, lost);
    chooseLights(s, restart);
    m_applied = true;
    return true;
}

bool EnvironmentPanel::drawControls(std::string& error) {
    bool changed = false;
    const std::vector<std::string> names = environmentNames();
    if (!ImGui::CollapsingHeader("Environment", ImGuiTreeNodeFlags_DefaultOpen)) return false;
    const char* current = m_choice == 0 ? "off (point light)" : names[static_cast<std::size_t>(m_choice - 1)].c_str();
    if (ImGui::BeginCombo("environment", current)) {
        for (int i = 0; i <= static_cast<int>(names.size()); ++i) {
            const char* label = i == 0 ? "off (point light)" : names[static_cast<std::size_t>(i - 1)].c_str();
            if (ImGui::Selectable(label, i == m_choice) && i != m_choice) {
                try {
                    m_env = i == 0 ? nullptr : loadEnvironment(names[static_cast<std::size_t>(i - 1)]);
                    m_choice = i;
                    changed = true;
                } catch (const std::exception& e) {
                    error = e.what();
                }
            }
        }
        ImGui::EndCombo();
    }
    if (m_env) {
        changed |= ImGui::SliderFloat("rotation deg", &m_rotationDeg, -180.0f, 180.0f, "%.1f");
        changed |=
            ImGui::SliderFloat("env intensity", &m_intensity, 0.01f, 100.0f, "%.2f", ImGuiSliderFlags_Logarithmic);
        const char* backgrounds[] = {"colour", "environment", "blurred"};
        changed |= ImGui::Combo("background", &m_background, backgrounds, 3);
        changed |= ImGui::Checkbox("ground", &m_ground);
        ImGui::SameLine();
        changed |= ImGui::Checkbox("clear coat", &m_coat);
        changed |= ImGui::SliderInt("lights", &m_lights, 1, 1024, "%d", ImGuiSliderFlags_Logarithmic);
        ImGui::TextDisabled("alt+drag: turn the environment; %d lights + the smooth rest while moving", kMovingLights);
        if (!m_batches.empty())
            ImGui::TextDisabled("refined: %d of %d batches of %d lights", std::max(m_next, 0),
                                static_cast<int>(m_batches.size()), std::min(kBatchLights, m_lights));
    }
    const char* tones[] = {"clip", "ACES", "AgX"};
    ImGui::Combo("tone curve", &m_tone, tones, 3);
    return changed;
}

bool EnvironmentPanel::turnByDrag() {
    // Alt + left drag outside the panel turns the environment (0.3° per pixel, as the orbit).
    const ImGuiIO& io = ImGui::GetIO();
    if (m_env && io.KeyAlt && ImGui::IsMouseDown(ImGuiMouseButton_Left) && !io.WantCaptureMouse &&
        io.MouseDelta.x != 0.0f) {
        m_rotationDeg = std::remainder(m_rotationDeg + 0.3f * io.MouseDelta.x, 360.0f);
        return true;
    }
    return false;
}

// No environment: the point light gets its intensity back and the environment's lights, coat,
// background and ground leave the settings.
void EnvironmentPanel::clearEnvironment(ShadingSettings& s) {
    m_next = 0;
    m_pending = false;
    m_showingMoving = false;
    if (s.environment || !s.lights.empty()) {
        s.environment.reset();
        s.lights.clear();
        s.lightRemainder = {};
        s.coat.enabled = false;
        s.backgroundMode = BackgroundMode::Colour;
        s.ground.enabled = false;
        if (m_pointIntensity >= 0.0) s.light.intensity = m_pointIntensity;
        m_pointIntensity = -1.0;
    }
}

// The map and the panel's choices into the settings (the point light off while the environment
// lights the scene); the map's SH and moving lights again after a change.
void EnvironmentPanel::applyEnvironment(ShadingSettings& s, const Mesh& mesh, bool changed, bool lost) {
    if (m_pointIntensity < 0.0 || s.environment != m_env) {
        if (s.light.intensity > 0.0) m_pointIntensity = s.light.intensity;
        s.light.intensity = 0.0;
    }
    s.environment = m_env;
    s.environmentRotationDeg = m_rotationDeg;
    s.environmentIntensity = m_intensity;
    s.coat.enabled = m_coat;
    s.backgroundMode = static_cast<BackgroundMode>(m_background);
    s.ground = groundUnder(mesh);
    s.ground.enabled = m_ground;
    const double rot = degToRad(m_rotationDeg);
    if (changed || lost || !m_applied || m_batchLights != m_lights) {
        // The map's SH once per change; the batches only when a still view needs them (a
        // rotation drag changes the scene every frame).
        m_envSh = environmentSh(*m_env, rot, m_intensity);
        m_moving = environmentLights(*m_env, std::min(kMovingLights, m_lights), rot, m_intensity);
        m_batches.clear();
        m_batchLights = m_lights;
    }
}

// The map's SH less that of `lights`: what the smooth remainder adds to them.
ShCoefficients EnvironmentPanel::remainderOf(const std::vector<DirectionalLight>& lights) const {
    ShCoefficients r = m_envSh;
    const ShCoefficients l = lightsSh(lights);
    for (std::size_t k = 0; k < r.size(); ++k) r[k] -= l[k];
    return r;
}

// This frame's lights: the moving set after a change, else the next refinement batch.
void EnvironmentPanel::chooseLights(ShadingSettings& s, bool restart) {
    if (restart) {
        // The first frame after any change: few lights, plain; refinement starts on the next.
        s.lights = m_moving;
        s.lightRemainder = remainderOf(m_moving);
        m_next = 0;
        m_pending = true;
        m_showingMoving = true;
    } else {
        m_showingMoving = false;
        if (m_batches.empty()) {
            m_batches = environmentLightBatches(*m_env, std::min(kBatchLights, m_lights), m_lights,
                                                degToRad(m_rotationDeg), m_intensity);
            m_batchRemainders.clear();
            for (const auto& b : m_batches) m_batchRemainders.push_back(remainderOf(b));
        }
        s.lights = m_batches[static_cast<std::size_t>(m_next)];
        s.lightRemainder = m_batchRemainders[static_cast<std::size_t>(m_next)];
        m_accumulation = m_next++;
        m_pending = m_next < static_cast<int>(m_batches.size());
    }
}

}  // namespace anicoat
