// Viewer edit-to-frame on llvmpipe: one model edit (slice evaluation, composition, shift table,
// its upload) followed by the frame that shows it: the render into the renderer's float target
// and its presentation (exposure, sRGB) into an RGBA8 framebuffer of the window's size, as the
// window does, to glFinish. Floor: the same frame with no edit, measured in the same run.
// Paper-sized coating: grid 18×5×24, 150×150 tiles (the characteristic slice: all that the
// parametric mode uploads).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <ctime>
#include <functional>
#include <vector>

#include "anicoat/app/headless_context.h"
#include "anicoat/app/scene.h"
#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/shading/environment.h"
#include "support/test_coating.h"
#include "support/window_target.h"
#include "bench_util.h"
#include "anicoat/view/slice_plots.h"
#include "anicoat/view/viewer_session.h"

using namespace anicoat;

namespace {

Coating paperSizedSlices() {
    Coating c;
    c.name = "bench";
    c.grid = AngularGrid::paperDefault();
    c.tileWidthPx = c.tileHeightPx = 150;
    const AngularGrid& g = c.grid;
    const std::size_t phiStar = 2;
    CharacteristicSlice ch;
    ch.phi_h = g.phi_h[phiStar];
    ch.images.resize(g.nTheta_h() * g.nTheta_d());
    AnisotropicSlice an;
    an.values.resize(g.nTheta_h() * g.nPhi_h());
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih) {
        for (std::size_t id = 0; id < g.nTheta_d(); ++id)
            ch.images[g.charIndex(ih, id)] =
                test::analyticTile(150, test::analyticBrdf(g.theta_h[ih], g.theta_d[id], g.phi_h[phiStar], 1.0),
                                   static_cast<std::uint32_t>(g.charIndex(ih, id)));
        for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip)
            an.values[g.anisoIndex(ih, ip)] = test::analyticBrdf(g.theta_h[ih], 0.0, g.phi_h[ip], 1.0);
    }
    c.characteristic = std::move(ch);
    c.anisotropic = std::move(an);
    return c;
}

