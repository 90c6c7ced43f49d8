// Alignment fields and sweeps on llvmpipe.
// 1. Per-fragment cost of the field kinds against the uniform field, frame by frame in rounds
//    (bench::roundsMs): the sphere at 1024 × 1024 in the shift mode on the paper's grid.
// 2. A 24-frame turntable of the car at 640 × 480 (`anicoat render --sweep orbit`, one process,
//    the coating uploaded once) against 24 single `anicoat render` runs of the same frames.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "anicoat/app/coating_renderer.h"
#include "anicoat/app/headless_context.h"
#include "anicoat/core/shading/alignment_field.h"
#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/geometry/mesh.h"
#include "support/test_coating.h"
#include "bench_util.h"

using namespace anicoat;
namespace fs = std::filesystem;

namespace {

double secondsOf(const std::string& cmd) {
    const auto t0 = std::chrono::steady_clock::now();
    if (std::system(cmd.c_str()) != 0) {
        std::fprintf(stderr, "failed: %s\n", cmd.c_str());
        std::exit(1);
    }
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
    constexpr int kSize = 1024;
    Coating coating = test::analyticCoating(150, 1.0, 2, AngularGrid::paperDefault());
    coating.full.reset();
    HeadlessContext context;
    CoatingRenderer r(HeadlessContext::getProcAddress());
    r.setCoating(coating);
    r.setTable(RenderMode::Shift, modeTable(coating, RenderMode::Shift));
    r.setMode(RenderMode::Shift);
    r.setMesh(makeUvSphere(1.0, 192, 96));
    std::printf("GL: %s\n", r.limits().renderer.c_str());

    ShadingSettings base;  // the default sphere view, 1 cm per unit
    auto with = [&](const AlignmentField* f) {
        ShadingSettings s = base;
        if (f) s.field = std::make_shared<AlignmentField>(*f);
        return s;
    };
    AlignmentField uniform;
    uniform.angleDeg = 30.0;
    AlignmentField radial;
    radial.kind = FieldKind::Radial;
    radial.centre = {0.2, 0.1, 0.97};
    AlignmentField stripes;
    stripes.kind = FieldKind::Stripes;
    stripes.angleDeg = 45.0;
    stripes.angle2Deg = -45.0;
    stripes.periodMm = 3.0;
    AlignmentField swipe;
    swipe.kind = FieldKind::Swipe;
    for (int i = 0; i < 16; ++i) swipe.path.push_back({-1.0 + i / 7.5, 0.4 * std::sin(i * 0.7), 0.9});
    swipe.widthMm = 2.0;
    AlignmentField swipe4 = swipe;
    swipe4.path.resize(4);
    // The renderer bakes a swipe given without a map (bakeSwipeField); one that carries an image
    // not baked for this scale (bakedMetresPerUnit NaN) runs the exact loop over the path.
    AlignmentField swipeLoop = swipe, swipeLoop4 = swipe4;
    swipeLoop.directions = swipeLoop4.directions = std::make_shared<Image>(1, 1, 2, 0.0f);
    // Baked here once, as the renderer would on the first frame (it keeps one bake, and the
    // rounds alternate between fields).
    SwipeBakeSummary bake;
    const Mesh sphere = makeUvSphere(1.0, 192, 96);
    const AlignmentField swipeBaked = bakeSwipeField(swipe, sphere, base.metresPerUnit, {}, &bake);
    const AlignmentField swipeBaked4 = bakeSwipeField(swipe4, sphere, base.metresPerUnit);
    std::printf("swipe bake (16 points, %.1f mm wide): %dx%d texels of %.3f mm, %zu of %zu exact, %.0f ms\n",
                swipe.widthMm, bake.width, bake.height, bake.texelMm, bake.texelsExact, bake.texelsWritten, bake.ms);
    AlignmentField map;
    map.kind = FieldKind::AngleMap;
    Image deg(256, 256, 1);
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 256; ++x) deg.at(x, y, 0) = static_cast<float>(std::fmod(x * 1.7 + y * 2.3, 360.0));
    map.directions = std::make_shared<Image>(decodeAngleMap(deg, 1.0, "bench"));
    map.sizeMm = {20.0, 20.0};

    const std::vector<std::pair<const char*, ShadingSettings>> cases = {
        {"uniform field", with(&uniform)},
        {"no field (--alignment)", with(nullptr)},
        {"radial", with(&radial)},
        {"stripes", with(&stripes)},
        {"swipe (16 points, baked)", with(&swipeBaked)},
        {"swipe (4 points, baked)", with(&swipeBaked4)},
        {"swipe (16 points, exact loop)", with(&swipeLoop)},
        {"swipe (4 points, exact loop)", with(&swipeLoop4)},
        {"angle map 256x256", with(&map)}};
    std::vector<std::function<void()>> frames;
    for (const auto& c : cases) {
        const ShadingSettings s = c.second;
        frames.push_back([&r, s] {
            r.setSettings(s);
            r.render(kSize, kSize);
            r.finish();
        });
    }
    const auto res = bench::roundsMs(9, frames);
    std::printf("per-fragment cost, sphere %dx%d, shift mode, paper grid (ratio: median of per-round ratios)\n", kSize,
                kSize);
    for (std::size_t i = 0; i < cases.size(); ++i)
        bench::report(cases[i].first, res[i].medianMs, "uniform field", res[0].medianMs, res[i].medianRatioToFirst);

    if (argc > 1 && std::string(argv[1]) == "fields") return 0;  // the per-fragment section alone
    // The turntable: one process against 24.
    const fs::path dir = fs::temp_directory_path() / ("anicoat-bench-align-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    saveCoating(coating, dir / "coat");
    const std::string exe = std::string(ANICOAT_BINARY_DIR) + "/app/anicoat";
    const std::string common =
        exe + " render --coating " + (dir / "coat").string() + " --mode shift --mesh car --size 640x480 --exposure 0";
    double sweepPng = 1e30, sweepWebm = 1e30, singles = 1e30;
    for (int round = 0; round < 2; ++round) {
        sweepPng = std::min(sweepPng, secondsOf(common + " --sweep orbit:0:345:15 --out " +
                                                (dir / "seq/frame_%04d.png").string() + " > /dev/null"));
        sweepWebm = std::min(sweepWebm, secondsOf(common + " --sweep orbit:0:345:15 --out " +
                                                  (dir / "t.webm").string() + " > /dev/null"));
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < 24; ++i) {
            // The camera of sweep frame i: the default car eye turned about the vertical.
            secondsOf(common + " --sweep orbit:" + std::to_string(15 * i) + ":" + std::to_string(15 * i) +
                      ":15 --out " + (dir / ("single" + std::to_string(i) + ".png")).string() + " > /dev/null");
        }
        singles = std::min(singles, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::printf("turntable of the car, 24 frames at 640x480, shift mode (best of 2)\n");
    bench::report("sweep, one process, PNG frames", sweepPng * 1e3, "24 single renders", singles * 1e3);
    bench::report("sweep, one process, webm (VP9)", sweepWebm * 1e3, "24 single renders", singles * 1e3);
    std::error_code ec;
    fs::remove_all(dir, ec);
    return 0;
}
