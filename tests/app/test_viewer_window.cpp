// anicoat-view in a real GLFW window under Xvfb, driven by --script: the images change where
// the action should change them (the object) and nowhere else (the background), and bad input
// never ends the session.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <chrono>
#include <thread>

#include <nlohmann/json.hpp>

#include <glm/geometric.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/framework/averaging.h"
#include "anicoat/core/framework/composition.h"
#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/plot/plot.h"
#include "anicoat/core/shading/shading.h"
#include "anicoat/core/shading/alignment_field.h"
#include "support/test_coating.h"
#include "app/x11_keys.h"
#include "anicoat/view/view_state.h"
#include "support/temp_dir.h"

using namespace anicoat;

namespace {

const std::filesystem::path kViewer = std::filesystem::path(ANICOAT_BINARY_DIR) / "app" / "anicoat-view";

struct Run {
    int status = -1;
    std::string stderrText;
};

// A private X server for the whole test process: Xvfb picks a free display itself and writes
// its number to -displayfd once it accepts connections. Stopped when the process ends.
class XServer {
public:
    XServer() {
        int fds[2];
        if (pipe(fds) != 0) return;
        m_pid = fork();
        if (m_pid == 0) {
            close(fds[0]);
            const std::string fd = std::to_string(fds[1]);
            execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "1700x1100x24", "-nolisten", "tcp",
                   static_cast<char*>(nullptr));
            _exit(127);
        }
        close(fds[1]);
        char buf[32] = {};
        std::size_t n = 0;
        while (n + 1 < sizeof buf) {
            const ssize_t r = read(fds[0], buf + n, 1);
            if (r <= 0 || buf[n] == '\n') break;
            ++n;
        }
        close(fds[0]);
        buf[n] = 0;
        if (n > 0) {
            m_display = ":";
            m_display += buf;
        }
    }
    ~XServer() {
        if (m_pid > 0) {
            kill(m_pid, SIGTERM);
            waitpid(m_pid, nullptr, 0);
        }
    }
    const std::string& display() const { return m_display; }

private:
    pid_t m_pid = -1;
    std::string m_display;
};

const std::string& display() {
    static XServer server;
    return server.display();
}

std::string readText(const std::filesystem::path& p) {
    std::ifstream e(p);
    std::stringstream ss;
    ss << e.rdbuf();
    return ss.str();
}

std::string viewerCommand(const test::TempDir& dir, const std::string& script, const std::string& extraArgs,
                          const std::string& size);

Run runViewer(const test::TempDir& dir, const std::string& script, const std::string& extraArgs = "",
              const std::string& size = "320x240") {
    const std::string cmd = viewerCommand(dir, script, extraArgs, size);
    Run r;
    const int raw = std::system(cmd.c_str());
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.stderrText = readText(dir / "stderr.txt");
    return r;
}

std::string viewerCommand(const test::TempDir& dir, const std::string& script, const std::string& extraArgs,
                          const std::string& size) {
    REQUIRE_FALSE(display().empty());  // Xvfb (package xvfb) must be installed
    std::ofstream(dir / "script.txt") << script;
    // detect_leaks=0: under the sanitizer build, LeakSanitizer would turn allocations that Mesa
    // and X keep until exit into a failing status; the viewer's own memory is covered by the
    // in-process session tests.
    const std::string cmd = "ASAN_OPTIONS=detect_leaks=0 DISPLAY=" + display() + " " + kViewer.string() +
                            " --no-recent --size " + size + " " + extraArgs + " --script " +
                            (dir / "script.txt").string() + " 2> " + (dir / "stderr.txt").string();
    return cmd;
}

// Background pixels: exactly the viewer's clear colour (any shaded point differs from it).
std::vector<unsigned char> backgroundMask(const Image& img) {
    std::vector<unsigned char> m(img.pixelCount());
    const float bg[3] = {img.at(0, 0, 0), img.at(0, 0, 1), img.at(0, 0, 2)};  // a corner is background
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            m[static_cast<std::size_t>(y) * img.width() + x] =
                img.at(x, y, 0) == bg[0] && img.at(x, y, 1) == bg[1] && img.at(x, y, 2) == bg[2];
    return m;
}

struct Change {
    std::size_t backgroundChanged = 0;  // background pixels (of a) that differ in b
    std::size_t objectPixels = 0;
    std::size_t objectChanged = 0;  // object pixels whose value changed by more than 1e-6
};

Change compare(const Image& a, const Image& b) {
    REQUIRE(a.sameShape(b));
    const auto bgA = backgroundMask(a);
    Change c;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            double d = 0.0;
            for (int k = 0; k < 3; ++k) d = std::max(d, double(std::fabs(a.at(x, y, k) - b.at(x, y, k))));
            if (bgA[static_cast<std::size_t>(y) * a.width() + x]) {
                c.backgroundChanged += d != 0.0;
            } else {
                ++c.objectPixels;
                c.objectChanged += d > 1e-6;
            }
        }
    return c;
}

}  // namespace

