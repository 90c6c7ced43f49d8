// Renderer speed on llvmpipe: ms per 1024×1024 frame of the sphere in every mode, next to the
// floor (eight plain mipmapped texture-array fetches per fragment on the same mesh and atlas,
// measured in the same run), plus each mode's upload time and texture memory.
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "anicoat/app/coating_renderer.h"
#include "anicoat/app/headless_context.h"
#include "anicoat/app/scene.h"
#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/shading/environment.h"
#include "support/test_coating.h"
#include "bench_util.h"

using namespace anicoat;

namespace {

// The renderer's current mode, the plain floor and the floor with per-pixel layers, frame by
// frame for 9 rounds; ratios are the medians of the per-round ratios, so a change of machine
// load hits all three alike.
void reportAgainstFloors(const char* name, CoatingRenderer& r, int size) {
    const auto frame = [&r, size](bool floor, bool perPixelLayers) {
        return [&r, size, floor, perPixelLayers] {
            if (floor) r.renderFloor(size, size, perPixelLayers);
            else r.render(size, size);
            r.finish();
        };
    };
    const auto res = bench::roundsMs(9, {frame(false, false), frame(true, false), frame(true, true)});
    bench::report(name, res[0].medianMs, "8-fetch array shader", res[1].medianMs, 1.0 / res[1].medianRatioToFirst);
    bench::report("", res[0].medianMs, "8 fetches, per-pixel layers", res[2].medianMs, 1.0 / res[2].medianRatioToFirst);
}

// The footprint-statistics sampling (tile_sampling.h: stochastic cell offsets, capped lod, the
// variance gain over the mean table) against the plain repeated lookup, frame by frame in the
// same run at 1024²: the sphere in the reference and shift modes and the car in shift. Then the
// car's geometry share: the same car frame at 1/256 of the pixels (fragment work negligible,
// vertex and triangle setup unchanged) against the full frame.
void benchFootprintAndCar(CoatingRenderer& r, const Coating& coating, int size) {
    const SceneMesh sphere = loadSceneMesh("sphere"), car = loadSceneMesh("car");
    const auto frames = [&r](const ShadingSettings& base, int w, int h) {
        std::vector<std::function<void()>> f;
        for (bool on : {true, false})
            f.push_back([&r, base, on, w, h] {
                ShadingSettings s = base;
                s.footprintStatistics = on;
                r.setSettings(s);
                r.render(w, h);
                r.finish();
            });
        return f;
    };
    const AnisoModelParams params;
    r.setTable(RenderMode::Shift, modeTable(coating, RenderMode::Shift, &params));
    for (RenderMode mode : {RenderMode::Reference, RenderMode::Shift}) {
        r.setMode(mode);
        r.setMesh(sphere.mesh);
        const auto res = bench::roundsMs(9, frames(defaultSettings(sphere), size, size));
        char name[96];
        std::snprintf(name, sizeof name, "footprint sampling, sphere %s %dx%d", renderModeName(mode), size, size);
        bench::report(name, res[0].medianMs, "plain lookup", res[1].medianMs, 1.0 / res[1].medianRatioToFirst);
    }
    r.setMode(RenderMode::Shift);
    r.setMesh(car.mesh);
    const ShadingSettings carSettings = defaultSettings(car);
    const auto res = bench::roundsMs(9, frames(carSettings, size, size));
    char name[96];
    std::snprintf(name, sizeof name, "footprint sampling, car shift %dx%d", size, size);
    bench::report(name, res[0].medianMs, "plain lookup", res[1].medianMs, 1.0 / res[1].medianRatioToFirst);
    // Geometry share: the car's full frame against the car at 64 × 64 pixels minus a
    // 12-triangle mesh at 64 × 64 (what remains is the car's vertex and triangle work; the
    // frame's fixed costs cancel), round by round.
    r.setSettings(carSettings);
    Coating slices = coating;
    slices.full.reset();
    CoatingRenderer small(HeadlessContext::getProcAddress());
    small.setCoating(slices);
    small.setTable(RenderMode::Shift, modeTable(slices, RenderMode::Shift, &params));
    small.setMode(RenderMode::Shift);
    small.setMesh(makeUvSphere(1.0, 3, 2));
    small.setSettings(carSettings);
    const auto g = bench::roundsMs(9, {[&r, size] {
                                           r.render(size, size);
                                           r.finish();
                                       },
                                       [&r] {
                                           r.render(64, 64);
                                           r.finish();
                                       },
                                       [&small] {
                                           small.render(64, 64);
                                           small.finish();
                                       }});
    std::printf(
        "car (%zu vertices, %zu triangles): %.1f ms a %dx%d frame; at 64x64 %.2f ms, a 12-triangle mesh %.2f ms: "
        "geometry share %.1f %%\n",
        car.mesh.vertexCount(), car.mesh.triangleCount(), g[0].medianMs, size, size, g[1].medianMs, g[2].medianMs,
        100.0 * (g[1].medianRatioToFirst - g[2].medianRatioToFirst));
}

}  // namespace

