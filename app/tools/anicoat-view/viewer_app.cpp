#include "viewer_app.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>

#define GLFW_INCLUDE_NONE
#include <GL/gl.h>
#include <GLFW/glfw3.h>
#include <glm/geometric.hpp>
#include <imgui.h>
#include <imgui_stdlib.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/plot/plot.h"
#include "anicoat/view/slice_plots.h"
#include "environment_panel.h"
#include "alignment_panel.h"
#include "anicoat/view/view_script.h"
#include "anicoat/view/viewer_session.h"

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

// The panel's font: DejaVu Sans (Debian's fonts-dejavu-core, as the plots' font_freetype.cpp;
// $ANICOAT_FONT overrides) with Latin-1, Greek and the few symbols the panel writes (θh, φh, °,
// ×, ≤, –), since ImGui's built-in font has ASCII only. A missing or unreadable file leaves the
// built-in font and says so once on stderr.
constexpr float kPanelFontPx = 15.0f;
void loadPanelFont() {
    const char* env = std::getenv("ANICOAT_FONT");
    const std::string path = env && *env ? env : "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
    static const ImWchar kRanges[] = {
        0x0020, 0x00FF,                                  // Basic Latin and Latin-1 (°, ², ·, ×)
        0x0370, 0x03FF,                                  // Greek (θ, φ, σ, μ)
        0x2010, 0x2027,                                  // dashes, bullet, ellipsis
        0x2190, 0x2193,                                  // arrows
        0x2212, 0x2212, 0x2248, 0x2248, 0x2260, 0x2265,  // −, ≈, ≠, ≤, ≥
        0,
    };
    ImGuiIO& io = ImGui::GetIO();
    std::error_code ec;
    ImFont* font = nullptr;
    if (std::filesystem::is_regular_file(path, ec))
        font = io.Fonts->AddFontFromFileTTF(path.c_str(), kPanelFontPx, nullptr, kRanges);
    if (!font) {
        std::fprintf(stderr,
                     "anicoat-view: font %s not found or unreadable; using ImGui's built-in font (no θ, φ, °)\n",
                     path.c_str());
        io.Fonts->Clear();
        io.Fonts->AddFontDefault();
    }
}

std::string g_glfwError;
void onGlfwError(int code, const char* text) { g_glfwError = "GLFW error " + std::to_string(code) + ": " + text; }

// A rectangle of the window in window pixels, origin top left (ImGui's coordinates).
struct Rect {
    float x = 0, y = 0, w = 0, h = 0;
    bool contains(double px, double py) const { return px >= x && px < x + w && py >= y && py < y + h; }
};

// The window's parts: the 3D view on the left, the panel docked on the right, a status bar along
// the bottom and, while comparing, a label strip above the view. They never overlap, so the
// object is never covered and the camera frames it in the view's own rectangle.
struct Layout {
    Rect view, panel, status, header;
};

