#include "viewer_app.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <exception>
#include <memory>

#define GLFW_INCLUDE_NONE
#include <GL/gl.h>
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_stdlib.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include "anicoat/core/angles.h"
#include "anicoat/core/error.h"
#include "anicoat/core/image_io.h"
#include "alignment_panel.h"
#include "view_script.h"
#include "viewer_session.h"

namespace anicoat {

void ViewerOptions::validate() const {
    if (width < 64 || width > 16384 || height < 64 || height > 16384)
        throw ValueError("--size " + std::to_string(width) + "x" + std::to_string(height) +
                         " must be within 64x64 .. 16384x16384");
    if (!mode.empty()) parseRenderMode(mode);
}

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

constexpr std::array<RenderMode, 5> kModes = {RenderMode::Reference, RenderMode::Isotropic, RenderMode::Shift,
                                              RenderMode::Parametric, RenderMode::Weighting};

std::string g_glfwError;
void onGlfwError(int code, const char* text) { g_glfwError = "GLFW error " + std::to_string(code) + ": " + text; }

class ViewerApp {
public:
    explicit ViewerApp(const ViewerOptions& options) : m_options(options) {}
    ~ViewerApp() { shutdown(); }
    int run();

private:
    bool init();
    void shutdown();
    void frame();
    void handleInput();
    void handleDrops();
    void drawPanel();
    void stepScript();
    void applyAction(const ScriptAction& a);
    void updateView();
    bool ensureFullFrame();  // re-renders at the window's size when the last frame was reduced
    void writeWindowShot(const std::string& path, int width, int height);
    // Runs an operation that may throw; its message goes to the panel (and stderr in scripts).
    template <class F>
    bool attempt(const std::string& what, F&& f);
    void openCoating(const std::filesystem::path& dir);
    void saveRecent();

    ViewerOptions m_options;
    GLFWwindow* m_window = nullptr;
    bool m_imgui = false;
    std::unique_ptr<ViewerSession> m_session;
    InteractiveResolution m_interactive;
    bool m_reduced = false;      // the last frame was rendered below the window's size
    bool m_dirty = true;         // re-render the scene (exposure is applied when presenting)
    int m_viewW = 0, m_viewH = 0;

    std::string m_error;
    std::string m_status;
    RecentList m_recent;
    std::filesystem::path m_recentFile;
    std::string m_folderField;
    std::string m_gltfField;
    AlignmentPanel m_alignmentPanel;
    std::string m_paramsField = "params.json";
    std::string m_shotField = "anicoat-view.png";
    std::deque<std::string> m_drops;
    std::string m_windowShot;  // write the window's pixels at the end of this frame
    std::string m_title;       // coating name in the window title

    std::vector<ScriptAction> m_script;
    std::size_t m_scriptPos = 0;
    long m_waitFrames = 0;
    bool m_quit = false;
    bool m_failed = false;

    // Mouse drags.
    bool m_dragging = false;
    double m_lastX = 0.0, m_lastY = 0.0;
    // Params when a slider drag began: the whole drag is one undo step.
    std::optional<AnisoModelParams> m_dragStart;