// `anicoat_bench_render environment` runs only the environment section, `footprint` only the
// footprint sampling and car section.
int main(int argc, char** argv) {
    const bool environmentOnly = argc > 1 && std::string(argv[1]) == "environment";
    const bool onlyFootprint = argc > 1 && std::string(argv[1]) == "footprint";
    constexpr int kSize = 1024;
    const auto t0 = std::chrono::steady_clock::now();
    // The paper's grid and tile size: 2160 full-set images of 150×150, 90 characteristic images.
    const Coating coating = test::analyticCoating(150, 1.0, 2, AngularGrid::paperDefault());
    std::printf("coating: %zu full + %zu characteristic tiles of %dx%d, made in %.0f ms\n", coating.full->images.size(),
                coating.characteristic->images.size(), coating.tileWidthPx, coating.tileHeightPx,
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());

    HeadlessContext context;
    CoatingRenderer r(HeadlessContext::getProcAddress());
    std::printf("GL: %s, %s; max layers %d, max size %d\n", r.limits().renderer.c_str(), r.limits().version.c_str(),
                r.limits().maxArrayLayers, r.limits().maxTextureSize);
    const UploadSummary up = r.setCoating(coating);
    std::printf(
        "upload (both atlases): %.0f ms, %.1f MiB; full atlas %d array(s) of %d layers of %dx%d (%d tiles/layer), "
        "characteristic %d array(s) of %d layers of %dx%d, mip levels %d and %d\n",
        up.uploadMs, up.gpuBytes / 1048576.0, up.fullLayout.arrays, up.fullLayout.layers, up.fullLayout.layerW,
        up.fullLayout.layerH, up.fullLayout.tilesPerLayer(), up.characteristicLayout.arrays,
        up.characteristicLayout.layers, up.characteristicLayout.layerW, up.characteristicLayout.layerH,
        up.fullLayout.levels(), up.characteristicLayout.levels());

    if (onlyFootprint) {
        benchFootprintAndCar(r, coating, kSize);
        return 0;
    }
    // Upload time of the characteristic slice alone (what every table mode needs).
    {
        Coating slices = coating;
        slices.full.reset();
        CoatingRenderer r2(HeadlessContext::getProcAddress());
        const UploadSummary u2 = r2.setCoating(slices);
        std::printf("upload (characteristic only): %.0f ms, %.1f MiB\n", u2.uploadMs, u2.gpuBytes / 1048576.0);
    }

    const SceneMesh sphere = loadSceneMesh("sphere");
    r.setMesh(sphere.mesh);
    r.setSettings(defaultSettings(sphere));
    const AnisoModelParams params;
    for (RenderMode mode : {RenderMode::Reference, RenderMode::Isotropic, RenderMode::Weighting, RenderMode::Shift,
                            RenderMode::Parametric}) {
        if (environmentOnly) break;
        double tableMs = 0.0;
        if (mode != RenderMode::Reference && mode != RenderMode::Isotropic) {
            // Table build (framework) + upload: the cost of one live edit.
            tableMs = bench::medianMs(5, [&] { r.setTable(mode, modeTable(coating, mode, &params)); });
        }
        r.setMode(mode);
        if (!r.render(kSize, kSize) || !r.renderFloor(kSize, kSize, true)) {
            std::fprintf(stderr, "render failed: %s\n", r.lastError().c_str());
            return 1;
        }
        char name[96];
        std::snprintf(name, sizeof name, "render %s %dx%d", renderModeName(mode), kSize, kSize);
        reportAgainstFloors(name, r, kSize);
        std::printf("    texture memory %.1f MiB, table build+upload %.2f ms\n", r.gpuBytes(mode) / 1048576.0, tableMs);
    }

    // Environment lighting (shift mode, the viewer's default for aligned coatings): 16
    // median-cut lights against 16 × the point-light frame, and the clear coat's added cost
    // against one of the floor's fetches (the 8-fetch floor / 8), all in the same rounds.
    {
        r.setTable(RenderMode::Shift, modeTable(coating, RenderMode::Shift));
        r.setMode(RenderMode::Shift);
        const ShadingSettings point = defaultSettings(sphere);
        ShadingSettings env = point;
        env.light.intensity = 0.0;
        env.environment = studioEnvironment();
        env.lights = environmentLights(*env.environment, 16, 0.0, 1.0);
        ShadingSettings coated = point;
        coated.environment = env.environment;
        coated.coat.enabled = true;
        const auto frame = [&r](const ShadingSettings& st) {
            return [&r, st] {
                r.setSettings(st);
                r.render(kSize, kSize);
                r.finish();
            };
        };
        const auto floorFrame = [&r] {
            r.renderFloor(kSize, kSize, true);
            r.finish();
        };
        r.setSettings(env);
        if (!r.render(kSize, kSize)) {
            std::fprintf(stderr, "render failed: %s\n", r.lastError().c_str());
            return 1;
        }
        const auto res = bench::roundsMs(5, {frame(env), frame(point)});
        const double pointMs = res[1].medianMs, envMs = res[0].medianMs;
        std::printf(
            "render shift, environment 16 lights %dx%d: %.1f ms; point light %.1f ms; env / (16 x point) = "
            "%.3f (median of rounds)\n",
            kSize, kSize, envMs, pointMs, 1.0 / (16.0 * res[1].medianRatioToFirst));
        // The coat's extra time as a fraction of the point-light frame, against one of the
        // floor's eight fetches as the same fraction: per-round ratios, robust to load changes.
        const auto coat = bench::roundsMs(9, {frame(point), frame(coated), floorFrame});
        const double coatExtra = coat[1].medianRatioToFirst - 1.0, oneFetch = coat[2].medianRatioToFirst / 8.0;
        std::printf(
            "clear coat: point light %.1f ms, + coat %.1f ms: +%.3f of the frame; one fetch of the 8-fetch "
            "floor (%.1f ms / 8): %.3f of the frame; coat / one fetch = %.2f (medians of rounds)\n",
            coat[0].medianMs, coat[1].medianMs, coatExtra, coat[2].medianMs, oneFetch, coatExtra / oneFetch);
        // The viewer's first frame after a camera move: a drag renders a reduced view (about a
        // quarter of the 1280 × 800 window's side, docs/viewer.md) with EnvironmentPanel's 4
        // moving lights, the coat and the blurred background, against today's point-light drag
        // frame at the same size.
        ShadingSettings moving = coated;
        moving.light.intensity = 0.0;
        moving.lights = environmentLights(*env.environment, 1, 0.0, 1.0);  // EnvironmentPanel::kMovingLights
        moving.lightRemainder = environmentRemainder(*env.environment, moving.lights, 0.0, 1.0);
        moving.backgroundMode = BackgroundMode::Blurred;
        moving.ground = groundUnder(sphere.mesh);
        const auto small = [&r](const ShadingSettings& st) {
            return [&r, st] {
                r.setSettings(st);
                r.render(320, 200);
                r.finish();
            };
        };
        const auto drag = bench::roundsMs(9, {small(moving), small(point)});
        std::printf(
            "drag frame 320x200: environment (1 light + remainder, coat, blurred background, ground) %.2f ms; point "
            "light "
            "%.2f ms; ratio %.2f\n",
            drag[0].medianMs, drag[1].medianMs, 1.0 / drag[1].medianRatioToFirst);
    }

    // The car's non-paint parts alone (glass, rims, lamps, tyres, trim) under the studio, 16
    // lights and the remainder: with the map's prefiltered reflection (shadeSimpleMaterial) against
    // the same lights without the map (the lights through the whole BRDF, as before), and the
    // whole car under the map, in the same rounds at 1024².
    {
        const SceneMesh car = loadSceneMesh("car");
        Mesh parts = car.mesh;
        parts.indices.clear();
        parts.parts.clear();
        for (const MeshPart& part : car.mesh.parts) {
            if (part.material == MeshPart::kCoatingMaterial) continue;
            MeshPart q = part;
            q.firstIndex = static_cast<std::uint32_t>(parts.indices.size());
            parts.indices.insert(parts.indices.end(), car.mesh.indices.begin() + part.firstIndex,
                                 car.mesh.indices.begin() + part.firstIndex + part.indexCount);
            parts.parts.push_back(q);
        }
        r.setTable(RenderMode::Shift, modeTable(coating, RenderMode::Shift));
        r.setMode(RenderMode::Shift);
        ShadingSettings env = defaultSettings(car);
        env.light.intensity = 0.0;
        env.environment = studioEnvironment();
        env.lights = environmentLights(*env.environment, 16, 0.0, 1.0);
        env.lightRemainder = environmentRemainder(*env.environment, env.lights, 0.0, 1.0);
        ShadingSettings lightsOnly = env;
        lightsOnly.environment = nullptr;
        lightsOnly.lightRemainder = {};
        const auto frame = [&r](const Mesh& m, const ShadingSettings& st) {
            return [&r, &m, st] {
                r.setMesh(m);
                r.setSettings(st);
                r.render(kSize, kSize);
                r.finish();
            };
        };
        const auto res = bench::roundsMs(9, {frame(parts, env), frame(parts, lightsOnly), frame(car.mesh, env)});
        std::printf(
            "car's non-paint parts %dx%d under the studio (16 lights + remainder): with the map's reflection "
            "%.1f ms, lights only %.1f ms, ratio %.2f; the whole car under the map %.1f ms (medians of rounds)\n",
            kSize, kSize, res[0].medianMs, res[1].medianMs, 1.0 / res[1].medianRatioToFirst, res[2].medianMs);
        r.setMesh(sphere.mesh);
    }

    if (!environmentOnly) benchFootprintAndCar(r, coating, kSize);

    // The padded-cell layout, which the reference mode takes only where the layer limit is below
    // half the full set: here forced with a limit of 1024 layers (2 × 2 cells per layer).
    if (!environmentOnly) {
        RendererOptions options;
        options.maxArrayLayers = 1024;
        CoatingRenderer rp(HeadlessContext::getProcAddress(), options);
        const UploadSummary upPadded = rp.setCoating(coating);
        rp.setMesh(sphere.mesh);
        rp.setSettings(defaultSettings(sphere));
        rp.setMode(RenderMode::Reference);
        char name[96];
        std::snprintf(name, sizeof name, "render reference, padded %d/layer", upPadded.fullLayout.tilesPerLayer());
        reportAgainstFloors(name, rp, kSize);
    }
    return 0;
}