// Median CPU time of the whole process (every llvmpipe thread included) per call, ms. The shared
// machine is often loaded several times over; CPU time does not grow with the wait for a core
// and, divided by the 2 cores llvmpipe uses, estimates the wall time on an idle machine.
double medianCpuMs(int repeats, const std::function<void()>& fn) {
    const auto cpuMs = [] {
        timespec t{};
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
        return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
    };
    fn();
    std::vector<double> ms;
    for (int i = 0; i < repeats; ++i) {
        const double t0 = cpuMs();
        fn();
        ms.push_back(cpuMs() - t0);
    }
    std::sort(ms.begin(), ms.end());
    return ms[ms.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    HeadlessContext context;
    ViewerSession s(HeadlessContext::getProcAddress());
    std::printf("GL: %s, %s\n", s.renderer().limits().renderer.c_str(), s.renderer().limits().version.c_str());
    s.setCoating(paperSizedSlices());
    s.setMode(RenderMode::Parametric);

    // Anti-aliasing (2 x 2 supersampling) against none, frame by frame in rounds, at the view's
    // size in a 1280x800 window (the panel docked at 420 px, the status bar below).
    {
        test::WindowTarget window(1280, 800);
        const auto frame = [&](int factor) {
            return [&, factor] {
                s.renderer().setSupersample(factor);
                s.renderViews(860, 770, false);
                s.present(window.fbo, 860, 770);
                s.renderer().finish();
            };
        };
        const auto res = bench::roundsMs(9, {frame(1), frame(2)});
        bench::report("frame 860x770, 2x2 supersampling", res[1].medianMs, "no anti-aliasing", res[0].medianMs,
                      res[1].medianRatioToFirst);
        s.renderer().setSupersample(1);
    }
    if (argc > 1 && std::string(argv[1]) == "antialias") return 0;  // that section alone

    // Alternating values so that every edit really changes the tables.
    int n = 0;
    const auto edit = [&] { s.editParam("muPhi2Deg", (n++ % 2) ? "30" : "75"); };
    const double editMs = bench::medianMs(21, edit);
    std::printf("edit alone (slice + composition + shift table + upload): %.3f ms wall, %.3f ms CPU\n", editMs,
                medianCpuMs(21, edit));
    // The live plots follow every edit: the model's remapped slice, the residual and the ranges
    // (SlicePlotCache; drawing them is ImGui's vertex work, not measured here).
    SlicePlotCache plots;
    const auto editPlots = [&] {
        edit();
        plots.update(s.coating()->grid, &s.coating()->anisotropic->values, s.params());
    };
    bench::report("edit + slice plots update", bench::medianMs(21, editPlots), "edit alone", bench::medianMs(21, edit));

    // The hover readout: one ray against the 192-segment sphere (37k triangles), the angles and
    // the cell's B, at a pixel on the object of a 1280x800 view; floor: the B lookup alone (the
    // first probe after an edit rebuilds B, which the edit bench already pays for).
    s.renderFrame(1280, 800);
    const double probeMs = bench::medianMs(21, [&] { s.probe(640.5, 400.5); });
    const double outsideMs = bench::medianMs(21, [&] { s.probe(5.5, 5.5); });
    bench::report("hover readout (object pixel)", probeMs, "hover readout (background pixel)", outsideMs);
    // The plot-cell highlight's angle map: the mesh rasterized at 360 x 225 on the CPU, once per
    // render while the pointer is on a map (a fresh map each call here, no cache).
    {
        ShadingSettings st = s.settings();
        const CameraPose& pose = s.renderedPose();
        st.camera = {pose.eye, pose.target, pose.up, pose.fovYDeg};
        const double mapMs = bench::medianMs(9, [&] { angleMap(s.mesh(), st, 360, 225); });
        bench::report("angle map 360x225 (cell highlight, per render)", mapMs, "hover readout (object pixel)", probeMs);
    }

    // One frame of a window of winW × winH whose view renders at w × h.
    const auto measure = [&](int w, int h, const char* what, bool dragging, int winW, int winH) {
        test::WindowTarget window(winW, winH);
        const auto frame = [&] {
            s.renderViews(w, h, dragging);
            s.present(window.fbo, winW, winH);
            s.renderer().finish();
        };
        const auto editFrame = [&] {
            edit();
            frame();
        };
        const double floorMs = bench::medianMs(9, frame);
        const double ms = bench::medianMs(9, editFrame);
        char name[96], floorName[64];
        std::snprintf(name, sizeof name, "edit-to-frame %s %dx%d", what, w, h);
        std::snprintf(floorName, sizeof floorName, "frame, no edit %dx%d", w, h);
        bench::report(name, ms, floorName, floorMs);
        std::printf("    CPU time: edit-to-frame %.1f ms, frame %.1f ms (all threads); window %dx%d\n",
                    medianCpuMs(9, editFrame), medianCpuMs(9, frame), winW, winH);
    };
    // Full-size frames of the default window (1280x800) and smaller windows.
    for (const auto& [w, h] : {std::pair{1280, 800}, std::pair{640, 400}, std::pair{320, 200}})
        measure(w, h, "full", false, w, h);

    // While a slider is dragged the window renders at the adaptive resolution: let the rule
    // settle on the default window as it does over the first frames of a drag, then measure.
    InteractiveResolution res;
    {
        test::WindowTarget window(1280, 800);
        double otherMs = 0.0;
        for (int i = 0; i < 16; ++i) {
            const auto t0 = std::chrono::steady_clock::now();
            edit();
            s.renderViews(res.apply(1280), res.apply(800), true);
            res.update(s.frameTimes().renderMs, otherMs);
            s.present(window.fbo, 1280, 800);
            s.renderer().finish();
            const double frameMs =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
            otherMs = std::max(0.0, frameMs - s.frameTimes().renderMs);
        }
    }
    std::printf("adaptive drag resolution of a 1280x800 window: scale %.3f, sphere %d segments\n", res.scale,
                dragSphereSegments(res.apply(800)));
    measure(res.apply(1280), res.apply(800), "dragging", true, 1280, 800);
    // The same reduced size with the full 192-segment sphere, to show what the drag-time
    // tessellation saves.
    measure(res.apply(1280), res.apply(800), "reduced, full sphere", false, 1280, 800);

    // Environment lighting in the viewer (EnvironmentPanel): the drag frame, at the adaptive drag
    // size, with the studio cut into k lights (with and without the smooth remainder), the coat,
    // the blurred background and the ground, against the point-light drag frame in the same
    // rounds; the parts switched off one by one say what costs. Then one refinement step at full
    // size (a 16-light batch folded into the running mean) against the full point-light frame.
    {
        const int dw = res.apply(1280), dh = res.apply(800);
        test::WindowTarget window(1280, 800);
        const ShadingSettings point = s.settings();
        const auto env = studioEnvironment();
        const auto envScene = [&](int lights, bool remainder, bool coat, bool background) {
            ShadingSettings st = point;
            st.light.intensity = 0.0;
            st.environment = env;
            st.lights = environmentLights(*env, lights, 0.0, 1.0);
            if (remainder) st.lightRemainder = environmentRemainder(*env, st.lights, 0.0, 1.0);
            st.coat.enabled = coat;
            st.backgroundMode = background ? BackgroundMode::Blurred : BackgroundMode::Colour;
            st.ground = groundUnder(s.mesh());
            st.ground.enabled = background;
            return st;
        };
        const auto frameOf = [&](const ShadingSettings& st, int w, int h, bool dragging, int index) {
            return [&s, &window, st, w, h, dragging, index] {
                s.settings() = st;
                s.setAccumulation(index);
                s.renderViews(w, h, dragging);
                s.present(window.fbo, 1280, 800);
                s.renderer().finish();
            };
        };
        struct Variant {
            const char* name;
            ShadingSettings st;
        };
        const Variant variants[] = {
            {"4 lights, coat, background + ground (before)", envScene(4, false, true, true)},
            {"2 lights + remainder, coat, background + ground", envScene(2, true, true, true)},
            {"1 light + remainder, coat, background + ground", envScene(1, true, true, true)},
            {"2 lights + remainder, no coat", envScene(2, true, false, true)},
            {"2 lights + remainder, coat, no background pass", envScene(2, true, true, false)},
        };
        std::vector<std::function<void()>> fns{frameOf(point, dw, dh, true, -1)};
        for (const Variant& v : variants) fns.push_back(frameOf(v.st, dw, dh, true, -1));
        const auto r = bench::roundsMs(9, fns);
        for (std::size_t i = 0; i < std::size(variants); ++i) {
            char name[128];
            std::snprintf(name, sizeof name, "env drag %dx%d: %s", dw, dh, variants[i].name);
            bench::report(name, r[i + 1].medianMs, "point-light drag frame", r[0].medianMs,
                          r[i + 1].medianRatioToFirst);
        }
        ShadingSettings batch = envScene(16, true, true, true);
        batch.lights = environmentLightBatches(*env, 16, 1024, 0.0, 1.0)[1];
        batch.lightRemainder = environmentRemainder(*env, batch.lights, 0.0, 1.0);
        frameOf(batch, 1280, 800, false, 0)();  // the running mean's first render, at this size
        const auto full =
            bench::roundsMs(5, {frameOf(point, 1280, 800, false, -1), frameOf(batch, 1280, 800, false, 1)});
        bench::report("env refinement step 1280x800 (16 lights, accumulated)", full[1].medianMs,
                      "point-light frame 1280x800", full[0].medianMs, full[1].medianRatioToFirst);
        s.setAccumulation(-1);
        s.settings() = point;
    }
    return s.lastError().empty() ? 0 : 1;
}