    double m_frameMs = 0.0;      // last whole frame, UI included
    double m_otherMs = 0.0;      // of the last frame that rendered the view: all but the render
    bool m_renderedThisFrame = false;
    double m_viewMs = 0.0;       // last scene update: tables + render
};

template <class F>
bool ViewerApp::attempt(const std::string& what, F&& f) {
    try {
        f();
        return true;
    } catch (const std::exception& e) {
        m_error = what + ": " + e.what();
        m_failed = true;
        if (m_options.script) std::fprintf(stderr, "anicoat-view: %s\n", m_error.c_str());
        return false;
    }
}

bool ViewerApp::init() {
    glfwSetErrorCallback(onGlfwError);
    if (!glfwInit()) {
        std::fprintf(stderr, "anicoat-view: cannot initialise GLFW (%s); is a display available?\n", g_glfwError.c_str());
        return false;
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    m_window = glfwCreateWindow(m_options.width, m_options.height, "anicoat-view", nullptr, nullptr);
    if (!m_window) {
        std::fprintf(stderr, "anicoat-view: cannot open an OpenGL 3.3 core-profile window (%s)\n", g_glfwError.c_str());
        return false;
    }
    glfwMakeContextCurrent(m_window);
    // Scripts run as fast as they can; interactively the swap follows the display.
    glfwSwapInterval(m_options.script ? 0 : 1);
    glfwSetWindowUserPointer(m_window, this);
    glfwSetDropCallback(m_window, [](GLFWwindow* w, int count, const char** paths) {
        auto* self = static_cast<ViewerApp*>(glfwGetWindowUserPointer(w));
        for (int i = 0; i < count; ++i) self->m_drops.emplace_back(paths[i]);
    });

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // never write imgui.ini into the working directory
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(m_window, true);
    ImGui_ImplOpenGL3_Init("#version 330 core");
    m_imgui = true;

    try {
        m_session = std::make_unique<ViewerSession>(glfwGetProcAddress);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "anicoat-view: cannot start the renderer: %s\n", e.what());
        return false;
    }
    if (m_options.persistRecent) {
        m_recentFile = defaultRecentFile();
        if (!m_recentFile.empty()) m_recent.load(m_recentFile);
    }
    if (m_options.mesh != "sphere") attempt("mesh " + m_options.mesh, [&] { m_session->setMesh(m_options.mesh); });
    for (std::size_t i = 0; i < m_options.coatings.size(); ++i) {
        const auto& dir = m_options.coatings[i];
        attempt("open " + dir.string(), [&] {
            m_session->openCoating(dir, i == 0 ? m_options.params : std::nullopt);
            m_recent.add(dir);
            m_folderField = dir.string();
        });
    }
    if (!m_options.mode.empty())
        attempt("mode " + m_options.mode, [&] { m_session->setMode(parseRenderMode(m_options.mode)); });
    saveRecent();
    return true;
}

void ViewerApp::shutdown() {
    if (m_window) glfwMakeContextCurrent(m_window);
    m_session.reset();  // the renderer frees its GL objects in this context
    if (m_imgui) {
        ImGui_ImplOpenGL3_Shutdown();
        ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
        m_imgui = false;
    }
    if (m_window) glfwDestroyWindow(m_window);
    m_window = nullptr;
    glfwTerminate();
}

void ViewerApp::saveRecent() {
    if (m_recentFile.empty() || m_options.script) return;  // scripts leave the user's list alone
    try {
        m_recent.save(m_recentFile);
    } catch (const std::exception& e) {
        m_status = std::string("recent list not saved: ") + e.what();
    }
}

void ViewerApp::openCoating(const std::filesystem::path& dir) {
    if (attempt("open " + dir.string(), [&] { m_session->openCoating(dir); })) {
        m_recent.add(dir);
        saveRecent();
        m_folderField = dir.string();
        m_error.clear();
        m_status = "opened " + dir.string();
        m_dirty = true;
    }
}

int ViewerApp::run() {
    if (m_options.script) {
        try {
            m_script = loadScript(*m_options.script);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "anicoat-view: %s\n", e.what());
            return 1;
        }
    }
    if (!init()) return 1;
    while (!glfwWindowShouldClose(m_window) && !m_quit) frame();
    return m_failed && m_options.script ? 1 : 0;
}