struct KeyPress {
    int key = 0, mods = 0;
};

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
    void handleShortcut(const KeyPress& k);
    void handleDrops();
    void computeLayout();
    // The panel: its sections top to bottom, then the splitter along its left edge.
    void drawPanel();
    void drawErrorLine();
    void drawCoatingSection();
    void drawModeSection();
    void drawCompareControls();
    void drawAnisotropySource();
    void drawSceneSection();
    void drawLightAndImageControls();
    void drawEnvironmentAndFieldPanels();
    void drawFilesSection();
    void drawSplitter(const Rect& panel);
    // A combo over the render modes (renderModes()), unavailable ones disabled.
    template <class F>
    void modeCombo(const char* label, RenderMode current, F&& onPick);
    void drawModelSection();
    void drawPlots();
    void drawStatusBar();
    void drawHeader();
    void drawHelp();
    void drawLightMarker();
    // The light's marker in window pixels, and whether the light is nearer to the camera than
    // the object's centre; none when it is behind the camera or the view is side by side.
    std::optional<std::pair<ImVec2, bool>> lightMarker() const;
    void dragLight(double x, double y);
    void drawCellHighlight();
    void writeLayout(const std::string& path);
    // The readout at window pixel (x, y): false when it is outside the view.
    bool probeWindow(double x, double y, ProbeResult& out);
    void writeProbe(const std::string& path, double x, double y);
    void stepScript();
    void applyAction(const ScriptAction& a);
    // The script actions with more than one form (applyAction runs them inside attempt()).
    void applyCompareAction(const ScriptAction& a);
    void applyLightAction(const ScriptAction& a);
    void applySourceAction(const ScriptAction& a);
    void applyCameraAction(const ScriptAction& a);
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
    bool m_reduced = false;  // the last frame was rendered below the window's size
    EnvironmentPanel m_environment;
    bool m_dirty = true;           // re-render the scene (exposure is applied when presenting)
    bool m_idleFrame = false;      // m_dirty only for a script's waiting frame
    bool m_envRestart = false;     // the image changed after the environment panel had planned
    int m_viewW = 0, m_viewH = 0;  // the view's rectangle in framebuffer pixels
    Layout m_layout;
    float m_panelW = 420.0f;      // preferred panel width (the splitter moves it)
    Rect m_plotsRect;             // where the plots were drawn (layout files, tests)
    std::deque<KeyPress> m_keys;  // key presses since the last frame (a fast tap is never lost)
    bool m_turntable = false;
    bool m_help = false;
    Clock::time_point m_lastFrame = Clock::now();
    SlicePlotCache m_plots;
    std::string m_layoutShot;  // write the layout file at the end of this frame
    std::string m_sceneField = "scene.json";
    Clock::time_point m_sleepUntil{};
    std::optional<ProbeResult> m_hover;                             // under the pointer, when it is over the object
    std::optional<std::pair<std::size_t, std::size_t>> m_plotCell;  // (θh, φh) cell under the pointer on a map
    unsigned m_overlayTex = 0;                                      // where that cell is seen on the object (RGBA8)
    std::string m_overlayKey;                                       // what the overlay texture holds now
    double m_probeMs = 0.0;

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
    bool m_lightDrag = false;   // the light's marker is being dragged
    bool m_lightHover = false;  // the pointer is over the marker
    bool m_showMarker = true;   // the panel's "light marker" checkbox
    bool m_wipeDrag = false;
    double m_lastX = 0.0, m_lastY = 0.0;
    // Params when a slider drag began: the whole drag is one undo step.
    std::optional<AnisoModelParams> m_dragStart;

    double m_frameMs = 0.0;  // last whole frame, UI included
    double m_otherMs = 0.0;  // of the last frame that rendered the view: all but the render
    bool m_renderedThisFrame = false;
    double m_viewMs = 0.0;  // last scene update: tables + render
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
        std::fprintf(stderr, "anicoat-view: cannot initialise GLFW (%s); is a display available?\n",
                     g_glfwError.c_str());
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
    // Shortcuts come from the key callback, not from the key state at the next frame: a press and
    // its release can arrive in one poll (a quick tap, a remote desktop, a test), and the state
    // would then read "up". Installed before ImGui's backend, which chains to it.
    glfwSetKeyCallback(m_window, [](GLFWwindow* w, int key, int, int action, int mods) {
        auto* self = static_cast<ViewerApp*>(glfwGetWindowUserPointer(w));
        if (action == GLFW_PRESS || action == GLFW_REPEAT) self->m_keys.push_back({key, mods});
    });

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // never write imgui.ini into the working directory
    loadPanelFont();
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
    if (m_window && m_overlayTex) {
        GLuint t = m_overlayTex;
        glDeleteTextures(1, &t);
        m_overlayTex = 0;
    }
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
    if (!m_options.script && !m_dirty && !m_dragging && !m_turntable && !m_environment.refining())
        glfwWaitEventsTimeout(0.25);
    else glfwPollEvents();
    const auto t0 = Clock::now();  // the readout is the frame's work, not the wait for events
    const double dt = std::chrono::duration<double>(t0 - m_lastFrame).count();
    m_lastFrame = t0;
    handleDrops();

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();

    computeLayout();
    handleInput();
    if (m_turntable) {  // only a key starts it, so scripts stay deterministic unless sent keys
        m_session->camera().orbit(20.0 * std::min(dt, 0.1), 0.0);  // 20°/s: one turn in 18 s
        m_dirty = true;
    }
    if (m_options.script) stepScript();
    if (!m_options.hidePanel) {
        drawPanel();
        drawStatusBar();
        drawHeader();
    }
    if (m_help) drawHelp();
    updateView();
    drawLightMarker();
    drawCellHighlight();

    int fbW = 0, fbH = 0;
    glfwGetFramebufferSize(m_window, &fbW, &fbH);
    ImGui::Render();
    glViewport(0, 0, fbW, fbH);
    glClearColor(0.03f, 0.03f, 0.035f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    // The view goes straight from the renderer's float targets into its rectangle of the window
    // (exposure, sRGB, split or difference on the GPU); a reduced frame during a drag is scaled up.
    if (m_session->hasCoating() && m_viewW > 1 && m_viewH > 0) {
        int winW = 1, winH = 1;
        glfwGetWindowSize(m_window, &winW, &winH);
        const double sy = double(fbH) / std::max(winH, 1), sx = double(fbW) / std::max(winW, 1);
        const int x = static_cast<int>(std::lround(m_layout.view.x * sx));
        const int yTop = static_cast<int>(std::lround(m_layout.view.y * sy));
        m_session->present(0, x, fbH - yTop - m_viewH, m_viewW, m_viewH);
    }
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (!m_windowShot.empty()) {
        writeWindowShot(m_windowShot, fbW, fbH);
        m_windowShot.clear();
    }
    if (!m_layoutShot.empty()) {
        writeLayout(m_layoutShot);
        m_layoutShot.clear();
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

void ViewerApp::computeLayout() {
    int winW = 1, winH = 1;
    glfwGetWindowSize(m_window, &winW, &winH);
    Layout l;
    if (m_options.hidePanel) {
        l.view = {0, 0, float(winW), float(winH)};
    } else {
        // One line of text with the frame padding: the status bar stays one line, so the view
        // never jumps when a note appears.
        const float statusH = std::floor(ImGui::GetFrameHeight() + 6.0f);
        // The panel keeps at least 260 px (the sliders' labels) and leaves the view at least half.
        const float panelW = std::floor(std::clamp(m_panelW, std::min(260.0f, 0.5f * winW), 0.5f * winW));
        const float headerH = m_session->compare() != CompareMode::Off ? statusH : 0.0f;
        const float viewW = std::max(16.0f, winW - panelW), viewH = std::max(16.0f, winH - statusH - headerH);
        l.header = {0, 0, viewW, headerH};
        l.view = {0, headerH, viewW, viewH};
        l.panel = {viewW, 0, float(winW) - viewW, float(winH) - statusH};
        l.status = {0, float(winH) - statusH, float(winW), statusH};
    }
    m_layout = l;
}

bool ViewerApp::probeWindow(double x, double y, ProbeResult& out) {
    const Rect& v = m_layout.view;
    if (!v.contains(x, y) || m_session->viewWidth() == 0) return false;
    // Window pixels to the rendered view's pixels (it may be smaller during a drag).
    const double px = (x - v.x) * m_session->viewWidth() / v.w, py = (y - v.y) * m_session->viewHeight() / v.h;
    out = m_session->probe(px, py);
    return true;
}

void ViewerApp::writeProbe(const std::string& path, double x, double y) {
    attempt("probe " + path, [&] {
        ProbeResult r;
        const bool inView = probeWindow(x, y, r);
        std::ofstream out(path);
        char buf[512];
        std::snprintf(buf, sizeof buf,
                      "{\n  \"inView\": %s,\n  \"hit\": %s,\n  \"lit\": %s,\n  \"thetaHDeg\": %.17g,\n"
                      "  \"phiHDeg\": %.17g,\n  \"thetaDDeg\": %.17g,\n  \"cell\": [%zu, %zu, %zu],\n"
                      "  \"brdf\": %.17g\n}\n",
                      inView ? "true" : "false", r.hit ? "true" : "false", r.lit ? "true" : "false",
                      radToDeg(r.angles.theta_h), radToDeg(r.angles.phi_h), radToDeg(r.angles.theta_d), r.ih, r.id,
                      r.ip, r.brdf);
        out << buf;
        if (!out) throw IoError(path + ": cannot write the probe file");
    });
}

void ViewerApp::writeLayout(const std::string& path) {
    auto rect = [](const Rect& r) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "[%d, %d, %d, %d]", int(r.x), int(r.y), int(r.w), int(r.h));
        return std::string(buf);
    };
    int winW = 0, winH = 0;
    glfwGetWindowSize(m_window, &winW, &winH);
    attempt("layout " + path, [&] {
        std::ofstream out(path);
        out << "{\n  \"window\": [" << winW << ", " << winH << "],\n  \"view\": " << rect(m_layout.view)
            << ",\n  \"panel\": " << rect(m_layout.panel) << ",\n  \"status\": " << rect(m_layout.status)
            << ",\n  \"header\": " << rect(m_layout.header) << ",\n  \"plots\": " << rect(m_plotsRect);
        if (const auto m = lightMarker()) out << ",\n  \"lightMarker\": [" << m->first.x << ", " << m->first.y << "]";
        out << "\n}\n";
        if (!out) throw IoError(path + ": cannot write the layout file");
    });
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
    const bool inView = m_layout.view.contains(x, y) && !io.WantCaptureMouse;
    const bool left = glfwGetMouseButton(m_window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
    const bool right = glfwGetMouseButton(m_window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ||
                       glfwGetMouseButton(m_window, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
    // Within 10 px of the light's marker: a left press grabs the light.
    const auto marker = lightMarker();
    m_lightHover = marker && inView && std::hypot(x - marker->first.x, y - marker->first.y) <= 10.0;
    if (!left && !right) {
        m_dragging = false;
        m_wipeDrag = false;
        m_lightDrag = false;
    } else if (!m_dragging && !m_wipeDrag && !m_lightDrag && inView && left && m_lightHover &&
               !ImGui::GetIO().KeyCtrl && !ImGui::GetIO().KeyAlt) {
        m_lightDrag = true;
    } else if (!m_dragging && !m_wipeDrag && !m_lightDrag && inView) {
        // A press within 6 px of the wipe line moves the line instead of the camera.
        const double lineX = m_layout.view.x + m_session->wipe() * m_layout.view.w;
        if (left && m_session->compare() == CompareMode::Wipe && std::fabs(x - lineX) <= 6.0) {
            m_wipeDrag = true;
        } else {
            m_dragging = true;
            m_lastX = x;
            m_lastY = y;
        }
    }
    if (m_wipeDrag) m_session->setWipe((x - m_layout.view.x) / std::max(1.0f, m_layout.view.w));
    if (m_lightDrag) dragLight(x, y);
    if (m_dragging) {
        const double dx = x - m_lastX, dy = y - m_lastY;
        m_lastX = x;
        m_lastY = y;
        if (dx != 0.0 || dy != 0.0) {
            const double viewH = std::max(1.0f, m_layout.view.h);
            // 0.3°/pixel: a drag across a 1200-pixel window turns the view once around.
            const bool shift = glfwGetKey(m_window, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS ||
                               glfwGetKey(m_window, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS;
            if (left && shift) {
                auto& light = m_session->settings().light;
                light.position = orbitPoint(light.position, m_session->camera().target(), -0.3 * dx, 0.3 * dy);
            } else if (left) {
                // alt+drag turns the environment instead (environment_panel.cpp), ctrl+drag moves the
                // alignment field's centre (alignment_panel.cpp).
                if (!ImGui::GetIO().KeyAlt && !ImGui::GetIO().KeyCtrl) m_session->camera().orbit(-0.3 * dx, 0.3 * dy);
            } else {
                m_session->camera().pan(dx / viewH, dy / viewH);
            }
            m_dirty = true;
        }
    }
    if (inView && io.MouseWheel != 0.0f) {
        m_session->camera().zoom(std::pow(0.9, io.MouseWheel));
        m_dirty = true;
    }
    // The readout under a still pointer (not while dragging: the view is reduced then).
    m_hover.reset();
    if (inView && !m_dragging && m_session->hasCoating()) {
        const auto t0 = Clock::now();
        ProbeResult r;
        if (probeWindow(x, y, r) && r.hit) m_hover = r;
        m_probeMs = msSince(t0);
    }
    while (!m_keys.empty()) {
        const KeyPress k = m_keys.front();
        m_keys.pop_front();
        // A text field being typed in keeps its keys (its own Ctrl+Z included).
        if (!io.WantTextInput) handleShortcut(k);
    }
}

void ViewerApp::handleShortcut(const KeyPress& k) {
    const bool ctrl = (k.mods & GLFW_MOD_CONTROL) != 0, shift = (k.mods & GLFW_MOD_SHIFT) != 0;
    if (ctrl && (k.key == GLFW_KEY_Z || k.key == GLFW_KEY_Y)) {
        const bool redo = k.key == GLFW_KEY_Y || shift;
        if (attempt(redo ? "redo" : "undo", [&] {
                if (!(redo ? m_session->redo() : m_session->undo()))
                    m_status = redo ? "nothing to redo" : "nothing to undo";
            }))
            m_dirty = true;
        return;
    }
    if (ctrl || k.mods & GLFW_MOD_ALT) return;
    switch (k.key) {
        case GLFW_KEY_F:
            m_session->fitCamera();
            m_dirty = true;
            break;
        case GLFW_KEY_SPACE:
            m_turntable = !m_turntable;
            m_status = m_turntable ? "turntable on (Space stops it)" : "turntable off";
            break;
        case GLFW_KEY_F1: m_help = !m_help; break;
        case GLFW_KEY_ESCAPE: m_help = false; break;
        default: break;
    }
}

void ViewerApp::stepScript() {
    if (Clock::now() < m_sleepUntil) {
        m_dirty = true;  // real frames, so that input sent from outside is seen
        m_idleFrame = true;
        return;
    }
    if (m_waitFrames > 0) {
        --m_waitFrames;
        m_dirty = true;  // "wait N" renders N real frames
        m_idleFrame = true;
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
        if (a.verb == ScriptVerb::Screenshot || a.verb == ScriptVerb::Wait || a.verb == ScriptVerb::WindowShot ||
            a.verb == ScriptVerb::Sleep || a.verb == ScriptVerb::Layout || a.verb == ScriptVerb::Probe)
            break;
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
        case ScriptVerb::Mesh: attempt(where, [&] { s.setMesh(a.args[0]); }); break;
        case ScriptVerb::Mode: attempt(where, [&] { s.setMode(parseRenderMode(a.args[0])); }); break;
        case ScriptVerb::Compare: attempt(where, [&] { applyCompareAction(a); }); break;
        case ScriptVerb::Light: attempt(where, [&] { applyLightAction(a); }); break;
        case ScriptVerb::Exposure: s.setExposure(a.numbers[0]); break;
        case ScriptVerb::Edit: attempt(where, [&] { s.editParam(a.args[0], a.args[1]); }); break;
        case ScriptVerb::Alignment: s.settings().alignmentDeg = a.numbers[0]; break;
        case ScriptVerb::Source: attempt(where, [&] { applySourceAction(a); }); break;
        case ScriptVerb::Camera: applyCameraAction(a); break;
        case ScriptVerb::Undo:
            attempt(where, [&] {
                if (!s.undo()) throw ValueError("nothing to undo");
            });
            break;
        case ScriptVerb::Reset: attempt(where, [&] { s.resetParams(); }); break;
        case ScriptVerb::SaveParams: attempt(where, [&] { s.saveParams(a.args[0]); }); break;
        case ScriptVerb::LoadParams: attempt(where, [&] { s.loadParams(a.args[0]); }); break;
        case ScriptVerb::Wait: m_waitFrames = static_cast<long>(a.numbers[0]); break;
        case ScriptVerb::Screenshot:
            updateView();
            attempt(where, [&] {
                if (!s.lastError().empty()) throw Error("the view did not render: " + s.lastError());
                s.screenshot(a.args[0]);
            });
            break;
        case ScriptVerb::WindowShot: m_windowShot = a.args[0]; break;
        case ScriptVerb::Quit: m_quit = true; break;
        case ScriptVerb::Redo:
            attempt(where, [&] {
                if (!s.redo()) throw ValueError("nothing to redo");
            });
            break;
        case ScriptVerb::Fit: attempt(where, [&] { s.fitParams(); }); break;
        case ScriptVerb::SaveScene:
            updateView();
            attempt(where, [&] {
                if (!ensureFullFrame()) throw Error("the view did not render: " + s.lastError());
                s.saveScene(a.args[0]);
            });
            break;
        case ScriptVerb::Sleep:
            m_sleepUntil = Clock::now() + std::chrono::milliseconds(static_cast<long>(a.numbers[0] * 1000.0));
            break;
        case ScriptVerb::Layout: m_layoutShot = a.args[0]; break;
        case ScriptVerb::Wipe: s.setWipe(a.numbers[0]); break;
        case ScriptVerb::Antialias: s.renderer().setSupersample(a.args[0] == "on" ? 2 : 1); break;
        case ScriptVerb::Marker: m_showMarker = a.args[0] == "on"; break;
        case ScriptVerb::Field: attempt(where, [&] { m_alignmentPanel.setPattern(a.args[0], s.settings()); }); break;
        case ScriptVerb::FieldSet:
            attempt(where, [&] { m_alignmentPanel.setParam(a.args[0], a.numbers[0], s.settings()); });
            break;
        case ScriptVerb::FieldSave: attempt(where, [&] { m_alignmentPanel.save(a.args[0]); }); break;
        case ScriptVerb::Probe:
            updateView();
            // The centre of window pixel (X, Y), as the pointer over it.
            if (ensureFullFrame()) writeProbe(a.args[0], a.numbers[0] + 0.5, a.numbers[1] + 0.5);
            break;
    }
    m_dirty = true;
}

// compare off | side MODE | diff MODE | relative MODE | wipe MODE (view_script.cpp checked the form).
void ViewerApp::applyCompareAction(const ScriptAction& a) {
    ViewerSession& s = *m_session;
    const CompareForm form = findCompareForm(a.args[0]).value();
    if (form == CompareForm::Off) {
        s.setCompare(CompareMode::Off, s.compareMode());
        return;
    }
    s.setDifferenceStyle(form == CompareForm::Relative ? ViewerSession::DifferenceStyle::Relative
                                                       : ViewerSession::DifferenceStyle::Grey3);
    CompareMode mode = CompareMode::Difference;
    switch (form) {
        case CompareForm::Side: mode = CompareMode::SideBySide; break;
        case CompareForm::Wipe: mode = CompareMode::Wipe; break;
        case CompareForm::Off:
        case CompareForm::Difference:
        case CompareForm::Relative: break;
    }
    s.setCompare(mode, parseRenderMode(a.args[1]));
}

// light X Y Z [INTENSITY]: the point light, checked before it replaces the scene's.
void ViewerApp::applyLightAction(const ScriptAction& a) {
    ViewerSession& s = *m_session;
    PointLight l = s.settings().light;
    l.position = {a.numbers[0], a.numbers[1], a.numbers[2]};
    if (a.numbers.size() == 4) l.intensity = a.numbers[3];
    l.validate();
    s.settings().light = l;
}

// source own | model | INDEX (1-based among the open coatings).
void ViewerApp::applySourceAction(const ScriptAction& a) {
    AnisotropySource src;
    if (a.args[0] == "own") {
        src.kind = AnisotropySource::Kind::Own;
    } else if (a.args[0] == "model") {
        src.kind = AnisotropySource::Kind::Model;
    } else {
        src.kind = AnisotropySource::Kind::Coating;
        src.coating = static_cast<std::size_t>(a.numbers[0]) - 1;
    }
    m_session->setAnisotropySource(src);
}

// camera orbit DYAW DPITCH | zoom FACTOR | pan DX DY | fit.
void ViewerApp::applyCameraAction(const ScriptAction& a) {
    ViewerSession& s = *m_session;
    switch (findCameraMove(a.args[0]).value()) {
        case CameraMove::Orbit: s.camera().orbit(a.numbers[0], a.numbers[1]); break;
        case CameraMove::Zoom: s.camera().zoom(a.numbers[0]); break;
        case CameraMove::Pan: s.camera().pan(a.numbers[0], a.numbers[1]); break;
        case CameraMove::Fit: s.fitCamera(); break;
    }
}

void ViewerApp::updateView() {
    computeLayout();  // a script line of this frame may have changed it (a comparison adds labels)
    int fbW = 0, fbH = 0, winW = 1, winH = 1;
    glfwGetFramebufferSize(m_window, &fbW, &fbH);
    glfwGetWindowSize(m_window, &winW, &winH);
    // The view's rectangle in framebuffer pixels (the two differ on scaled displays).
    const int vw = static_cast<int>(std::lround(m_layout.view.w * fbW / std::max(winW, 1)));
    const int vh = static_cast<int>(std::lround(m_layout.view.h * fbH / std::max(winH, 1)));
    if (vw != m_viewW || vh != m_viewH) {
        m_viewW = vw;
        m_viewH = vh;
        m_dirty = true;
    }
    // Scripts always render at full size: their screenshots are the test's evidence.
    const bool interactive = !m_options.script && (m_dragging || m_turntable || ImGui::IsAnyItemActive());
    if (!interactive && m_reduced) m_dirty = true;  // the drag ended: one frame at full size
    if (!m_dirty) return;
    const auto t0 = Clock::now();
    if (m_session->hasCoating() && vw > 1 && vh > 0) {
        const int w = interactive ? m_interactive.apply(vw) : vw;
        const int h = interactive ? m_interactive.apply(vh) : vh;
        // A render the environment panel did not plan (a resize, another panel) is plain.
        m_session->setAccumulation(m_envRestart || w != m_viewW || h != m_viewH ? -1 : m_environment.accumulation());
        if (m_session->renderViews(w, h, interactive)) {
            // The rest of a reduced frame (edit, display, UI), from the last one that rendered.
            if (interactive) m_interactive.update(m_session->frameTimes().renderMs, m_otherMs);
            m_renderedThisFrame = true;
            m_reduced = w != vw || h != vh;
        } else {
            m_error = "render: " + m_session->lastError();
        }
    }
    m_dirty = false;
    m_viewMs = msSince(t0) + m_session->frameTimes().tablesMs;
}

bool ViewerApp::ensureFullFrame() {
    if (!m_reduced) return true;
    m_session->setAccumulation(-1);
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

ImU32 toU32(plot::Rgb c) { return ImGui::GetColorU32(ImVec4(c.r, c.g, c.b, 1.0f)); }

void ViewerApp::drawPanel() {
    const Rect& r = m_layout.panel;
    ImGui::SetNextWindowPos(ImVec2(r.x, r.y), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(r.w, r.h), ImGuiCond_Always);
    // Docked: no title bar to drag, no resize grip; it scrolls when its sections are taller than
    // the window, and the splitter at its left edge sets its width.
    ImGui::Begin("anicoat", nullptr,
                 ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                     ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings |
                     ImGuiWindowFlags_NoBringToFrontOnFocus);
    ImGui::PushItemWidth(-ImGui::GetFontSize() * 8.5f);  // room for the labels on the right

    drawErrorLine();
    drawCoatingSection();
    drawModeSection();
    ViewerSession& s = *m_session;
    if (ImGui::CollapsingHeader("Anisotropy model", ImGuiTreeNodeFlags_DefaultOpen) && s.hasCoating())
        drawModelSection();
    if (ImGui::CollapsingHeader("Slice plots (remapped)", ImGuiTreeNodeFlags_DefaultOpen) && s.hasCoating())
        drawPlots();
    drawSceneSection();
    drawEnvironmentAndFieldPanels();
    drawFilesSection();
    ImGui::PopItemWidth();

    ImGui::End();
    drawSplitter(r);
}

void ViewerApp::drawErrorLine() {
    if (m_error.empty()) return;
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.4f, 1.0f));
    ImGui::TextWrapped("%s", m_error.c_str());
    ImGui::PopStyleColor();
    if (ImGui::SmallButton("dismiss")) m_error.clear();
}

void ViewerApp::drawCoatingSection() {
    ViewerSession& s = *m_session;
    // Closed when the viewer starts with a coating: the model and its plots need the room.
    ImGui::SetNextItemOpen(!s.hasCoating(), ImGuiCond_Once);
    const std::string coatingLabel =
        "Coating" + (s.hasCoating() ? ": " + s.coating()->name : std::string()) + "###coating";
    if (!ImGui::CollapsingHeader(coatingLabel.c_str())) return;
    ImGui::InputText("folder", &m_folderField);
    ImGui::SameLine();
    if (ImGui::Button("Open") && !m_folderField.empty()) openCoating(m_folderField);
    if (!m_recent.items().empty() && ImGui::BeginCombo("recent", "open a recent coating")) {
        std::string chosen;
        for (const auto& item : m_recent.items())
            if (ImGui::Selectable(item.c_str())) chosen = item;
        ImGui::EndCombo();
        if (!chosen.empty()) openCoating(chosen);
    }
    ImGui::TextDisabled("or drop a folder, a .gltf or a params .json");
    if (s.hasCoating() && ImGui::TreeNode("summary")) {
        ImGui::TextWrapped("%s", s.coatingSummary().c_str());
        ImGui::TreePop();
    }
    if (ImGui::TreeNode("OpenGL")) {
        const RendererLimits& l = s.renderer().limits();
        ImGui::TextWrapped("%s, %s", l.renderer.c_str(), l.version.c_str());
        ImGui::Text("max array layers %d, max texture size %d", l.maxArrayLayers, l.maxTextureSize);
        for (const auto& line : s.renderer().shaderLog()) ImGui::TextWrapped("%s", line.c_str());
        ImGui::TreePop();
    }
}

template <class F>
void ViewerApp::modeCombo(const char* label, RenderMode current, F&& onPick) {
    ViewerSession& s = *m_session;
    if (ImGui::BeginCombo(label, renderModeName(current))) {
        for (const RenderModeSpec& spec : renderModes()) {  // render_mode.h, builtin and registered
            const RenderMode m = spec.mode;
            ImGui::BeginDisabled(!s.modeAvailable(m));
            if (ImGui::Selectable(renderModeName(m), m == current)) onPick(m);
            ImGui::EndDisabled();
        }
        ImGui::EndCombo();
    }
}

void ViewerApp::drawModeSection() {
    if (!ImGui::CollapsingHeader("Mode and comparison", ImGuiTreeNodeFlags_DefaultOpen)) return;
    ViewerSession& s = *m_session;
    modeCombo("mode", s.mode(), [&](RenderMode m) {
        if (attempt("mode", [&] { s.setMode(m); })) m_dirty = true;
    });
    drawCompareControls();
    drawAnisotropySource();
}

void ViewerApp::drawCompareControls() {
    ViewerSession& s = *m_session;
    // Off, side by side, difference ×3 grey, relative difference in false colour, wipe.
    const char* compareNames[] = {"off", "side by side", "difference x3 (grey)", "difference (relative, colour)",
                                  "wipe"};
    const bool relative = s.differenceStyle() == ViewerSession::DifferenceStyle::Relative;
    int cmp = s.compare() == CompareMode::Off          ? 0
              : s.compare() == CompareMode::SideBySide ? 1
              : s.compare() == CompareMode::Difference ? (relative ? 3 : 2)
                                                       : 4;
    if (ImGui::Combo("compare", &cmp, compareNames, 5))
        if (attempt("compare", [&] {
                static constexpr CompareMode kPick[] = {CompareMode::Off, CompareMode::SideBySide,
                                                        CompareMode::Difference, CompareMode::Difference,
                                                        CompareMode::Wipe};
                s.setDifferenceStyle(cmp == 3 ? ViewerSession::DifferenceStyle::Relative
                                              : ViewerSession::DifferenceStyle::Grey3);
                s.setCompare(kPick[cmp], s.compareMode());
            }))
            m_dirty = true;
    if (s.compare() != CompareMode::Off)
        modeCombo("against", s.compareMode(), [&](RenderMode m) {
            if (attempt("compare", [&] { s.setCompare(s.compare(), m); })) m_dirty = true;
        });
    if (s.compare() == CompareMode::Wipe) {
        float wipe = static_cast<float>(s.wipe());
        if (ImGui::SliderFloat("wipe", &wipe, 0.0f, 1.0f, "%.2f")) s.setWipe(wipe);
        ImGui::TextDisabled("or drag the line in the view");
    }
}

// Anisotropy source of the shift and weighting modes (transfer, Filip et al. 2021, Sec. 8.4).
void ViewerApp::drawAnisotropySource() {
    ViewerSession& s = *m_session;
    const AnisotropySource& src = s.anisotropySource();
    std::string current = src.kind == AnisotropySource::Kind::Own     ? "own slice"
                          : src.kind == AnisotropySource::Kind::Model ? "model params"
                                                                      : "from " + s.sources()[src.coating].name;
    if (!ImGui::BeginCombo("anisotropy", current.c_str())) return;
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

// The mesh (sphere, car, a glTF file) and framing, then the light and image controls.
void ViewerApp::drawSceneSection() {
    if (!ImGui::CollapsingHeader("Scene", ImGuiTreeNodeFlags_DefaultOpen)) return;
    ViewerSession& s = *m_session;
    const std::string& mesh = s.meshName();
    if (ImGui::RadioButton("sphere", mesh == "sphere") && mesh != "sphere")
        if (attempt("mesh sphere", [&] { s.setMesh("sphere"); })) m_dirty = true;
    ImGui::SameLine();
    if (ImGui::RadioButton("car", mesh == "car") && mesh != "car")
        if (attempt("mesh car", [&] { s.setMesh("car"); })) m_dirty = true;
    ImGui::SameLine();
    if (ImGui::Button("Frame (F)")) {
        s.fitCamera();
        m_dirty = true;
    }
    ImGui::InputText("glTF", &m_gltfField);
    ImGui::SameLine();
    if (ImGui::Button("Load") && !m_gltfField.empty())
        if (attempt("mesh " + m_gltfField, [&] { s.setMesh(m_gltfField); })) m_dirty = true;
    drawLightAndImageControls();
}

// Light position and intensity, exposure, alignment, marker, anti-aliasing, scale.
void ViewerApp::drawLightAndImageControls() {
    ViewerSession& s = *m_session;
    auto& light = s.settings().light;
    double pos[3] = {light.position.x, light.position.y, light.position.z};
    if (ImGui::InputScalarN("light xyz", ImGuiDataType_Double, pos, 3, nullptr, nullptr, "%.2f")) {
        light.position = {pos[0], pos[1], pos[2]};
        m_dirty = true;
    }
    double lo = 0.0, hi = 1000.0;
    if (ImGui::SliderScalar("intensity", ImGuiDataType_Double, &light.intensity, &lo, &hi, "%.1f",
                            ImGuiSliderFlags_Logarithmic))
        m_dirty = true;
    double ev = s.exposureEv, elo = -10.0, ehi = 10.0;
    if (ImGui::SliderScalar("exposure EV", ImGuiDataType_Double, &ev, &elo, &ehi, "%.2f")) s.setExposure(ev);
    double alo = -180.0, ahi = 180.0;
    if (ImGui::SliderScalar("alignment deg", ImGuiDataType_Double, &s.settings().alignmentDeg, &alo, &ahi, "%.1f"))
        m_dirty = true;
    ImGui::Checkbox("light marker", &m_showMarker);
    ImGui::SameLine();
    bool aa = s.renderer().supersample() > 1;
    if (ImGui::Checkbox("anti-aliasing (2x2 supersampling)", &aa)) {
        s.renderer().setSupersample(aa ? 2 : 1);
        m_dirty = true;
    }
    double mlo = 1e-3, mhi = 10.0;
    if (ImGui::SliderScalar("metres / unit", ImGuiDataType_Double, &s.settings().metresPerUnit, &mlo, &mhi, "%.3f",
                            ImGuiSliderFlags_Logarithmic))
        m_dirty = true;
}

// Environment lighting (environment_panel.cpp) and the alignment field (alignment_panel.cpp)
// each add one collapsing section here, with one call each, between the scene and the files.
void ViewerApp::drawEnvironmentAndFieldPanels() {
    ViewerSession& s = *m_session;
    // Anything that made the frame dirty before here (other than a script's idle frame) changed
    // the image: the environment's refinement starts again.
    if (m_environment.draw(s.settings(), s.mesh(), s.toneCurve, m_dragging || ImGui::IsAnyItemActive(),
                           (m_dirty && !m_idleFrame) || m_envRestart, m_error))
        m_dirty = true;
    m_idleFrame = false;
    m_envRestart = false;
    if (m_alignmentPanel.draw(s.settings(), s.mesh(), s.renderer().settings().camera, m_layout.view.x, m_layout.view.y,
                              static_cast<int>(m_layout.view.w), static_cast<int>(m_layout.view.h))) {
        m_dirty = true;
        m_envRestart = true;  // seen by the environment panel next frame; rendered plainly now
    }
}

// Screenshot, scene file and params file.
void ViewerApp::drawFilesSection() {
    if (!ImGui::CollapsingHeader("Files")) return;
    ViewerSession& s = *m_session;
    ImGui::InputText("image", &m_shotField);
    ImGui::SameLine();
    if (ImGui::Button("Save##shot") && !m_shotField.empty())
        if (attempt("screenshot", [&] {
                if (!ensureFullFrame()) throw Error("the view did not render: " + s.lastError());
                s.screenshot(m_shotField);
            }))
            m_status = "wrote " + m_shotField;
    ImGui::TextDisabled("the 3D view: .exr linear, .png with exposure and sRGB");
    ImGui::InputText("scene", &m_sceneField);
    ImGui::SameLine();
    if (ImGui::Button("Save##scene") && !m_sceneField.empty())
        if (attempt("save scene", [&] {
                if (!ensureFullFrame()) throw Error("the view did not render: " + s.lastError());
                s.saveScene(m_sceneField);
            }))
            m_status = "wrote " + m_sceneField + " (anicoat render --scene " + m_sceneField + ")";
    ImGui::InputText("params", &m_paramsField);
    if (ImGui::Button("Save params") && !m_paramsField.empty())
        if (attempt("save params", [&] { s.saveParams(m_paramsField); })) m_status = "saved " + m_paramsField;
    ImGui::SameLine();
    if (ImGui::Button("Load params") && !m_paramsField.empty())
        if (attempt("load params", [&] { s.loadParams(m_paramsField); })) m_dirty = true;
}

// The splitter: a strip along the panel's left edge; dragging it moves the edge.
void ViewerApp::drawSplitter(const Rect& r) {
    ImGui::SetNextWindowPos(ImVec2(r.x, r.y), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(6.0f, r.h), ImGuiCond_Always);
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
    ImGui::PushStyleVar(ImGuiStyleVar_WindowMinSize, ImVec2(1, 1));
    ImGui::Begin("##splitter", nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                     ImGuiWindowFlags_NoBackground);
    ImGui::InvisibleButton("##split", ImVec2(6.0f, r.h));
    if (ImGui::IsItemHovered() || ImGui::IsItemActive()) ImGui::SetMouseCursor(ImGuiMouseCursor_ResizeEW);
    if (ImGui::IsItemActive() && ImGui::GetIO().MouseDelta.x != 0.0f) {
        m_panelW = std::clamp(r.w - ImGui::GetIO().MouseDelta.x, 260.0f, 1e4f);
        m_dirty = true;
    }
    ImGui::End();
    ImGui::PopStyleVar(2);
}

void ViewerApp::drawModelSection() {
    ViewerSession& s = *m_session;
    AnisoModelParams p = s.params();
    // Which params these are: a fit, a file, an edit of either, or the model's defaults.
    std::string origin = paramsOriginName(s.paramsOrigin());
    if (s.paramsOrigin() == ParamsOrigin::Loaded) origin += " from " + s.paramsFile().filename().string();
    if (s.paramsOrigin() == ParamsOrigin::Fitted && s.lastFitMs() > 0.0) {
        char ms[32];
        std::snprintf(ms, sizeof ms, " (%.0f ms)", s.lastFitMs());
        origin += ms;
    }
    ImGui::Text("params: %s", origin.c_str());
    if (!s.paramsNote().empty()) ImGui::TextWrapped("%s", s.paramsNote().c_str());
    ImGui::BeginDisabled(!s.coating()->anisotropic);
    if (ImGui::Button("Fit"))
        if (attempt("fit", [&] { s.fitParams(); })) {
            m_dirty = true;
            m_status = "fitted the model to the anisotropic slice";
        }
    ImGui::EndDisabled();
    ImGui::SameLine();
    if (ImGui::Button("Reset"))
        if (attempt("reset", [&] { s.resetParams(); })) m_dirty = true;
    ImGui::SameLine();
    ImGui::BeginDisabled(s.history().empty());
    const std::string undoLabel = "Undo (" + std::to_string(s.history().size()) + ")";
    if (ImGui::Button(undoLabel.c_str()))
        if (attempt("undo", [&] { s.undo(); })) m_dirty = true;
    ImGui::EndDisabled();
    ImGui::SameLine();
    ImGui::BeginDisabled(s.history().redoSize() == 0);
    const std::string redoLabel = "Redo (" + std::to_string(s.history().redoSize()) + ")";
    if (ImGui::Button(redoLabel.c_str()))
        if (attempt("redo", [&] { s.redo(); })) m_dirty = true;
    ImGui::EndDisabled();

    const bool used = s.modelInUse();
    if (!used) ImGui::TextDisabled("%s mode does not use the model: choose parametric", renderModeName(s.mode()));
    ImGui::BeginDisabled(!used);
    bool changed = false, committed = false;
    // The lobe list of the params file and the CLI (lobes.h).
    std::array<const char*, BuiltinLobes::kCount> lobeNames{};
    int lobe = 0;
    for (std::size_t i = 0; i < kLobes.size(); ++i) {
        lobeNames[i] = kLobes[i].name();
        if (kLobes[i] == p.lobe) lobe = int(i);
    }
    if (ImGui::Combo("lobe", &lobe, lobeNames.data(), int(lobeNames.size()))) {
        p.lobe = kLobes[std::size_t(lobe)];
        committed = true;
    }
    if (ImGui::Checkbox("symmetric", &p.symmetric)) committed = true;
    AnisoParamBlock block = toBlock(p);
    bool anyActivated = false, anyReleased = false;
    for (std::size_t i = 0; i < kAnisoParamCount; ++i) {
        const ParamBound& b = kAnisoBounds[i];
        const bool azimuth = i == kMuPhi1 || i == kMuPhi2;
        // The file's units (aniso_model.h): angles in degrees, w per degree of θh.
        const double scale = b.angle ? radToDeg(1.0) : (i == kW ? degToRad(1.0) : 1.0);
        double v = block[i] * scale;
        double lo = azimuth ? 0.0 : b.lower * scale, hi = azimuth ? 360.0 : b.upper * scale;
        const std::string label = std::string(b.name) + (b.angle ? " deg" : (i == kW ? " 1/deg" : ""));
        if (ImGui::SliderScalar(label.c_str(), ImGuiDataType_Double, &v, &lo, &hi, i == kW ? "%.4f" : "%.3f")) {
            block[i] = v / scale;
            changed = true;
        }
        anyActivated |= ImGui::IsItemActivated();
        anyReleased |= ImGui::IsItemDeactivatedAfterEdit();
    }
    if (p.lobe.usesNu()) {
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
    ImGui::EndDisabled();
}

// The anisotropic slice as three heat maps over θh (down) × φh (across), measured, model and
// residual, and azimuthal profiles at a few θh with the measured cells as dots (after Filip et
// al. 2021, Fig. 15). In the remapped domain the fit works in (NJR15), so low values show.
void ViewerApp::drawPlots() {
    ViewerSession& s = *m_session;
    const Coating& c = *s.coating();
    m_plots.update(c.grid, c.anisotropic ? &c.anisotropic->values : nullptr, s.params());
    const SlicePlots& p = m_plots.plots();
    if (p.rows == 0 || p.cols == 0) return;
    ImDrawList* dl = ImGui::GetWindowDrawList();
    const float gap = 6.0f, full = ImGui::GetContentRegionAvail().x;
    const float w = std::floor((full - 2 * gap) / 3.0f), h = std::floor(std::min(w * 0.7f, 100.0f));
    const ImVec2 o = ImGui::GetCursorScreenPos();
    const float lineH = ImGui::GetTextLineHeight();
    const char* titles[3] = {"measured", "model", "residual"};
    const std::vector<double>* maps[3] = {&p.measured, &p.model, &p.residual};
    const float cw = w / p.cols, ch = h / p.rows;
    for (int m = 0; m < 3; ++m) {
        const float x0 = o.x + m * (w + gap), y0 = o.y + lineH + 2;
        dl->AddText(ImVec2(x0, o.y), ImGui::GetColorU32(ImGuiCol_Text), titles[m]);
        if (maps[m]->empty()) {
            dl->AddRect(ImVec2(x0, y0), ImVec2(x0 + w, y0 + h), ImGui::GetColorU32(ImGuiCol_Border));
            dl->AddText(ImVec2(x0 + 4, y0 + 4), ImGui::GetColorU32(ImGuiCol_TextDisabled), "no slice");
            continue;
        }
        for (std::size_t ih = 0; ih < p.rows; ++ih)
            for (std::size_t ip = 0; ip < p.cols; ++ip) {
                const double v = (*maps[m])[c.grid.anisoIndex(ih, ip)];
                const plot::Rgb col = m < 2 ? plot::mapColor(plot::ColorMap::Viridis, (v - p.lo) / (p.hi - p.lo))
                                            : plot::mapColor(plot::ColorMap::Diverging,
                                                             p.residualMax > 0 ? 0.5 + 0.5 * v / p.residualMax : 0.5);
                dl->AddRectFilled(ImVec2(x0 + ip * cw, y0 + ih * ch), ImVec2(x0 + (ip + 1) * cw, y0 + (ih + 1) * ch),
                                  toU32(col));
            }
    }
    // A map cell under the pointer: outlined on all three maps, and shown on the object.
    m_plotCell.reset();
    for (int m = 0; m < 3; ++m) {
        const float x0 = o.x + m * (w + gap), y0 = o.y + lineH + 2;
        if (ImGui::IsMouseHoveringRect(ImVec2(x0, y0), ImVec2(x0 + w, y0 + h))) {
            const ImVec2 mp = ImGui::GetMousePos();
            m_plotCell = std::pair{std::min(p.rows - 1, std::size_t((mp.y - y0) / ch)),
                                   std::min(p.cols - 1, std::size_t((mp.x - x0) / cw))};
        }
    }
    if (m_plotCell)
        for (int m = 0; m < 3; ++m) {
            const float x0 = o.x + m * (w + gap) + m_plotCell->second * cw,
                        y0 = o.y + lineH + 2 + m_plotCell->first * ch;
            dl->AddRect(ImVec2(x0 - 1, y0 - 1), ImVec2(x0 + cw + 1, y0 + ch + 1), IM_COL32(255, 0, 255, 255), 0, 0,
                        2.0f);
        }
    if (m_hover) {
        // The pointer's (θh, φh) on each map: where on the slice that pixel's light comes from.
        double phi = std::fmod(m_hover->angles.phi_h, 2.0 * kPi);
        if (phi < 0.0) phi += 2.0 * kPi;
        // Cell ip covers [ip, ip + 1) · cw and is centred on φh[ip] = ip · Δφ (likewise θh).
        const double dPhi = 2.0 * kPi / p.cols;
        const double dTheta = p.rows > 1 ? c.grid.theta_h.back() / (p.rows - 1) : 1.0;
        const float fx = std::min(w, float((phi / dPhi + 0.5) * cw));
        const float fy = std::min(h, float((m_hover->angles.theta_h / dTheta + 0.5) * ch));
        for (int m = 0; m < 3; ++m) {
            const float x0 = o.x + m * (w + gap), y0 = o.y + lineH + 2;
            const ImVec2 at(x0 + fx, y0 + fy);
            dl->AddCircle(at, 4.0f, IM_COL32(0, 0, 0, 255), 12, 3.0f);
            dl->AddCircle(at, 4.0f, IM_COL32(255, 255, 255, 255), 12, 1.5f);
        }
    }
    ImGui::Dummy(ImVec2(full, lineH + 2 + h));
    if (m_hover)
        ImGui::TextWrapped("pointer: θh %.1f°, φh %.1f°, θd %.1f°; B %.4g 1/sr%s (%.2f ms)",
                           radToDeg(m_hover->angles.theta_h), radToDeg(m_hover->angles.phi_h),
                           radToDeg(m_hover->angles.theta_d), m_hover->brdf, m_hover->lit ? "" : " (unlit)", m_probeMs);
    else if (m_plotCell)
        ImGui::TextWrapped("cell θh %.0f°, φh %.0f°: magenta on the object where it is seen",
                           radToDeg(c.grid.theta_h[m_plotCell->first]), radToDeg(c.grid.phi_h[m_plotCell->second]));
    else ImGui::TextDisabled("pointer: hover the object for its angles and BRDF, a map cell for where it is seen");
    ImGui::TextDisabled("rows θh from 0° down, columns φh 0°–360°");
    ImGui::TextWrapped("colour %.2f..%.2f (viridis); residual -%.3f..+%.3f (blue: model below), RMSE %.4f", p.lo, p.hi,
                       p.residualMax, p.residualMax, p.rmse);

    // Azimuthal profiles: model as lines, measured cells as dots, one colour per θh.
    const ImVec2 q = ImGui::GetCursorScreenPos();
    const float pw = full, ph = 100.0f;
    dl->AddRect(q, ImVec2(q.x + pw, q.y + ph), ImGui::GetColorU32(ImGuiCol_Border));
    auto px = [&](std::size_t ip) { return q.x + 4 + (pw - 8) * float(ip) / std::max<std::size_t>(p.cols - 1, 1); };
    auto py = [&](double v) { return q.y + ph - 4 - (ph - 8) * float((v - p.lo) / (p.hi - p.lo)); };
    std::string legend = "profiles at θh";
    for (std::size_t k = 0; k < p.profileRows.size(); ++k) {
        const std::size_t ih = p.profileRows[k];
        const ImU32 col = toU32(plot::seriesColor(k));
        std::vector<ImVec2> line(p.cols);
        for (std::size_t ip = 0; ip < p.cols; ++ip) line[ip] = ImVec2(px(ip), py(p.model[c.grid.anisoIndex(ih, ip)]));
        dl->AddPolyline(line.data(), static_cast<int>(line.size()), col, 0, 1.5f);
        if (!p.measured.empty())
            for (std::size_t ip = 0; ip < p.cols; ++ip)
                dl->AddCircleFilled(ImVec2(px(ip), py(p.measured[c.grid.anisoIndex(ih, ip)])), 2.0f, col, 8);
        char deg[16];
        std::snprintf(deg, sizeof deg, " %.0f°", radToDeg(c.grid.theta_h[ih]));
        legend += deg;
    }
    ImGui::Dummy(ImVec2(pw, ph));
    ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
    ImGui::TextWrapped("%s; lines model, dots measured", legend.c_str());
    ImGui::PopStyleColor();
    m_plotsRect = {o.x, o.y, full, ImGui::GetCursorScreenPos().y - o.y};
}

void ViewerApp::drawStatusBar() {
    ViewerSession& s = *m_session;
    const Rect& r = m_layout.status;
    ImGui::SetNextWindowPos(ImVec2(r.x, r.y), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(r.w, r.h), ImGuiCond_Always);
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(8, 3));
    ImGui::Begin("##status", nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                     ImGuiWindowFlags_NoBringToFrontOnFocus);
    ImGui::Text("frame %5.1f ms  view %5.1f ms (tables %.2f, render %.1f)", m_frameMs, m_viewMs,
                s.frameTimes().tablesMs, s.frameTimes().renderMs);
    ImGui::SameLine();
    if (m_reduced) ImGui::TextDisabled("| drag: %d%% resolution", int(m_interactive.scale * 100 + 0.5));
    else ImGui::TextDisabled("| full resolution");
    ImGui::SameLine();
    ImGui::TextDisabled("| F1 help%s", m_turntable ? " | turntable" : "");
    if (!m_status.empty()) {
        ImGui::SameLine();
        ImGui::TextDisabled("| %s", m_status.c_str());
    }
    ImGui::End();
    ImGui::PopStyleVar();
}

void ViewerApp::drawHeader() {
    ViewerSession& s = *m_session;
    if (m_layout.header.h <= 0 || !s.hasCoating()) return;
    // Labels above the view, never on it: which mode each half shows, and of which coating.
    ImDrawList* dl = ImGui::GetBackgroundDrawList();
    const Rect& r = m_layout.header;
    const std::string name = s.coating()->name;
    auto label = [&](float x0, float w, const std::string& text) {
        const ImVec2 size = ImGui::CalcTextSize(text.c_str());
        dl->AddText(ImVec2(x0 + std::max(0.0f, 0.5f * (w - size.x)), r.y + 0.5f * (r.h - size.y)),
                    ImGui::GetColorU32(ImGuiCol_Text), text.c_str());
    };
    if (s.compare() == CompareMode::SideBySide) {
        const float half = std::floor(r.w / 2);
        label(r.x, half, std::string(renderModeName(s.mode())) + " - " + name);
        label(r.x + half, r.w - half, std::string(renderModeName(s.compareMode())) + " - " + name);
        // A filled rectangle, not a line: an antialiased line end would reach into the view.
        dl->AddRectFilled(ImVec2(r.x + half - 1, r.y), ImVec2(r.x + half, r.y + r.h),
                          ImGui::GetColorU32(ImGuiCol_Border));
    } else if (s.compare() == CompareMode::Wipe) {
        const float split = std::floor(float(s.wipe()) * r.w);
        label(r.x, split, std::string(renderModeName(s.mode())) + " - " + name + " <");
        label(r.x + split, r.w - split, "> " + std::string(renderModeName(s.compareMode())) + " - " + name);
        dl->AddRectFilled(ImVec2(r.x + split - 1, r.y), ImVec2(r.x + split + 1, r.y + r.h),
                          IM_COL32(255, 255, 255, 200));
    } else if (s.differenceStyle() == ViewerSession::DifferenceStyle::Relative) {
        // The legend: the colour bar of the stated scale, with its ends labelled.
        const std::string text = std::string("|Y(") + renderModeName(s.mode()) + ") - Y(" +
                                 renderModeName(s.compareMode()) + ")| / max, luminance - " + name + "   0%";
        const ImVec2 size = ImGui::CalcTextSize(text.c_str());
        const float barW = std::min(160.0f, std::max(40.0f, r.w - size.x - 80.0f));
        float x0 = r.x + std::max(4.0f, 0.5f * (r.w - size.x - barW - 60.0f));
        const float ty = r.y + 0.5f * (r.h - size.y);
        dl->AddText(ImVec2(x0, ty), ImGui::GetColorU32(ImGuiCol_Text), text.c_str());
        x0 += size.x + 6.0f;
        for (int i = 0; i < int(barW); ++i)
            dl->AddRectFilled(ImVec2(x0 + i, r.y + 5), ImVec2(x0 + i + 1, r.y + r.h - 5),
                              toU32(plot::mapColor(plot::ColorMap::Viridis, i / std::max(1.0f, barW - 1))));
        char top[32];
        std::snprintf(top, sizeof top, ">=%.0f%%", 100.0 * kRelativeDifferenceScale);
        dl->AddText(ImVec2(x0 + barW + 6.0f, ty), ImGui::GetColorU32(ImGuiCol_Text), top);
    } else {
        label(r.x, r.w,
              std::string("|") + renderModeName(s.mode()) + " - " + renderModeName(s.compareMode()) +
                  "| x 3, linear RGB, shown with the view's exposure - " + name);
    }
}

// While the pointer is on a cell of the slice maps: the pixels of the view whose (θh, φh) fall in
// that cell, in translucent magenta over the view (from the CPU angle map at up to 360 px; the
// view itself is not re-rendered).
void ViewerApp::drawCellHighlight() {
    ViewerSession& s = *m_session;
    if (!m_plotCell || !s.hasCoating()) return;
    const AngularGrid& g = s.coating()->grid;
    const AngleMap& map = s.angleMap(360);
    if (map.width == 0) return;
    const std::size_t ih = m_plotCell->first, ip = m_plotCell->second;
    const std::string key = std::to_string(ih) + "," + std::to_string(ip) + "," + std::to_string(map.width) + "x" +
                            std::to_string(map.height) + "#" + std::to_string(s.renderCount());
    if (key != m_overlayKey) {
        const double dTheta = g.nTheta_h() > 1 ? g.theta_h[1] - g.theta_h[0] : kPi;
        const double dPhi = 2.0 * kPi / std::max<std::size_t>(g.nPhi_h(), 1);
        std::vector<unsigned char> rgba(static_cast<std::size_t>(map.width) * map.height * 4, 0);
        for (std::size_t i = 0; i < map.theta_h.size(); ++i) {
            const double th = map.theta_h[i], ph = map.phi_h[i];
            if (!std::isfinite(th)) continue;
            const double dp = std::fabs(std::remainder(ph - g.phi_h[ip], 2.0 * kPi));
            if (std::fabs(th - g.theta_h[ih]) <= 0.5 * dTheta && dp <= 0.5 * dPhi) {
                rgba[4 * i] = 255;
                rgba[4 * i + 2] = 255;
                rgba[4 * i + 3] = 170;
            }
        }
        if (!m_overlayTex) {
            GLuint t = 0;
            glGenTextures(1, &t);
            m_overlayTex = t;
        }
        glBindTexture(GL_TEXTURE_2D, m_overlayTex);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, map.width, map.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
        glBindTexture(GL_TEXTURE_2D, 0);
        m_overlayKey = key;
    }
    const Rect& v = m_layout.view;
    ImGui::GetBackgroundDrawList()->AddImage(reinterpret_cast<ImTextureID>(static_cast<std::uintptr_t>(m_overlayTex)),
                                             ImVec2(v.x, v.y), ImVec2(v.x + v.w, v.y + v.h));
}

// The light's marker: its direction from the camera's target, drawn on a sphere just around the
// object (1.15 × half its largest bounding-box extent), so that it is in the view wherever the
// light is; projected as the renderer projects (vertical field of view, the view's aspect) with
// the camera of the last render.
double markerRadius(const Mesh& mesh) {
    const glm::dvec3 e = meshBounds(mesh).extent();
    return 1.15 * 0.5 * std::max({e.x, e.y, e.z, 1e-9});
}

std::optional<std::pair<ImVec2, bool>> ViewerApp::lightMarker() const {
    ViewerSession& s = *m_session;  // settings() has no const overload
    if (!m_showMarker || !s.hasCoating() || s.compare() == CompareMode::SideBySide || s.viewWidth() == 0)
        return std::nullopt;
    const CameraPose& p = s.renderedPose();
    const glm::dvec3 toLight = s.settings().light.position - p.target;
    if (!(glm::length(toLight) > 1e-12)) return std::nullopt;
    const glm::dvec3 fwd = glm::normalize(p.target - p.eye), right = glm::normalize(glm::cross(fwd, p.up));
    const glm::dvec3 up = glm::cross(right, fwd);
    const glm::dvec3 d = p.target + markerRadius(s.mesh()) * glm::normalize(toLight) - p.eye;
    const double z = glm::dot(d, fwd);
    if (z <= 1e-9) return std::nullopt;
    const Rect& v = m_layout.view;
    const double ty = std::tan(degToRad(p.fovYDeg) * 0.5), tx = ty * v.w / std::max(1.0f, v.h);
    const float px = v.x + float((glm::dot(d, right) / (z * tx) + 1.0) * 0.5 * v.w);
    const float py = v.y + float((1.0 - glm::dot(d, up) / (z * ty)) * 0.5 * v.h);
    const ImVec2 at(std::clamp(px, v.x + 8, v.x + v.w - 8), std::clamp(py, v.y + 8, v.y + v.h - 8));
    return std::make_pair(at, glm::dot(toLight, p.eye - p.target) > 0.0);
}

// Turns the light about the camera's target (its distance kept) towards where the pointer's ray
// meets the marker's sphere: the near side while the light faces the camera, the far side while
// it is behind the object; a ray that misses takes the sphere's outline nearest to it.
void ViewerApp::dragLight(double x, double y) {
    ViewerSession& s = *m_session;
    const CameraPose& p = s.renderedPose();
    const Rect& v = m_layout.view;
    const glm::dvec3 fwd = glm::normalize(p.target - p.eye), right = glm::normalize(glm::cross(fwd, p.up));
    const glm::dvec3 up = glm::cross(right, fwd);
    const double ty = std::tan(degToRad(p.fovYDeg) * 0.5), tx = ty * v.w / std::max(1.0f, v.h);
    const glm::dvec3 d = glm::normalize(fwd + (2.0 * (x - v.x) / std::max(1.0f, v.w) - 1.0) * tx * right +
                                        (1.0 - 2.0 * (y - v.y) / std::max(1.0f, v.h)) * ty * up);
    PointLight& light = s.settings().light;
    const glm::dvec3 c = p.target, e = p.eye - c;
    const double R = glm::length(light.position - c), Rm = markerRadius(s.mesh());
    if (!(R > 1e-12)) return;
    const bool front = glm::dot(light.position - c, e) > 0.0;
    const double b = glm::dot(d, e), disc = b * b - (glm::dot(e, e) - Rm * Rm);
    const double t = disc >= 0.0 ? (front ? -b - std::sqrt(disc) : -b + std::sqrt(disc)) : -1.0;
    glm::dvec3 u = t > 0.0 ? p.eye + d * t - c : p.eye + d * std::max(0.0, -b) - c;
    if (glm::dot(u, u) < 1e-18) return;
    const glm::dvec3 to = c + R * glm::normalize(u);
    if (glm::length(to - light.position) > 1e-12) {
        light.position = to;
        m_dirty = true;
    }
}

// The light's handle: always shown over the view (filled when the light is in front of the
// object's centre, hollow behind it), larger and ringed white under the pointer and while dragged.
void ViewerApp::drawLightMarker() {
    const auto m = lightMarker();
    if (!m) return;
    const ImVec2 at = m->first;
    const bool hot = m_lightHover || m_lightDrag;
    const float r = hot ? 9.0f : 6.0f;
    ImDrawList* dl = ImGui::GetForegroundDrawList();
    const ImU32 yellow = IM_COL32(255, 220, 80, 255);
    dl->AddCircle(at, r + 1.0f, IM_COL32(0, 0, 0, 255), 20, 3.0f);
    if (m->second) dl->AddCircleFilled(at, r, yellow, 20);
    else dl->AddCircle(at, r, yellow, 20, 2.0f);
    if (hot) {
        dl->AddCircle(at, r + 3.0f, IM_COL32(255, 255, 255, 255), 24, 1.5f);
        ImGui::SetMouseCursor(ImGuiMouseCursor_Hand);
    }
    // A dark copy one pixel down-right keeps the label readable over bright sparkle.
    const char* label = hot ? "light (drag to move)" : "light";
    dl->AddText(ImVec2(at.x + r + 6, at.y - 7), IM_COL32(0, 0, 0, 230), label);
    dl->AddText(ImVec2(at.x + r + 5, at.y - 8), yellow, label);
}

void ViewerApp::drawHelp() {
    const Rect& v = m_layout.view;
    ImGui::SetNextWindowPos(ImVec2(v.x + v.w * 0.5f, v.y + v.h * 0.5f), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
    ImGui::Begin("Keys and mouse (F1)", &m_help,
                 ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings);
    static const char* kRows[][2] = {
        {"left drag", "orbit the camera"},
        {"drag the light's marker", "move the light on its sphere"},
        {"right / middle drag", "pan"},
        {"wheel", "zoom"},
        {"F", "frame the object"},
        {"Space", "turntable on / off"},
        {"Ctrl+Z", "undo a model edit"},
        {"Ctrl+Shift+Z, Ctrl+Y", "redo"},
        {"shift + left drag", "the light, from anywhere"},
        {"F1, Esc", "this help"},
        {"drop", "a coating folder, a .gltf, a params .json"},
    };
    if (ImGui::BeginTable("keys", 2)) {
        for (const auto& row : kRows) {
            ImGui::TableNextRow();
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(row[0]);
            ImGui::TableNextColumn();
            ImGui::TextDisabled("%s", row[1]);
        }
        ImGui::EndTable();
    }
    ImGui::End();
}

}  // namespace

int runViewer(const ViewerOptions& options) {
    options.validate();
    ViewerApp app(options);
    return app.run();
}

}  // namespace anicoat