TEST_CASE("anicoat-view script: light, edit and alignment change the object and only the object",
          "[viewer][gpu][slow]") {
    test::TempDir dir("viewer-window");
    saveCoating(test::analyticCoating(32), dir / "coat");
    std::filesystem::create_directories(dir / "broken");
    std::ofstream(dir / "broken" / "coating.json") << "{ \"version\": 1, \"grid\": ";
    std::ofstream(dir / "bad.gltf") << "{ \"asset\": {\"version\": \"2.0\"}, \"meshes\": [ {\"primitives\": [ "
                                       "{\"attributes\": {\"POSITION\": 7}} ]} ] }";

    const Run r = runViewer(dir,
                            "# the window test of docs/viewer.md\n"
                            "open coat\n"
                            "mode parametric\n"
                            "wait 2\n"
                            "screenshot s0.exr\n"
                            "light -2 2.5 4\n"
                            "screenshot s1.exr\n"
                            "edit muPhi2Deg=90\n"
                            "screenshot s2.exr\n"
                            "alignment 60\n"
                            "screenshot s3.exr\n"
                            "open broken\n"
                            "wait 1\n"
                            "screenshot s4.exr\n"
                            "mesh bad.gltf\n"
                            "screenshot s5.exr\n"
                            "undo\n"
                            "screenshot s6.exr\n"
                            "compare diff isotropic\n"
                            "screenshot s7.png\n"
                            "quit\n",
                            "--no-panel");
    INFO(r.stderrText);
    // Two actions failed (the broken coating and the bad mesh): reported, and the session went on.
    CHECK(r.status == 1);
    CHECK(r.stderrText.find("script.txt:12") != std::string::npos);  // the broken coating
    CHECK(r.stderrText.find("script.txt:15") != std::string::npos);
    for (const char* f : {"s0.exr", "s1.exr", "s2.exr", "s3.exr", "s4.exr", "s5.exr", "s6.exr", "s7.png"})
        REQUIRE(std::filesystem::exists(dir / f));

    std::vector<Image> s;
    for (const char* f : {"s0.exr", "s1.exr", "s2.exr", "s3.exr", "s4.exr", "s5.exr", "s6.exr"})
        s.push_back(readImage(dir / f));
    CHECK(s[0].width() == 320);
    CHECK(s[0].height() == 240);
    // The sphere covers a good part of the view, not all of it.
    const auto bg = backgroundMask(s[0]);
    const double bgFraction = std::count(bg.begin(), bg.end(), 1) / double(bg.size());
    CHECK(bgFraction > 0.3);
    CHECK(bgFraction < 0.9);

    // Light moved, param edited, alignment rotated: each changes many object pixels and no
    // background pixel.
    for (int i = 0; i < 3; ++i) {
        const Change c = compare(s[i], s[i + 1]);
        INFO("step " << i << " -> " << i + 1 << ": " << c.objectChanged << " of " << c.objectPixels
                     << " object pixels changed, " << c.backgroundChanged << " background pixels");
        CHECK(c.backgroundChanged == 0);
        CHECK(c.objectChanged > c.objectPixels / 10);
    }
    // The failed open and mesh left the view exactly as it was.
    CHECK(compare(s[3], s[4]).objectChanged == 0);
    CHECK(compare(s[3], s[4]).backgroundChanged == 0);
    CHECK(compare(s[3], s[5]).objectChanged == 0);
    // Undo of the edit changes the object again.
    const Change u = compare(s[3], s[6]);
    CHECK(u.backgroundChanged == 0);
    CHECK(u.objectChanged > u.objectPixels / 10);
    CHECK(readImageHeader(dir / "s7.png").width == 320);
}

TEST_CASE("anicoat-view reports a bad script and a bad coating, and opens a dropped coating", "[viewer][gpu]") {
    test::TempDir dir("viewer-args");
    const Run bad = runViewer(dir, "open\n");
    CHECK(bad.status == 1);
    CHECK(bad.stderrText.find("script.txt:1") != std::string::npos);
    // A coating that fails to load on the command line shows its error and the session goes on:
    // a coating dropped on the window afterwards opens and renders; an unknown file is refused.
    saveCoating(test::analyticCoating(16), dir / "coat");
    std::ofstream(dir / "notes.txt") << "not a coating";
    const Run missing =
        runViewer(dir, "drop notes.txt\ndrop coat\nscreenshot d.exr\nquit\n", (dir / "no-such-coating").string());
    INFO(missing.stderrText);
    CHECK(missing.status == 1);
    CHECK(missing.stderrText.find("no-such-coating") != std::string::npos);
    CHECK(missing.stderrText.find("notes.txt: not a coating folder") != std::string::npos);
    REQUIRE(std::filesystem::exists(dir / "d.exr"));
    const auto bg = backgroundMask(readImage(dir / "d.exr"));
    CHECK(std::count(bg.begin(), bg.end(), 0) > 1000);  // the sphere is there
}

TEST_CASE("anicoat-view displays what its screenshots hold: exposure, sRGB, split and difference", "[viewer][gpu]") {
    test::TempDir dir("viewer-display");
    saveCoating(test::analyticCoating(16), dir / "coat");
    const Run r = runViewer(dir,
                            "open coat\n"
                            "marker off\n"  // the window is compared with the render alone
                            "mode shift\n"
                            "exposure 1.5\n"
                            "screenshot v.png\n"
                            "window-shot w.png\n"
                            "compare side isotropic\n"
                            "screenshot vs.png\n"
                            "window-shot ws.png\n"
                            "compare diff isotropic\n"
                            "screenshot vd.png\n"
                            "window-shot wd.png\n"
                            "quit\n",
                            "--no-panel");
    INFO(r.stderrText);
    CHECK(r.status == 0);
    for (const auto& [view, window] :
         {std::pair{"v.png", "w.png"}, std::pair{"vs.png", "ws.png"}, std::pair{"vd.png", "wd.png"}}) {
        INFO(view << " vs " << window);
        const Image v = readImage(dir / view), w = readImage(dir / window);
        REQUIRE(v.sameShape(w));
        // The window's pixels come from the GPU's exposure and sRGB (present_display.frag), the
        // screenshot's from the CPU's (toDisplay): the same formula in float, so they agree to
        // rounding, at most 2 of 255 levels.
        double worst = 0.0, sum = 0.0;
        for (std::size_t i = 0; i < v.values().size(); ++i) {
            const double d = std::fabs(v.values()[i] - w.values()[i]);
            worst = std::max(worst, d);
            sum += v.values()[i];
        }
        CHECK(worst <= 2.0 / 255.0 + 1e-6);
        CHECK(sum > 0.0);
    }
}