void ViewerApp::frame() {
    // Idle interactive sessions sleep until an event instead of spinning the two cores.
    if (!m_options.script && !m_dirty && !m_dragging)
        glfwWaitEventsTimeout(0.25);
    else
        glfwPollEvents();
    const auto t0 = Clock::now();  // the readout is the frame's work, not the wait for events
    handleDrops();

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();

    handleInput();
    if (m_options.script) stepScript();
    if (!m_options.hidePanel) drawPanel();
    updateView();

    int fbW = 0, fbH = 0;
    glfwGetFramebufferSize(m_window, &fbW, &fbH);
    ImGui::Render();
    glViewport(0, 0, fbW, fbH);
    glClearColor(0.03f, 0.03f, 0.035f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    // The view goes straight from the renderer's float targets to the window (exposure, sRGB,
    // split or difference on the GPU); a reduced frame during a drag is scaled up.
    if (m_session->hasCoating() && fbW > 1 && fbH > 0) m_session->present(0, fbW, fbH);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (!m_windowShot.empty()) {
        writeWindowShot(m_windowShot, fbW, fbH);
        m_windowShot.clear();
    }
    glfwSwapBuffers(m_window);
    m_frameMs = msSince(t0);
    if (m_renderedThisFrame) m_otherMs = std::max(0.0, m_frameMs - m_session->frameTimes().renderMs);
    m_renderedThisFrame = false;
    if (m_session->coating() && m_session->coating()->name != m_title) {
        m_title = m_session->coating()->name;
        glfwSetWindowTitle(m_window, ("anicoat-view: " + m_title).c_str());
    }
}

void ViewerApp::handleDrops() {
    while (!m_drops.empty()) {
        const std::filesystem::path p = m_drops.front();
        m_drops.pop_front();
        std::error_code ec;
        const std::string ext = p.extension().string();
        if (std::filesystem::is_directory(p, ec)) {
            openCoating(p);
        } else if (ext == ".gltf" || ext == ".glb") {
            if (attempt("mesh " + p.string(), [&] { m_session->setMesh(p.string()); })) {
                m_gltfField = p.string();
                m_dirty = true;
            }
        } else if (ext == ".json") {
            if (attempt("load params " + p.string(), [&] { m_session->loadParams(p); })) m_dirty = true;
        } else {
            attempt("drop " + p.string(),
                    [] { throw ValueError("not a coating folder, a .gltf/.glb mesh or a params .json"); });
        }
    }
}

void ViewerApp::handleInput() {
    ImGuiIO& io = ImGui::GetIO();
    double x = 0.0, y = 0.0;
    glfwGetCursorPos(m_window, &x, &y);
    const bool left = glfwGetMouseButton(m_window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
    const bool right = glfwGetMouseButton(m_window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ||
                       glfwGetMouseButton(m_window, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
    if (!left && !right) {
        m_dragging = false;
    } else if (!m_dragging && !io.WantCaptureMouse) {
        m_dragging = true;
        m_lastX = x;
        m_lastY = y;
    }
    if (m_dragging) {
        const double dx = x - m_lastX, dy = y - m_lastY;
        m_lastX = x;
        m_lastY = y;
        if (dx != 0.0 || dy != 0.0) {
            int winH = 1;
            glfwGetWindowSize(m_window, nullptr, &winH);
            // 0.3°/pixel: a drag across a 1200-pixel window turns the view once around.
            const bool shift = glfwGetKey(m_window, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS ||
                               glfwGetKey(m_window, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS;
            if (left && shift) {
                auto& light = m_session->settings().light;
                light.position = orbitPoint(light.position, m_session->camera().target(), -0.3 * dx, 0.3 * dy);
            } else if (left) {
                m_session->camera().orbit(-0.3 * dx, 0.3 * dy);
            } else {
                m_session->camera().pan(dx / std::max(winH, 1), dy / std::max(winH, 1));
            }
            m_dirty = true;
        }
    }
    if (!io.WantCaptureMouse && io.MouseWheel != 0.0f) {
        m_session->camera().zoom(std::pow(0.9, io.MouseWheel));
        m_dirty = true;
    }
    if (!io.WantCaptureKeyboard) {
        if (ImGui::IsKeyPressed(GLFW_KEY_F, false)) {
            m_session->fitCamera();
            m_dirty = true;
        }
        if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_Z, false)) {
            if (attempt("undo", [&] { m_session->undo(); })) m_dirty = true;
        }
    }
}

void ViewerApp::stepScript() {
    if (m_waitFrames > 0) {
        --m_waitFrames;
        m_dirty = true;  // "wait N" renders N real frames
        return;
    }
    if (m_scriptPos >= m_script.size()) {
        m_quit = true;
        return;
    }
    // Everything up to the next wait or screenshot happens in this frame, so a screenshot sees
    // the state its preceding lines set.
    while (m_scriptPos < m_script.size() && m_waitFrames == 0 && !m_quit) {
        const ScriptAction& a = m_script[m_scriptPos++];
        applyAction(a);
        if (a.verb == ScriptVerb::Screenshot || a.verb == ScriptVerb::Wait || a.verb == ScriptVerb::WindowShot) break;
    }
}

void ViewerApp::applyAction(const ScriptAction& a) {
    const std::string where = m_options.script->string() + ":" + std::to_string(a.line) + ": " + a.text;
    ViewerSession& s = *m_session;
    switch (a.verb) {
    case ScriptVerb::Open:
        if (attempt(where, [&] { s.openCoating(a.args[0]); })) {
            m_recent.add(a.args[0]);
            m_folderField = a.args[0];
        }
        break;
    case ScriptVerb::Drop:
        m_drops.push_back(a.args[0]);
        handleDrops();
        break;
    case ScriptVerb::Mesh:
        attempt(where, [&] { s.setMesh(a.args[0]); });
        break;
    case ScriptVerb::Mode:
        attempt(where, [&] { s.setMode(parseRenderMode(a.args[0])); });
        break;
    case ScriptVerb::Compare:
        attempt(where, [&] {
            if (a.args[0] == "off")
                s.setCompare(CompareMode::Off, s.compareMode());
            else
                s.setCompare(a.args[0] == "side" ? CompareMode::SideBySide : CompareMode::Difference,
                             parseRenderMode(a.args[1]));
        });
        break;
    case ScriptVerb::Light:
        attempt(where, [&] {
            PointLight l = s.settings().light;
            l.position = {a.numbers[0], a.numbers[1], a.numbers[2]};
            if (a.numbers.size() == 4) l.intensity = a.numbers[3];
            l.validate();
            s.settings().light = l;
        });
        break;
    case ScriptVerb::Exposure:
        s.exposureEv = a.numbers[0];
        break;
    case ScriptVerb::Edit:
        attempt(where, [&] { s.editParam(a.args[0], a.args[1]); });
        break;
    case ScriptVerb::Alignment:
        s.settings().alignmentDeg = a.numbers[0];
        break;
    case ScriptVerb::Source:
        attempt(where, [&] {
            AnisotropySource src;
            if (a.args[0] == "own") {
                src.kind = AnisotropySource::Kind::Own;
            } else if (a.args[0] == "model") {
                src.kind = AnisotropySource::Kind::Model;
            } else {
                src.kind = AnisotropySource::Kind::Coating;
                src.coating = static_cast<std::size_t>(a.numbers[0]) - 1;
            }
            s.setAnisotropySource(src);
        });
        break;
    case ScriptVerb::Camera:
        if (a.args[0] == "orbit") s.camera().orbit(a.numbers[0], a.numbers[1]);
        if (a.args[0] == "zoom") s.camera().zoom(a.numbers[0]);
        if (a.args[0] == "pan") s.camera().pan(a.numbers[0], a.numbers[1]);
        if (a.args[0] == "fit") s.fitCamera();
        break;
    case ScriptVerb::Undo:
        attempt(where, [&] {
            if (!s.undo()) throw ValueError("nothing to undo");
        });
        break;
    case ScriptVerb::Reset:
        attempt(where, [&] { s.resetParams(); });
        break;
    case ScriptVerb::SaveParams:
        attempt(where, [&] { s.saveParams(a.args[0]); });
        break;
    case ScriptVerb::LoadParams:
        attempt(where, [&] { s.loadParams(a.args[0]); });
        break;
    case ScriptVerb::Wait:
        m_waitFrames = static_cast<long>(a.numbers[0]);
        break;
    case ScriptVerb::Screenshot:
        updateView();
        attempt(where, [&] {
            if (!s.lastError().empty()) throw Error("the view did not render: " + s.lastError());
            s.screenshot(a.args[0]);
        });
        break;
    case ScriptVerb::WindowShot:
        m_windowShot = a.args[0];
        break;
    case ScriptVerb::Quit:
        m_quit = true;
        break;
    }
    m_dirty = true;
}

void ViewerApp::updateView() {
    int fbW = 0, fbH = 0;
    glfwGetFramebufferSize(m_window, &fbW, &fbH);
    if (fbW != m_viewW || fbH != m_viewH) {
        m_viewW = fbW;
        m_viewH = fbH;
        m_dirty = true;
    }
    // Scripts always render at full size: their screenshots are the test's evidence.
    const bool interactive = !m_options.script && (m_dragging || ImGui::IsAnyItemActive());
    if (!interactive && m_reduced) m_dirty = true;  // the drag ended: one frame at full size
    if (!m_dirty) return;
    const auto t0 = Clock::now();
    if (m_session->hasCoating() && fbW > 1 && fbH > 0) {
        const int w = interactive ? m_interactive.apply(fbW) : fbW;
        const int h = interactive ? m_interactive.apply(fbH) : fbH;
        if (m_session->renderViews(w, h, interactive)) {
            // The rest of a reduced frame (edit, display, UI), from the last one that rendered.
            if (interactive) m_interactive.update(m_session->frameTimes().renderMs, m_otherMs);
            m_renderedThisFrame = true;
            m_reduced = w != fbW || h != fbH;
        } else {
            m_error = "render: " + m_session->lastError();
        }
    }
    m_dirty = false;
    m_viewMs = msSince(t0) + m_session->frameTimes().tablesMs;
}

bool ViewerApp::ensureFullFrame() {
    if (!m_reduced) return true;
    if (!m_session->renderViews(m_viewW, m_viewH)) return false;
    m_reduced = false;
    return true;
}

void ViewerApp::writeWindowShot(const std::string& path, int width, int height) {
    // The back buffer as it is about to be shown: what the display path (present) and the panel
    // put there. 8-bit display values, rows flipped to top-to-bottom.
    std::vector<std::uint8_t> rgb(static_cast<std::size_t>(width) * height * 3);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadBuffer(GL_BACK);
    glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, rgb.data());
    Image img(width, height, 3);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            for (int c = 0; c < 3; ++c)
                img.at(x, y, c) = rgb[(static_cast<std::size_t>(height - 1 - y) * width + x) * 3 + c] / 255.0f;
    attempt("window-shot " + path, [&] { writePng8(path, img); });
}

// One slider of the model panel in display units (degrees for angles); a drag is one undo step.
struct ParamSlider {
    std::size_t index;
    const char* label;
    double lo, hi;  // display units
};

void ViewerApp::drawPanel() {
    ViewerSession& s = *m_session;
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(420, 0), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowBgAlpha(0.85f);
    ImGui::Begin("anicoat");
    ImGui::PushItemWidth(-ImGui::GetFontSize() * 9.0f);  // room for the labels on the right

    if (!m_error.empty()) {
        ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.4f, 1.0f));
        ImGui::TextWrapped("%s", m_error.c_str());
        ImGui::PopStyleColor();
        if (ImGui::SmallButton("dismiss")) m_error.clear();
    }
    if (!m_status.empty()) ImGui::TextDisabled("%s", m_status.c_str());
    ImGui::Text("frame %.1f ms  view %.1f ms (tables %.2f, render %.1f)", m_frameMs, m_viewMs, s.frameTimes().tablesMs,
                s.frameTimes().renderMs);
    if (m_reduced) ImGui::TextDisabled("dragging: rendering at %d%% of the window", int(m_interactive.scale * 100 + 0.5));

    if (ImGui::CollapsingHeader("Coating", ImGuiTreeNodeFlags_DefaultOpen)) {
        ImGui::InputText("folder", &m_folderField);
        ImGui::SameLine();
        if (ImGui::Button("Open") && !m_folderField.empty()) openCoating(m_folderField);
        if (!m_recent.items().empty() && ImGui::BeginCombo("recent", "open a recent coating")) {
            std::string chosen;
            for (const auto& r : m_recent.items())
                if (ImGui::Selectable(r.c_str())) chosen = r;
            ImGui::EndCombo();
            if (!chosen.empty()) openCoating(chosen);
        }
        ImGui::TextDisabled("or drop a coating folder, a .gltf or a params .json on the window");
        if (s.hasCoating() && ImGui::TreeNode("summary")) {
            ImGui::TextUnformatted(s.coatingSummary().c_str());
            ImGui::TreePop();
        }
        if (ImGui::TreeNode("OpenGL")) {
            const RendererLimits& l = s.renderer().limits();
            ImGui::Text("%s, %s", l.renderer.c_str(), l.version.c_str());
            ImGui::Text("max array layers %d, max texture size %d", l.maxArrayLayers, l.maxTextureSize);
            for (const auto& line : s.renderer().shaderLog()) ImGui::TextUnformatted(line.c_str());
            ImGui::TreePop();
        }
    }

    if (ImGui::CollapsingHeader("Scene", ImGuiTreeNodeFlags_DefaultOpen)) {
        const std::string& mesh = s.meshName();
        if (ImGui::RadioButton("sphere", mesh == "sphere") && mesh != "sphere")
            if (attempt("mesh sphere", [&] { s.setMesh("sphere"); })) m_dirty = true;
        ImGui::SameLine();
        if (ImGui::RadioButton("car", mesh == "car") && mesh != "car")
            if (attempt("mesh car", [&] { s.setMesh("car"); })) m_dirty = true;
        ImGui::InputText("glTF", &m_gltfField);
        ImGui::SameLine();
        if (ImGui::Button("Load") && !m_gltfField.empty())
            if (attempt("mesh " + m_gltfField, [&] { s.setMesh(m_gltfField); })) m_dirty = true;
        if (ImGui::Button("Fit view (F)")) {
            s.fitCamera();
            m_dirty = true;
        }
        ImGui::TextDisabled("drag: orbit, right/middle drag: pan, wheel: zoom, shift+drag: light");

        auto& light = s.settings().light;
        double pos[3] = {light.position.x, light.position.y, light.position.z};
        if (ImGui::InputScalarN("light", ImGuiDataType_Double, pos, 3, nullptr, nullptr, "%.2f")) {
            light.position = {pos[0], pos[1], pos[2]};
            m_dirty = true;
        }
        double lo = 0.0, hi = 1000.0;
        if (ImGui::SliderScalar("intensity", ImGuiDataType_Double, &light.intensity, &lo, &hi, "%.1f",
                                ImGuiSliderFlags_Logarithmic))
            m_dirty = true;
        double elo = -10.0, ehi = 10.0;
        ImGui::SliderScalar("exposure EV", ImGuiDataType_Double, &s.exposureEv, &elo, &ehi, "%.2f");
        double alo = -180.0, ahi = 180.0;
        if (ImGui::SliderScalar("alignment deg", ImGuiDataType_Double, &s.settings().alignmentDeg, &alo, &ahi, "%.1f"))
            m_dirty = true;
        double mlo = 1e-3, mhi = 10.0;
        if (ImGui::SliderScalar("metres / unit", ImGuiDataType_Double, &s.settings().metresPerUnit, &mlo, &mhi, "%.3f",
                                ImGuiSliderFlags_Logarithmic))
            m_dirty = true;
    }

    if (m_alignmentPanel.draw(s.settings(), s.mesh(), s.renderer().settings().camera,
                              static_cast<int>(ImGui::GetIO().DisplaySize.x), static_cast<int>(ImGui::GetIO().DisplaySize.y)))
        m_dirty = true;

    if (ImGui::CollapsingHeader("Mode", ImGuiTreeNodeFlags_DefaultOpen)) {
        auto modeCombo = [&](const char* label, RenderMode current, auto&& onPick) {
            if (ImGui::BeginCombo(label, renderModeName(current))) {
                for (RenderMode m : kModes) {
                    ImGui::BeginDisabled(!s.modeAvailable(m));
                    if (ImGui::Selectable(renderModeName(m), m == current)) onPick(m);
                    ImGui::EndDisabled();
                }
                ImGui::EndCombo();
            }
        };
        modeCombo("mode", s.mode(), [&](RenderMode m) {
            if (attempt("mode", [&] { s.setMode(m); })) m_dirty = true;
        });
        const char* compareNames[] = {"off", "side by side", "difference x3"};
        int cmp = static_cast<int>(s.compare());
        if (ImGui::Combo("compare", &cmp, compareNames, 3))
            if (attempt("compare", [&] { s.setCompare(static_cast<CompareMode>(cmp), s.compareMode()); })) m_dirty = true;
        if (s.compare() != CompareMode::Off)
            modeCombo("against", s.compareMode(), [&](RenderMode m) {
                if (attempt("compare", [&] { s.setCompare(s.compare(), m); })) m_dirty = true;
            });

        // Anisotropy source of the shift and weighting modes (transfer, Filip et al. 2021, Sec. 8.4).
        const AnisotropySource& src = s.anisotropySource();
        std::string current = src.kind == AnisotropySource::Kind::Own     ? "own slice"
                              : src.kind == AnisotropySource::Kind::Model ? "model params"
                                                                          : "from " + s.sources()[src.coating].name;
        if (ImGui::BeginCombo("anisotropy", current.c_str())) {
            std::optional<AnisotropySource> pick;
            if (ImGui::Selectable("own slice")) pick = AnisotropySource{AnisotropySource::Kind::Own, 0};
            if (ImGui::Selectable("model params")) pick = AnisotropySource{AnisotropySource::Kind::Model, 0};
            for (std::size_t i = 0; i < s.sources().size(); ++i) {
                const std::string label = "from " + s.sources()[i].name + "##" + std::to_string(i);
                if (ImGui::Selectable(label.c_str())) pick = AnisotropySource{AnisotropySource::Kind::Coating, i};
            }
            ImGui::EndCombo();
            if (pick && attempt("anisotropy source", [&] { s.setAnisotropySource(*pick); })) m_dirty = true;
        }
    }

    if (ImGui::CollapsingHeader("Anisotropy model", ImGuiTreeNodeFlags_DefaultOpen) && s.hasCoating()) {
        AnisoModelParams p = s.params();
        bool changed = false, committed = false;
        const char* lobes[] = {"gaussian", "cauchy", "student-t"};
        int lobe = static_cast<int>(p.lobe);
        if (ImGui::Combo("lobe", &lobe, lobes, 3)) {
            p.lobe = static_cast<LobeType>(lobe);
            committed = true;
        }
        if (ImGui::Checkbox("symmetric", &p.symmetric)) committed = true;
        AnisoParamBlock block = toBlock(p);
        bool anyActivated = false, anyReleased = false;
        for (std::size_t i = 0; i < kAnisoParamCount; ++i) {
            const ParamBound& b = kAnisoBounds[i];
            const bool azimuth = i == kMuPhi1 || i == kMuPhi2;
            const double scale = b.angle ? radToDeg(1.0) : 1.0;
            double v = block[i] * scale;
            double lo = azimuth ? 0.0 : b.lower * scale, hi = azimuth ? 360.0 : b.upper * scale;
            const std::string label = std::string(b.name) + (b.angle ? " deg" : (i == kW ? " 1/rad" : ""));
            if (ImGui::SliderScalar(label.c_str(), ImGuiDataType_Double, &v, &lo, &hi, "%.3f")) {
                block[i] = v / scale;
                changed = true;
            }
            anyActivated |= ImGui::IsItemActivated();
            anyReleased |= ImGui::IsItemDeactivatedAfterEdit();
        }
        if (p.lobe == LobeType::StudentT) {
            double lo = kNuLower, hi = kNuUpper;
            if (ImGui::SliderScalar("nu", ImGuiDataType_Double, &p.nu, &lo, &hi, "%.2f", ImGuiSliderFlags_Logarithmic))
                changed = true;
            anyActivated |= ImGui::IsItemActivated();
            anyReleased |= ImGui::IsItemDeactivatedAfterEdit();
        }
        if (anyActivated) m_dragStart = s.params();
        if (changed || committed) {
            fromBlock(block, p);
            // A drag records one undo step when released; combo and checkbox changes at once.
            if (attempt("edit", [&] { s.setParams(p, committed); })) m_dirty = true;
        }
        if (anyReleased && m_dragStart) {
            s.recordUndo(*m_dragStart);
            m_dragStart.reset();
        }
        // ρ_ref of the NJR15 remap (aniso_model.h): applied on Enter, as one undo step.
        double rhoRef = s.params().rhoRef;
        if (ImGui::InputDouble("rhoRef 1/sr", &rhoRef, 0.0, 0.0, "%.5g", ImGuiInputTextFlags_EnterReturnsTrue)) {
            AnisoModelParams q = s.params();
            q.rhoRef = rhoRef;
            if (attempt("edit rhoRef", [&] { s.setParams(q); })) m_dirty = true;
        }
        if (ImGui::Button("Reset"))
            if (attempt("reset", [&] { s.resetParams(); })) m_dirty = true;
        ImGui::SameLine();
        ImGui::BeginDisabled(s.history().empty());
        const std::string undoLabel = "Undo (" + std::to_string(s.history().size()) + ")";
        if (ImGui::Button(undoLabel.c_str()))
            if (attempt("undo", [&] { s.undo(); })) m_dirty = true;
        ImGui::EndDisabled();
        ImGui::InputText("params file", &m_paramsField);
        if (ImGui::Button("Save params") && !m_paramsField.empty())
            if (attempt("save params", [&] { s.saveParams(m_paramsField); })) m_status = "saved " + m_paramsField;
        ImGui::SameLine();
        if (ImGui::Button("Load params") && !m_paramsField.empty())
            if (attempt("load params", [&] { s.loadParams(m_paramsField); })) m_dirty = true;
    }

    if (ImGui::CollapsingHeader("Screenshot", ImGuiTreeNodeFlags_DefaultOpen)) {
        ImGui::InputText("file (.png/.exr)", &m_shotField);
        if (ImGui::Button("Save screenshot") && !m_shotField.empty())
            if (attempt("screenshot", [&] {
                    if (!ensureFullFrame()) throw Error("the view did not render: " + s.lastError());
                    s.screenshot(m_shotField);
                }))
                m_status = "wrote " + m_shotField;
        ImGui::TextDisabled("the 3D view only; EXR linear, PNG with exposure and sRGB");
    }
    ImGui::PopItemWidth();
    ImGui::End();
}

}  // namespace

int runViewer(const ViewerOptions& options) {
    options.validate();
    ViewerApp app(options);
    return app.run();
}

}  // namespace anicoat
