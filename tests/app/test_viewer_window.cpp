// anicoat-view in a real GLFW window under Xvfb, driven by --script: the images change where
// the action should change them (the object) and nowhere else (the background), and bad input
// never ends the session.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "anicoat/core/dataset.h"
#include "anicoat/core/image_io.h"
#include "app/test_coating.h"
#include "common/temp_dir.h"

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
            execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "640x480x24", "-nolisten", "tcp",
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

Run runViewer(const test::TempDir& dir, const std::string& script, const std::string& extraArgs = "") {
    REQUIRE_FALSE(display().empty());  // Xvfb (package xvfb) must be installed
    std::ofstream(dir / "script.txt") << script;
    // detect_leaks=0: under the sanitizer build, LeakSanitizer would turn allocations that Mesa
    // and X keep until exit into a failing status; the viewer's own memory is covered by the
    // in-process session tests.
    const std::string cmd = "ASAN_OPTIONS=detect_leaks=0 DISPLAY=" + display() + " " + kViewer.string() + " --no-recent --size 320x240 " +
                            extraArgs + " --script " + (dir / "script.txt").string() + " 2> " +
                            (dir / "stderr.txt").string();
    Run r;
    const int raw = std::system(cmd.c_str());
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    std::ifstream e(dir / "stderr.txt");
    std::stringstream ss;
    ss << e.rdbuf();
    r.stderrText = ss.str();
    return r;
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
    std::size_t objectChanged = 0;      // object pixels whose value changed by more than 1e-6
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

TEST_CASE("anicoat-view script: light, edit and alignment change the object and only the object", "[viewer][gpu][slow]") {
    test::TempDir dir("viewer-window");
    saveCoating(test::analyticCoating(32), dir / "coat");
    std::filesystem::create_directories(dir / "broken");
    std::ofstream(dir / "broken" / "coating.json") << "{ \"version\": 1, \"grid\": ";
    std::ofstream(dir / "bad.gltf") << "{ \"asset\": {\"version\": \"2.0\"}, \"meshes\": [ {\"primitives\": [ {\"attributes\": {\"POSITION\": 7}} ]} ] }";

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
                            "quit\n");
    INFO(r.stderrText);
    // Two actions failed (the broken coating and the bad mesh): reported, and the session went on.
    CHECK(r.status == 1);
    CHECK(r.stderrText.find("script.txt:12") != std::string::npos);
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
    const Run missing = runViewer(dir, "drop notes.txt\ndrop coat\nscreenshot d.exr\nquit\n",
                                  (dir / "no-such-coating").string());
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
    for (const auto& [view, window] : {std::pair{"v.png", "w.png"}, std::pair{"vs.png", "ws.png"},
                                       std::pair{"vd.png", "wd.png"}}) {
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