namespace {

struct ViewRect {
    int x = 0, y = 0, w = 0, h = 0;
};

ViewRect rectOf(const nlohmann::json& j, const char* name) {
    const auto& a = j.at(name);
    return {a[0].get<int>(), a[1].get<int>(), a[2].get<int>(), a[3].get<int>()};
}

bool overlap(const ViewRect& a, const ViewRect& b) {
    return a.w > 0 && a.h > 0 && b.w > 0 && b.h > 0 && a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h &&
           b.y < a.y + a.h;
}

// "l0.json" and the like (appending, not operator+ on a literal: GCC 12 warns there, PR 105329).
std::string numbered(char prefix, int k, const char* ext) {
    std::string s(1, prefix);
    s += std::to_string(k);
    s += ext;
    return s;
}

nlohmann::json readJson(const std::filesystem::path& p) { return nlohmann::json::parse(readText(p)); }

// The window is found by its title, which it gets in its first frames: a few tries.
bool sendKeyTapRetry(const std::string& display, const std::string& title, const std::string& key, bool ctrl,
                     bool shift) {
    for (int i = 0; i < 20; ++i) {
        if (test::sendKeyTap(display, title, key, ctrl, shift)) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
}

// Largest difference, in 8-bit levels, between an image and a region of another.
double worstLevels(const Image& part, const Image& whole, int x0, int y0) {
    double worst = 0.0;
    for (int y = 0; y < part.height(); ++y)
        for (int x = 0; x < part.width(); ++x)
            for (int c = 0; c < 3; ++c)
                worst = std::max(worst, 255.0 * std::fabs(part.at(x, y, c) - whole.at(x0 + x, y0 + y, c)));
    return worst;
}

// Pixels of the column range [x0, x1) whose colour differs from the corner's (the background),
// on the border of that range, and inside it.
struct Framing {
    std::size_t borderObject = 0, inside = 0;
};
Framing framing(const Image& img, int x0, int x1) {
    const float bg[3] = {img.at(x0, 0, 0), img.at(x0, 0, 1), img.at(x0, 0, 2)};
    Framing f;
    for (int y = 0; y < img.height(); ++y)
        for (int x = x0; x < x1; ++x) {
            const bool object = img.at(x, y, 0) != bg[0] || img.at(x, y, 1) != bg[1] || img.at(x, y, 2) != bg[2];
            const bool border = x == x0 || x == x1 - 1 || y == 0 || y == img.height() - 1;
            (border ? f.borderObject : f.inside) += object;
        }
    return f;
}

}  // namespace

TEST_CASE("anicoat-view layout: the panel never covers the view, the object is framed in every comparison",
          "[viewer][gpu][slow]") {
    test::TempDir dir("viewer-layout");
    saveCoating(test::analyticCoating(16), dir / "coat");
    for (const std::string size : {"1280x800", "1600x1000"}) {
        INFO("window " << size);
        const Run r = runViewer(dir,
                                "open coat\n"
                                "marker off\n"  // the window is compared with the render alone
                                "mode parametric\n"
                                "screenshot v0.png\n"
                                "window-shot w0.png\n"
                                "layout l0.json\n"
                                "compare side shift\n"
                                "screenshot v1.png\n"
                                "window-shot w1.png\n"
                                "layout l1.json\n"
                                "compare diff shift\n"
                                "screenshot v2.png\n"
                                "window-shot w2.png\n"
                                "layout l2.json\n"
                                "mesh car\n"
                                "compare side shift\n"
                                "screenshot v3.png\n"
                                "window-shot w3.png\n"
                                "layout l3.json\n"
                                "quit\n",
                                "", size);
        INFO(r.stderrText);
        REQUIRE(r.status == 0);
        for (int k = 0; k < 4; ++k) {
            INFO("step " << k);
            const auto l = readJson(dir / numbered('l', k, ".json"));
            const ViewRect view = rectOf(l, "view"), panel = rectOf(l, "panel"), status = rectOf(l, "status"),
                           header = rectOf(l, "header");
            const int winW = l["window"][0], winH = l["window"][1];
            CHECK(winW == std::stoi(size.substr(0, size.find('x'))));
            // The parts tile the window without overlapping; the panel keeps at least 260 px.
            CHECK_FALSE(overlap(view, panel));
            CHECK_FALSE(overlap(view, status));
            CHECK_FALSE(overlap(view, header));
            CHECK_FALSE(overlap(panel, status));
            CHECK(panel.w >= 260);
            CHECK(view.x + view.w <= panel.x);
            CHECK(status.y + status.h == winH);
            CHECK(panel.x + panel.w == winW);
            // The view's pixels in the window are the screenshot's: nothing of the panel, status bar
            // or labels is drawn over them (GPU vs CPU sRGB: at most 2 levels, as the display test).
            const Image v = readImage(dir / numbered('v', k, ".png"));
            const Image w = readImage(dir / numbered('w', k, ".png"));
            REQUIRE(v.width() == view.w);
            REQUIRE(v.height() == view.h);
            CHECK(worstLevels(v, w, view.x, view.y) <= 2.0);
            // The object is fully inside the view, in each half when split: no object pixel on the
            // border of a half, plenty inside.
            const bool split = k == 1 || k == 3;
            for (int half = 0; half < (split ? 2 : 1); ++half) {
                const int x0 = split ? half * (v.width() / 2) : 0;
                const int x1 = split ? (half == 0 ? v.width() / 2 : v.width()) : v.width();
                const Framing f = framing(v, x0, x1);
                INFO("half " << half << ": " << f.borderObject << " object pixels on the border, " << f.inside
                             << " inside");
                CHECK(f.borderObject == 0);
                if (k != 2) CHECK(f.inside > std::size_t(v.height()) * (x1 - x0) / 20);
            }
        }
    }
}

TEST_CASE("anicoat-view: Ctrl+Z sent as one fast key event undoes, Ctrl+Shift+Z redoes; F1 and Space",
          "[viewer][gpu][slow]") {
    test::TempDir dir("viewer-keys");
    saveCoating(test::analyticCoating(16), dir / "coat");
    const std::string cmd = viewerCommand(dir,
                                          "open coat\n"
                                          "mode parametric\n"
                                          "screenshot a.exr\n"
                                          "edit muPhi2Deg=90\n"
                                          "screenshot b.exr\n"
                                          "sleep 5\n"
                                          "screenshot c.exr\n"
                                          "sleep 5\n"
                                          "screenshot d.exr\n"
                                          "sleep 5\n"
                                          "screenshot e.png\n"
                                          "window-shot eh.png\n"
                                          "sleep 5\n"
                                          "screenshot f.exr\n"
                                          "quit\n",
                                          "--no-panel", "320x240");
    const pid_t pid = fork();
    if (pid == 0) {
        execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
        _exit(127);
    }
    REQUIRE(pid > 0);
    auto waitFor = [&](const char* file) {
        for (int i = 0; i < 600 && !std::filesystem::exists(dir / file); ++i)
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        return std::filesystem::exists(dir / file);
    };
    // Each tap goes out while the script sleeps (rendering frames), right after the screenshot
    // before it was written.
    const bool sawB = waitFor("b.exr");
    const bool undoSent = sawB && sendKeyTapRetry(display(), "anicoat-view", "z", true, false);
    const bool sawC = waitFor("c.exr");
    const bool redoSent = sawC && sendKeyTapRetry(display(), "anicoat-view", "z", true, true);
    const bool helpSent = waitFor("d.exr") && sendKeyTapRetry(display(), "anicoat-view", "F1", false, false);
    const bool spaceSent = waitFor("eh.png") && sendKeyTapRetry(display(), "anicoat-view", "space", false, false);
    int raw = 0;
    waitpid(pid, &raw, 0);
    INFO(readText(dir / "stderr.txt"));
    CHECK(WIFEXITED(raw));
    CHECK(WEXITSTATUS(raw) == 0);
    REQUIRE(undoSent);
    REQUIRE(redoSent);
    REQUIRE(waitFor("d.exr"));
    const Image a = readImage(dir / "a.exr"), b = readImage(dir / "b.exr"), c = readImage(dir / "c.exr"),
                d = readImage(dir / "d.exr");
    CHECK(compare(a, b).objectChanged > compare(a, b).objectPixels / 10);  // the edit shows
    CHECK(compare(a, c).objectChanged == 0);                               // undone exactly
    CHECK(compare(b, d).objectChanged == 0);                               // redone exactly
    // F1: the help overlay is drawn over the view (the screenshot is the render alone).
    REQUIRE(helpSent);
    REQUIRE(waitFor("eh.png"));
    const Image e = readImage(dir / "e.png"), eh = readImage(dir / "eh.png");
    REQUIRE(e.sameShape(eh));
    std::size_t covered = 0;
    for (int y = 0; y < e.height(); ++y)
        for (int x = 0; x < e.width(); ++x) covered += std::fabs(e.at(x, y, 0) - eh.at(x, y, 0)) > 4.0f / 255;
    INFO(covered << " pixels differ under the help overlay");
    CHECK(covered > 2000);
    // Space: the turntable turns the object; the background stays but for a few silhouette
    // pixels (the 192-segment polygon outline turns with the mesh).
    REQUIRE(spaceSent);
    REQUIRE(waitFor("f.exr"));
    const Change t = compare(d, readImage(dir / "f.exr"));
    INFO(t.backgroundChanged << " background pixels changed");
    CHECK(t.backgroundChanged < 50);
    CHECK(t.objectChanged > t.objectPixels / 10);
}

TEST_CASE("anicoat-view: Fit changes the parametric render and the plots, towards the measured slice",
          "[viewer][gpu][slow]") {
    test::TempDir dir("viewer-fit");
    saveCoating(test::analyticCoating(16), dir / "coat");
    const Run r = runViewer(dir,
                            "open coat\n"
                            "mode shift\n"
                            "screenshot measured.exr\n"
                            "mode parametric\n"
                            "edit muPhi2Deg=200\n"
                            "edit a2=0.5\n"
                            "screenshot p0.exr\n"
                            "window-shot w0.png\n"
                            "layout l.json\n"
                            "fit\n"
                            "screenshot p1.exr\n"
                            "window-shot w1.png\n"
                            "quit\n",
                            "", "1280x800");
    INFO(r.stderrText);
    REQUIRE(r.status == 0);
    const Image m = readImage(dir / "measured.exr"), p0 = readImage(dir / "p0.exr"), p1 = readImage(dir / "p1.exr");
    const Change c = compare(p0, p1);
    CHECK(c.backgroundChanged == 0);
    CHECK(c.objectChanged > c.objectPixels / 10);
    // How far each is from the shift mode with the measured slice, linear and in log (the fit's
    // remapped domain is logarithmic).
    double d0 = 0.0, d1 = 0.0, l0 = 0.0, l1 = 0.0;
    for (std::size_t i = 0; i < m.values().size(); ++i) {
        d0 += std::fabs(p0.values()[i] - m.values()[i]);
        d1 += std::fabs(p1.values()[i] - m.values()[i]);
        // max(·, 0) only guards the logarithm: the footprint sampling (tile_sampling.h) never
        // renders a negative value.
        auto lg = [](float v) { return std::log(std::max(v, 0.0f) + 1e-3); };
        l0 += std::fabs(lg(p0.values()[i]) - lg(m.values()[i]));
        l1 += std::fabs(lg(p1.values()[i]) - lg(m.values()[i]));
    }
    INFO("sum |parametric - shift|: edited " << d0 << ", fitted " << d1 << "; of the logs: edited " << l0 << ", fitted "
                                             << l1);
    // In the log domain the fit works in, the fitted model renders closer to the measured slice.
    // (In linear RGB it need not: the edit here dimmed the highlight, and a dimmer highlight can
    // be nearer in absolute terms.)
    CHECK(l1 < 0.85 * l0);
    // The plots (model and residual heat maps, profiles) changed; they are inside the window.
    const auto l = readJson(dir / "l.json");
    const ViewRect plots = rectOf(l, "plots"), panel = rectOf(l, "panel");
    REQUIRE(plots.w > 100);
    CHECK(plots.x >= panel.x);
    CHECK(plots.y + 150 <= panel.y + panel.h);  // at least the heat maps are on screen
    const Image w0 = readImage(dir / "w0.png"), w1 = readImage(dir / "w1.png");
    std::size_t changed = 0, total = 0;
    for (int y = plots.y; y < std::min(plots.y + plots.h, panel.y + panel.h); ++y)
        for (int x = plots.x; x < plots.x + plots.w; ++x) {
            ++total;
            double d = 0.0;
            for (int k = 0; k < 3; ++k) d = std::max(d, double(std::fabs(w0.at(x, y, k) - w1.at(x, y, k))));
            changed += d > 0.0;
        }
    INFO(changed << " of " << total << " plot pixels changed");
    CHECK(changed > total / 20);
}

TEST_CASE("anicoat render --scene renders the viewer's saved scene as the viewer showed it", "[viewer][gpu][slow]") {
    test::TempDir dir("viewer-scene");
    saveCoating(test::analyticCoating(16), dir / "coat");
    const Run r = runViewer(dir,
                            "open coat\n"
                            "mode parametric\n"
                            "edit muPhi2Deg=120\n"
                            "light -2 2.5 4 40\n"
                            "alignment 30\n"
                            "exposure 0.7\n"
                            "camera orbit 25 10\n"
                            "screenshot v.png\n"
                            "save-scene scene.json\n"
                            "quit\n",
                            "--no-panel", "400x300");
    INFO(r.stderrText);
    REQUIRE(r.status == 0);
    const std::filesystem::path anicoat = std::filesystem::path(ANICOAT_BINARY_DIR) / "app" / "anicoat";
    const std::string render = anicoat.string() + " render --scene " + (dir / "scene.json").string() + " --out " +
                               (dir / "r.png").string() + " > /dev/null 2> " + (dir / "render-err.txt").string();
    REQUIRE(std::system(render.c_str()) == 0);
    const Image v = readImage(dir / "v.png"), out = readImage(dir / "r.png");
    REQUIRE(out.sameShape(v));
    const double worst = worstLevels(v, out, 0, 0);
    INFO("worst difference " << worst << " levels");
    CHECK(worst <= 1.0 + 1e-6);
    // Any size: a larger picture of the same scene.
    const std::string big = anicoat.string() + " render --scene " + (dir / "scene.json").string() +
                            " --size 800x600 --out " + (dir / "big.png").string() + " > /dev/null";
    REQUIRE(std::system(big.c_str()) == 0);
    CHECK(readImageHeader(dir / "big.png").width == 800);
    // A broken scene file: one line naming the file and the field, non-zero exit.
    std::ofstream(dir / "bad.json") << R"({"version": 1, "coating": {"dir": "coat"}, "mesh": {"name": "sphere"}})";
    const std::string bad = anicoat.string() + " render --scene " + (dir / "bad.json").string() + " --out " +
                            (dir / "x.png").string() + " > /dev/null 2> " + (dir / "bad-err.txt").string();
    CHECK(std::system(bad.c_str()) != 0);
    const std::string err = readText(dir / "bad-err.txt");
    CHECK(err.find("bad.json") != std::string::npos);
    CHECK(err.find("camera") != std::string::npos);
}

TEST_CASE("anicoat-view: a script error shows in the panel and in the exit status", "[viewer][gpu]") {
    test::TempDir dir("viewer-error");
    saveCoating(test::analyticCoating(16), dir / "coat");
    const Run r = runViewer(dir,
                            "open coat\n"
                            "window-shot e0.png\n"
                            "layout l.json\n"
                            "edit nosuch=1\n"
                            "window-shot e1.png\n"
                            "quit\n",
                            "", "1280x800");
    CHECK(r.status == 1);
    CHECK(r.stderrText.find("script.txt:4") != std::string::npos);
    CHECK(r.stderrText.find("nosuch") != std::string::npos);
    const ViewRect panel = rectOf(readJson(dir / "l.json"), "panel");
    // The panel's error text colour (1, 0.45, 0.4) at its top (above the plots, whose residual
    // map has reds of its own): present after the failure, absent before.
    const ViewRect plots = rectOf(readJson(dir / "l.json"), "plots");
    auto errorPixels = [&](const Image& img) {
        std::size_t n = 0;
        for (int y = panel.y; y < std::min(panel.y + 80, plots.y); ++y)
            for (int x = panel.x; x < panel.x + panel.w; ++x)
                n += img.at(x, y, 0) > 0.9f && std::fabs(img.at(x, y, 1) - 0.45f) < 0.06f &&
                     std::fabs(img.at(x, y, 2) - 0.4f) < 0.06f;
        return n;
    };
    const std::size_t before = errorPixels(readImage(dir / "e0.png")), after = errorPixels(readImage(dir / "e1.png"));
    INFO("error-coloured panel pixels: before " << before << ", after " << after);
    CHECK(before == 0);
    CHECK(after > 50);
}

TEST_CASE("anicoat-view hover readout: the angles and BRDF of the CPU geometry at that pixel", "[viewer][gpu]") {
    test::TempDir dir("viewer-probe");
    const Coating coat = test::analyticCoating(16);
    saveCoating(coat, dir / "coat");
    // Pixels on the object away from the highlight (where φh is ill-conditioned), and one outside.
    const std::vector<std::pair<int, int>> pixels = {{150, 120}, {260, 180}, {200, 90}, {120, 200}};
    std::string script = "open coat\nmode parametric\nalignment 20\nscreenshot v.exr\nsave-scene scene.json\n";
    for (std::size_t i = 0; i < pixels.size(); ++i)
        script += "probe " + std::to_string(pixels[i].first) + " " + std::to_string(pixels[i].second) + " " +
                  numbered('p', static_cast<int>(i), ".json") + "\n";
    script += "probe 3 3 bg.json\nquit\n";
    const Run r = runViewer(dir, script, "--no-panel", "400x300");
    INFO(r.stderrText);
    REQUIRE(r.status == 0);
    const auto scene = readJson(dir / "scene.json");
    auto vec3 = [&](const nlohmann::json& a) {
        return glm::dvec3(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
    };
    ShadingSettings s;
    s.camera = {vec3(scene["camera"]["eye"]), vec3(scene["camera"]["target"]), vec3(scene["camera"]["up"]),
                scene["camera"]["fovYDeg"].get<double>()};
    s.light.position = vec3(scene["lights"][0]["position"]);
    s.alignmentDeg = scene["alignment"]["deg"].get<double>();
    s.axis = AnisotropyAxis::UvTangent;
    CHECK(s.alignmentDeg == 20.0);
    const AnisoModelParams params = paramsFromJson(scene["mode"]["model"]);
    const AngularGrid& g = coat.grid;
    const std::vector<double> b =
        composeBrdf(g, characteristicBrdf(coat), evaluateSlice(params, g), characteristicPhiIndex(coat));
    const int W = 400, H = 300;
    for (std::size_t i = 0; i < pixels.size(); ++i) {
        const auto p = readJson(dir / numbered('p', static_cast<int>(i), ".json"));
        INFO("pixel " << pixels[i].first << ", " << pixels[i].second << ": " << p.dump());
        REQUIRE(p["hit"].get<bool>());
        // The CPU geometry of that pixel centre, as renderSphereCpu casts it: the analytic unit
        // sphere, its normal and uv tangent (makeUvSphere), the shading frame, the angles.
        const glm::dvec3 fwd = glm::normalize(s.camera.target - s.camera.eye);
        const glm::dvec3 right = glm::normalize(glm::cross(fwd, s.camera.up)), up = glm::cross(right, fwd);
        const double ty = std::tan(degToRad(s.camera.fovYDeg) / 2), tx = ty * W / H;
        const double x = (2.0 * (pixels[i].first + 0.5) / W - 1.0) * tx,
                     y = (1.0 - 2.0 * (pixels[i].second + 0.5) / H) * ty;
        const glm::dvec3 d = glm::normalize(fwd + x * right + y * up), o = s.camera.eye;
        const double bq = glm::dot(o, d), disc = bq * bq - (glm::dot(o, o) - 1.0);
        REQUIRE(disc > 0.0);
        const glm::dvec3 pos = o + (-bq - std::sqrt(disc)) * d, n = glm::normalize(pos);
        double phi = std::atan2(-n.z, n.x);
        if (phi < 0.0) phi += 2.0 * kPi;
        const ShadingFrame f = shadingFrame(n, {-std::sin(phi), 0.0, -std::cos(phi)}, s);
        const glm::dvec3 wi = glm::normalize(s.light.position - pos), wo = glm::normalize(o - pos);
        const LookupAngles a = lookupAngles({glm::dot(wi, f.t), glm::dot(wi, f.b), glm::dot(wi, f.n)},
                                            {glm::dot(wo, f.t), glm::dot(wo, f.b), glm::dot(wo, f.n)});
        // The viewer intersects the 192-segment triangle mesh the GPU draws: within 0.3 degrees.
        CHECK(p["thetaHDeg"].get<double>() == Approx(radToDeg(a.theta_h)).margin(0.3));
        CHECK(p["thetaDDeg"].get<double>() == Approx(radToDeg(a.theta_d)).margin(0.3));
        const double dphi = std::remainder(p["phiHDeg"].get<double>() - radToDeg(a.phi_h), 360.0);
        CHECK(std::fabs(dphi) < 0.5);
        // B of the reported cell, and the cell nearest the angles.
        const auto cell = p["cell"];
        const std::size_t ih = cell[0], id = cell[1], ip = cell[2];
        CHECK(std::fabs(g.theta_h[ih] - a.theta_h) <= 0.5 * (g.theta_h[1] - g.theta_h[0]) + degToRad(0.3));
        CHECK(std::fabs(g.theta_d[id] - a.theta_d) <= 0.5 * (g.theta_d[1] - g.theta_d[0]) + degToRad(0.3));
        REQUIRE(p["lit"].get<bool>());
        // 1e-4: the params reach the test through the scene file's degrees and back.
        CHECK(p["brdf"].get<double>() == Approx(b[g.fullIndex(ih, id, ip)]).epsilon(1e-4));
    }
    const auto bg = readJson(dir / "bg.json");
    CHECK(bg["inView"].get<bool>());
    CHECK_FALSE(bg["hit"].get<bool>());
}

TEST_CASE("anicoat-view wipe: each mode left and right of the line, as displayed", "[viewer][gpu]") {
    test::TempDir dir("viewer-wipe");
    saveCoating(test::analyticCoating(16), dir / "coat");
    const Run r = runViewer(dir,
                            "open coat\n"
                            "marker off\n"  // the window is compared with the render alone
                            "exposure 0\n"
                            "mode shift\n"
                            "screenshot a.exr\n"
                            "mode isotropic\n"
                            "screenshot b.exr\n"
                            "mode shift\n"
                            "compare wipe isotropic\n"
                            "wipe 0.4\n"
                            "screenshot w.exr\n"
                            "screenshot w.png\n"
                            "window-shot ws.png\n"
                            "quit\n",
                            "--no-panel");
    INFO(r.stderrText);
    REQUIRE(r.status == 0);
    const Image a = readImage(dir / "a.exr"), b = readImage(dir / "b.exr"), w = readImage(dir / "w.exr");
    REQUIRE(w.sameShape(a));
    const int split = 128;  // 0.4 of 320
    double leftA = 0.0, rightB = 0.0, ab = 0.0;
    for (int y = 0; y < w.height(); ++y)
        for (int x = 0; x < w.width(); ++x)
            for (int c = 0; c < 3; ++c) {
                const double d = std::fabs(w.at(x, y, c) - (x < split ? a : b).at(x, y, c));
                (x < split ? leftA : rightB) = std::max(x < split ? leftA : rightB, d);
                ab = std::max(ab, double(std::fabs(a.at(x, y, c) - b.at(x, y, c))));
            }
    CHECK(ab > 1e-3);  // the two modes differ, so the check below can fail
    CHECK(leftA == 0.0);
    CHECK(rightB == 0.0);
    // What the window shows is the screenshot (GPU vs CPU sRGB, at most 2 levels).
    CHECK(worstLevels(readImage(dir / "w.png"), readImage(dir / "ws.png"), 0, 0) <= 2.0);
}

TEST_CASE("anicoat-view false-colour difference: the relative difference on its stated scale, as displayed",
          "[viewer][gpu]") {
    test::TempDir dir("viewer-relative");
    saveCoating(test::analyticCoating(16), dir / "coat");
    const Run r = runViewer(dir,
                            "open coat\n"
                            "marker off\n"  // the window is compared with the render alone
                            "mode shift\n"
                            "screenshot a.exr\n"
                            "mode isotropic\n"
                            "screenshot b.exr\n"
                            "mode shift\n"
                            "compare relative isotropic\n"
                            "screenshot d.png\n"
                            "window-shot dw.png\n"
                            "compare relative shift\n"
                            "screenshot self.png\n"
                            "quit\n",
                            "--no-panel");
    INFO(r.stderrText);
    REQUIRE(r.status == 0);
    // The screenshot is relativeDifference of the two modes' linear frames (8-bit rounding).
    const Image expected = relativeDifference(readImage(dir / "a.exr"), readImage(dir / "b.exr"));
    const Image d = readImage(dir / "d.png");
    // 0.5: the 8-bit rounding; 1e-4 of a level: the display shader's float arithmetic (a float
    // step of a value near 1 is 255 · 2^-24 ≈ 1.5e-5 levels, and the ratio takes a few).
    CHECK(worstLevels(d, expected, 0, 0) <= 0.5 + 1e-4);
    // The window shows exactly those 8-bit values.
    CHECK(worstLevels(d, readImage(dir / "dw.png"), 0, 0) == 0.0);
    // A mode against itself is the bottom of the scale everywhere; against another, not.
    const plot::Rgb zero = plot::mapColor(plot::ColorMap::Viridis, 0.0);
    const Image self = readImage(dir / "self.png");
    std::size_t nonZero = 0, differing = 0;
    for (int y = 0; y < self.height(); ++y)
        for (int x = 0; x < self.width(); ++x) {
            nonZero +=
                std::fabs(self.at(x, y, 0) - zero.r) > 0.5f / 255 || std::fabs(self.at(x, y, 1) - zero.g) > 0.5f / 255;
            differing +=
                std::fabs(d.at(x, y, 0) - zero.r) > 0.5f / 255 || std::fabs(d.at(x, y, 1) - zero.g) > 0.5f / 255;
        }
    CHECK(nonZero == 0);
    CHECK(differing > 1000);
}

TEST_CASE("anicoat-view: hovering a cell of the slice maps shows on the object where it is seen",
          "[viewer][gpu][slow]") {
    test::TempDir dir("viewer-cell");
    saveCoating(test::analyticCoating(16), dir / "coat");
    const std::string cmd = viewerCommand(dir,
                                          "open coat\n"
                                          "mode parametric\n"
                                          "screenshot v.png\n"
                                          "layout l.json\n"
                                          "sleep 6\n"
                                          "window-shot w.png\n"
                                          "quit\n",
                                          "", "1280x800");
    const pid_t pid = fork();
    if (pid == 0) {
        execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
        _exit(127);
    }
    REQUIRE(pid > 0);
    for (int i = 0; i < 600 && !std::filesystem::exists(dir / "l.json"); ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the layout file is complete
    bool moved = false;
    ViewRect plots;
    if (std::filesystem::exists(dir / "l.json")) {
        plots = rectOf(readJson(dir / "l.json"), "plots");
        // The measured map's cell at about a third of its width, a quarter of its height: a
        // (θh, φh) that the lit sphere shows.
        moved = test::movePointer(display(), "anicoat-view", plots.x + plots.w / 9, plots.y + 40);
    }
    int raw = 0;
    waitpid(pid, &raw, 0);
    INFO(readText(dir / "stderr.txt"));
    CHECK(WIFEXITED(raw));
    CHECK(WEXITSTATUS(raw) == 0);
    REQUIRE(moved);
    const auto l = readJson(dir / "l.json");
    const ViewRect view = rectOf(l, "view");
    const Image v = readImage(dir / "v.png"), w = readImage(dir / "w.png");
    // Magenta over the view where the cell is seen; the render itself is all greys.
    std::size_t magenta = 0, inRender = 0;
    for (int y = 0; y < view.h; ++y)
        for (int x = 0; x < view.w; ++x) {
            auto isMagenta = [](const Image& img, int px, int py) {
                return img.at(px, py, 0) > img.at(px, py, 1) + 0.3f && img.at(px, py, 2) > img.at(px, py, 1) + 0.3f;
            };
            magenta += isMagenta(w, view.x + x, view.y + y);
            inRender += isMagenta(v, x, y);
        }
    INFO(magenta << " magenta pixels over the view");
    CHECK(inRender == 0);
    CHECK(magenta > 50);
    CHECK(magenta < std::size_t(view.w) * view.h / 4);  // a part of the object, not all of it
}

namespace {

std::vector<double> layoutMarker(const std::filesystem::path& p) {
    const auto j = nlohmann::json::parse(readText(p));
    if (!j.contains("lightMarker")) return {};
    return {j["lightMarker"][0].get<double>(), j["lightMarker"][1].get<double>()};
}

// A press, a drag in small steps and a release of the left button through real X events.
bool dragPointer(int x0, int y0, int x1, int y1, bool ctrl) {
    const std::string& d = display();
    bool ok = test::movePointer(d, "anicoat-view", x0, y0);
    std::this_thread::sleep_for(std::chrono::milliseconds(400));  // a few frames see the hover
    if (ctrl) ok = ok && test::sendModifier(d, "anicoat-view", "Control_L", true);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ok = ok && test::sendLeftButton(d, "anicoat-view", x0, y0, true, ctrl);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    for (int i = 1; i <= 10 && ok; ++i) {
        ok = test::movePointer(d, "anicoat-view", x0 + (x1 - x0) * i / 10, y0 + (y1 - y0) * i / 10);
        std::this_thread::sleep_for(std::chrono::milliseconds(150));
    }
    // Long enough for a frame on a loaded machine to see the last position with the button down.
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    ok = ok && test::sendLeftButton(d, "anicoat-view", x1, y1, false, ctrl);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    if (ctrl) ok = ok && test::sendModifier(d, "anicoat-view", "Control_L", false);
    return ok;
}

}  // namespace

TEST_CASE("anicoat-view: dragging the light's marker moves the light on its sphere, as the scene file records",
          "[viewer][gpu][slow]") {
    test::TempDir dir("viewer-light");
    saveCoating(test::analyticCoating(16), dir / "coat");
    const std::string cmd = viewerCommand(dir,
                                          "open coat\n"
                                          "mode isotropic\n"
                                          "light 1.2 1.0 4\n"
                                          "wait 2\n"
                                          "save-scene a.json\n"
                                          "layout la.json\n"
                                          "sleep 10\n"
                                          "save-scene b.json\n"
                                          "layout lb.json\n"
                                          "window-shot w.png\n"
                                          "quit\n",
                                          "--no-panel", "400x300");
    const pid_t pid = fork();
    if (pid == 0) {
        execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
        _exit(127);
    }
    REQUIRE(pid > 0);
    auto waitFor = [&](const char* file) {
        for (int i = 0; i < 600 && !std::filesystem::exists(dir / file); ++i)
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        return std::filesystem::exists(dir / file);
    };
    const bool sawA = waitFor("la.json");
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    const std::vector<double> m0 = sawA ? layoutMarker(dir / "la.json") : std::vector<double>{};
    const int tx = m0.empty() ? 0 : int(std::lround(m0[0])) - 70, ty = m0.empty() ? 0 : int(std::lround(m0[1])) + 50;
    const bool dragged = !m0.empty() && dragPointer(int(std::lround(m0[0])), int(std::lround(m0[1])), tx, ty, false);
    int raw = 0;
    waitpid(pid, &raw, 0);
    INFO(readText(dir / "stderr.txt"));
    REQUIRE(sawA);
    REQUIRE(m0.size() == 2);
    REQUIRE(dragged);
    CHECK(WIFEXITED(raw));
    CHECK(WEXITSTATUS(raw) == 0);
    REQUIRE(waitFor("lb.json"));
    const auto a = nlohmann::json::parse(readText(dir / "a.json")), b = nlohmann::json::parse(readText(dir / "b.json"));
    auto v3 = [](const nlohmann::json& v) {
        return glm::dvec3(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
    };
    const glm::dvec3 la = v3(a["lights"][0]["position"]), lb = v3(b["lights"][0]["position"]);
    const glm::dvec3 c = v3(a["camera"]["target"]);
    const std::vector<double> m1 = layoutMarker(dir / "lb.json");
    REQUIRE(m1.size() == 2);
    const double turn =
        radToDeg(std::acos(std::clamp(glm::dot(glm::normalize(la - c), glm::normalize(lb - c)), -1.0, 1.0)));
    INFO("light (" << la.x << ", " << la.y << ", " << la.z << ") -> (" << lb.x << ", " << lb.y << ", " << lb.z
                   << "), turned " << turn << " deg about the target; marker (" << m0[0] << ", " << m0[1] << ") -> ("
                   << m1[0] << ", " << m1[1] << "), pointer released at (" << tx << ", " << ty << ")");
    WARN("light turned " << turn << " deg; marker now " << std::hypot(m1[0] - tx, m1[1] - ty)
                         << " px from where the pointer was released");
    CHECK(glm::length(lb - c) == Approx(glm::length(la - c)).epsilon(1e-6));  // on its sphere
    CHECK(turn > 5.0);
    // Left and down on the screen: the light went towards the camera's left and down.
    CHECK(lb.x < la.x);
    CHECK(lb.y < la.y);
    // The marker followed the pointer (the release point, within a pixel or two).
    CHECK(std::hypot(m1[0] - tx, m1[1] - ty) < 2.5);
}

TEST_CASE(
    "anicoat-view alignment panel: pick a pattern, ctrl+drag its centre, tune it, save it, and "
    "anicoat render --alignment-field renders the saved file as the viewer showed it",
    "[viewer][gpu][slow][alignment]") {
    test::TempDir dir("viewer-field");
    saveCoating(test::analyticCoating(16), dir / "coat");
    const std::string cmd = viewerCommand(dir,
                                          "open coat\n"
                                          "mode shift\n"
                                          "field concentric\n"
                                          "wait 2\n"
                                          "layout l.json\n"
                                          "sleep 10\n"
                                          "field-set rotationDeg=25\n"
                                          "wait 2\n"
                                          "screenshot v.exr\n"
                                          "window-shot w.png\n"
                                          "field-save f.json\n"
                                          "save-scene s.json\n"
                                          "quit\n",
                                          "", "800x500");
    const pid_t pid = fork();
    if (pid == 0) {
        execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
        _exit(127);
    }
    REQUIRE(pid > 0);
    auto waitFor = [&](const char* file) {
        for (int i = 0; i < 600 && !std::filesystem::exists(dir / file); ++i)
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        return std::filesystem::exists(dir / file);
    };
    const bool sawLayout = waitFor("l.json");
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    nlohmann::json layout;
    if (sawLayout) layout = nlohmann::json::parse(readText(dir / "l.json"));
    const auto view = sawLayout ? layout["view"] : nlohmann::json::array({0, 0, 0, 0});
    const int vx = view[0].get<int>(), vy = view[1].get<int>(), vw = view[2].get<int>(), vh = view[3].get<int>();
    // From the sphere's middle to a point up and right of it, with ctrl held.
    const int x0 = vx + vw / 2, y0 = vy + vh / 2, x1 = x0 + vw / 10, y1 = y0 - vh / 10;
    const bool dragged = sawLayout && dragPointer(x0, y0, x1, y1, true);
    int raw = 0;
    waitpid(pid, &raw, 0);
    INFO(readText(dir / "stderr.txt"));
    REQUIRE(sawLayout);
    REQUIRE(dragged);
    CHECK(WIFEXITED(raw));
    CHECK(WEXITSTATUS(raw) == 0);
    REQUIRE(waitFor("s.json"));

    // The saved field: the pattern picked, the tuned rotation, the centre where the drag ended
    // (on the unit sphere, up and right of its middle as seen by the camera).
    const AlignmentField f = loadAlignmentField(dir / "f.json");
    const auto scene = nlohmann::json::parse(readText(dir / "s.json"));
    auto v3 = [](const nlohmann::json& v) {
        return glm::dvec3(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
    };
    const glm::dvec3 eye = v3(scene["camera"]["eye"]), target = v3(scene["camera"]["target"]),
                     up = v3(scene["camera"]["up"]);
    const double fov = scene["camera"]["fovYDeg"].get<double>();
    const glm::dvec3 fwd = glm::normalize(target - eye), right = glm::normalize(glm::cross(fwd, up)),
                     camUp = glm::cross(right, fwd);
    INFO("field " << fieldKindName(f.kind) << ", rotation " << f.rotationDeg << ", centre (" << f.centre.x << ", "
                  << f.centre.y << ", " << f.centre.z << ")");
    CHECK(f.kind == FieldKind::Concentric);
    CHECK(f.rotationDeg == 25.0);
    CHECK(glm::length(f.centre) == Approx(1.0).margin(5e-3));
    CHECK(glm::dot(f.centre - target, right) > 0.05);
    CHECK(glm::dot(f.centre - target, camUp) > 0.05);
    // The centre is the surface point under the release pixel: its projection is that pixel.
    {
        const glm::dvec3 d = f.centre - eye;
        const double z = glm::dot(d, fwd), ty = std::tan(degToRad(fov) * 0.5), tx = ty * vw / double(vh);
        const double px = vx + (glm::dot(d, right) / (z * tx) + 1.0) * 0.5 * vw,
                     py = vy + (1.0 - glm::dot(d, camUp) / (z * ty)) * 0.5 * vh;
        INFO("centre projects to (" << px << ", " << py << "), released at (" << x1 << ", " << y1 << ")");
        CHECK(std::hypot(px - (x1 + 0.5), py - (y1 + 0.5)) < 1.5);
    }

    // The command line with the saved alignment.json, the scene's camera and light, at the view's size.
    const std::filesystem::path anicoat = std::filesystem::path(ANICOAT_BINARY_DIR) / "app" / "anicoat";
    const Image v = readImage(dir / "v.exr");
    auto csv = [](const glm::dvec3& a) {
        std::ostringstream o;
        o.precision(17);
        o << a.x << "," << a.y << "," << a.z;
        return o.str();
    };
    std::ostringstream common;
    common.precision(17);
    common << anicoat.string() << " render --coating " << (dir / "coat").string() << " --mode shift --size "
           << v.width() << "x" << v.height() << " --camera " << csv(eye) << "," << csv(target) << "," << csv(up) << ","
           << fov << " --light " << csv(v3(scene["lights"][0]["position"])) << ","
           << scene["lights"][0]["intensity"].get<double>() << " --scale "
           << scene["alignment"].value("metresPerUnit", 0.01) << " --background "
           << csv(v3(scene["background"]["rgb"]));
    const std::string withField = common.str() + " --alignment-field " + (dir / "f.json").string() + " --out " +
                                  (dir / "r.exr").string() + " > /dev/null 2> " + (dir / "r-err.txt").string();
    const std::string without = common.str() + " --out " + (dir / "plain.exr").string() + " > /dev/null 2>&1";
    INFO(withField);
    REQUIRE(std::system(withField.c_str()) == 0);
    REQUIRE(std::system(without.c_str()) == 0);
    const Image r = readImage(dir / "r.exr"), plain = readImage(dir / "plain.exr");
    REQUIRE(r.sameShape(v));
    auto relDiff = [](const Image& a, const Image& b) {
        double num = 0.0, den = 0.0;
        for (std::size_t i = 0; i < a.values().size(); ++i) {
            num += std::fabs(a.values()[i] - b.values()[i]);
            den += std::fabs(b.values()[i]);
        }
        return num / std::max(den, 1e-30);
    };
    const double same = relDiff(r, v), other = relDiff(plain, v);
    WARN("anicoat render --alignment-field vs the viewer: " << same << " mean relative difference; without the field "
                                                            << other);
    CHECK(same < 1e-3);
    CHECK(other > 0.05);
}
