// The GL renderer against the CPU reference and the properties of issue 6 (tests on llvmpipe).
#include <catch2/catch.hpp>

#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/framework/averaging.h"
#include "anicoat/core/framework/composition.h"
#include "anicoat/core/framework/shift_table.h"
#include "anicoat/app/scene.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/geometry/mesh.h"
#include "anicoat/core/synth/synth.h"
#include "support/render_fixture.h"
#include "support/test_coating.h"
#include "support/test_render_mode.h"

using namespace anicoat;
using namespace anicoat::test;

namespace {

constexpr int kSize = 128;

// Exposure that puts the image's brightest value at 0.9, and the display transform of one value.
double autoEv(const Image& img) {
    float m = 0.0f;
    for (float v : img.values()) m = std::max(m, v);
    return m > 0.0f ? std::log2(0.9 / m) : 0.0;
}

double toDisplayValue(float linear, double ev) {
    Image one(1, 1, 3, linear);
    return toDisplay(one, ev).at(0, 0, 1);
}

}  // namespace

TEST_CASE("GL and CPU renders of the sphere agree", "[gpu]") {
    const Coating coating = analyticCoating();
    // Two scales: close up (mip levels 0–2, sparkle resolved) and far (footprint beyond the
    // stored levels, fading to the tile means).
    // With the footprint statistics (stochastic tiling + variance gain, the default) and with
    // the plain repeated lookup.
    for (bool footprint : {true, false})
        for (double metresPerUnit : {0.004, 0.05}) {
            ShadingSettings s = testSettings(metresPerUnit);
            s.footprintStatistics = footprint;
            for (RenderMode mode : {RenderMode::Reference, RenderMode::Isotropic}) {
                const Image glImg = renderGl(coating, mode, s);
                const CpuShadingData data(coating, mode == RenderMode::Reference ? referenceTable(coating.grid)
                                                                                 : isotropicTable(coating.grid));
                std::vector<unsigned char> coverage;
                const Image cpu = renderSphereCpu(data, s, kSize, kSize, &coverage);
                const auto mask = interior(coverage, kSize, kSize);
                const double d = meanRelativeDifference(glImg, cpu, &mask);
                INFO("mode " << renderModeName(mode) << ", metres/unit " << metresPerUnit
                             << ": mean relative difference " << d);
                WARN("GL vs CPU " << renderModeName(mode) << " at " << metresPerUnit << " m/unit"
                                  << (footprint ? "" : ", plain lookup") << ": " << d);
                CHECK(imageSum(cpu) > 1.0);
                // 1%: the tolerance of issue 6. What remains is float vs double shading, llvmpipe's
                // 2×2-quad derivatives against the ray differentials, and the tessellated sphere.
                CHECK(d < 0.01);
            }
        }
}

TEST_CASE("GL renders of a sparkling coating are never negative at any footprint", "[gpu]") {
    // Sparse, off-specular sparkle is where a variance gain above 1 went negative (tile_sampling.h);
    // the sharpened lookup and g ≤ 1 keep every value ≥ 0 in the shader as in the CPU twin, and
    // the two agree. Footprints from below a texel (2 mm/unit) to several tiles (20 cm/unit).
    SynthOptions o;
    o.sizePx = 32;
    const Coating coating = synthesizeCoating(synthPreset("aligned-silver"), "aligned-silver", o);
    for (bool footprint : {true, false})
        for (double metresPerUnit : {0.002, 0.01, 0.05, 0.2}) {
            ShadingSettings s = testSettings(metresPerUnit);
            s.footprintStatistics = footprint;
            const Image glImg = renderGl(coating, RenderMode::Isotropic, s);
            float minV = 0.0f;
            for (float v : glImg.values()) minV = std::min(minV, v);
            const CpuShadingData data(coating, isotropicTable(coating.grid));
            std::vector<unsigned char> coverage;
            const Image cpu = renderSphereCpu(data, s, kSize, kSize, &coverage);
            float minCpu = 0.0f;
            for (float v : cpu.values()) minCpu = std::min(minCpu, v);
            const auto mask = interior(coverage, kSize, kSize);
            const double d = meanRelativeDifference(glImg, cpu, &mask);
            WARN("aligned-silver, 32 px tiles, " << metresPerUnit << " m/unit" << (footprint ? "" : ", plain lookup")
                                                 << ": smallest value GL " << minV << ", CPU " << minCpu
                                                 << "; GL vs CPU " << d);
            CHECK(minV >= 0.0f);
            CHECK(minCpu >= 0.0f);
            // 3 %: sparkle makes every pixel's difference count. The plain lookup measures 1.1–1.6 %
            // on the same close-up scenes; the footprint statistics read one level, ⌊lod⌋, and the
            // lod comes from llvmpipe's per-quad derivatives in GL and from per-pixel ray
            // differentials on the CPU, so near an integer lod some pixels read neighbouring
            // levels (1.4 % and 2.3 % at 2 mm and 1 cm a unit; 0.9 % further out; the smooth
            // analytic coating above 0.3 %).
            CHECK(d < 0.03);
        }
}

TEST_CASE("GL and CPU agree on every atlas layout the layer limit leads to", "[gpu]") {
    // Layer limits below the full set's size: half of it gives two arrays of one tile per layer
    // (even and odd images), a quarter four padded tiles per layer (layer, row and column from
    // the image index). Without a limit both sets have one tile per layer in one array.
    const Coating coating = analyticCoating();
    const std::size_t n = coating.full->images.size();
    REQUIRE(coating.grid.nPhi_h() % 2 == 0);
    gl();  // the test process's context
    for (const std::size_t perLayerDivisor : {2, 4}) {
        RendererOptions options;
        options.maxArrayLayers = static_cast<int>((n + perLayerDivisor - 1) / perLayerDivisor);
        CoatingRenderer r(HeadlessContext::getProcAddress(), options);
        const UploadSummary up = r.setCoating(coating);
        if (perLayerDivisor == 2) {
            REQUIRE(up.fullLayout.oneTilePerLayer);
            REQUIRE(up.fullLayout.arrays == 2);
        } else {
            REQUIRE_FALSE(up.fullLayout.oneTilePerLayer);
            REQUIRE(up.fullLayout.tilesPerLayer() >= 4);
            REQUIRE(up.fullLayout.cols >= 2);
            REQUIRE(up.fullLayout.rows >= 2);
        }
        r.setMesh(makeUvSphere(1.0, 192, 96));
        for (double metresPerUnit : {0.004, 0.05}) {
            const ShadingSettings s = testSettings(metresPerUnit);
            r.setSettings(s);
            r.setMode(RenderMode::Reference);
            REQUIRE(r.render(kSize, kSize));
            const Image glImg = r.readPixels();
            const CpuShadingData data(coating, referenceTable(coating.grid), options.maxArrayLayers);
            std::vector<unsigned char> coverage;
            const Image cpu = renderSphereCpu(data, s, kSize, kSize, &coverage);
            const auto mask = interior(coverage, kSize, kSize);
            const double d = meanRelativeDifference(glImg, cpu, &mask);
            INFO("layer limit n/" << perLayerDivisor << ", metres/unit " << metresPerUnit
                                  << ": mean relative difference " << d);
            WARN("GL vs CPU, " << up.fullLayout.arrays << " array(s), " << up.fullLayout.tilesPerLayer()
                               << " tile(s) per layer, at " << metresPerUnit << " m/unit: " << d);
            CHECK(imageSum(cpu) > 1.0);
            CHECK(d < 0.01);
        }
        if (perLayerDivisor == 2) {
            // A full-set table whose φh neighbours share a parity cannot use the split atlas.
            RenderTable bad = referenceTable(coating.grid);
            for (auto& k : bad.source) k -= k % 2;
            CHECK_THROWS_WITH(r.setTable(RenderMode::Reference, bad), Catch::Contains("parity"));
        }
    }
}

TEST_CASE("GL and CPU renders of the car mesh agree", "[gpu]") {
    const Coating coating = analyticCoating();
    const SceneMesh car = loadSceneMesh("car");
    ShadingSettings s = defaultSettings(car);
    s.metresPerUnit = 0.02;  // footprints of 1–30 texels: every mip level and the fade to means
    CoatingRenderer& r = gl().renderer;
    r.setCoating(coating);
    r.setTable(RenderMode::Shift, modeTable(coating, RenderMode::Shift));
    r.setMode(RenderMode::Shift);
    r.setMesh(car.mesh);
    r.setSettings(s);
    REQUIRE(r.render(kSize, kSize));
    const Image glImg = r.readPixels();
    const CpuShadingData data(coating, modeTable(coating, RenderMode::Shift));
    std::vector<unsigned char> coverage;
    const Image cpu = renderMeshCpu(data, s, car.mesh, kSize, kSize, &coverage);
    const auto mask = interior(coverage, kSize, kSize);
    const double d = meanRelativeDifference(glImg, cpu, &mask);
    WARN("GL vs CPU shift on the car: " << d);
    CHECK(imageSum(cpu) > 1.0);
    // 1% as on the sphere; triangle edges inside the car are interpolated identically.
    CHECK(d < 0.01);
}

TEST_CASE("A light behind the surface gives black", "[gpu]") {
    const Coating coating = analyticCoating();
    ShadingSettings s = testSettings();
    s.camera.eye = {0.0, 0.0, 5.0};
    s.light.position = {0.0, 0.0, 4.0};
    const Image front = renderGl(coating, RenderMode::Reference, s);
    CHECK(imageSum(front) > 1.0);
    // Every visible point has n·ẑ > 1/5; a light far along −z is below all of their horizons.
    s.light.position = {0.0, 0.0, -1000.0};
    s.light.intensity = 1e6;
    const Image back = renderGl(coating, RenderMode::Reference, s);
    CHECK(imageSum(back) == 0.0);
}

TEST_CASE("Rotating the alignment by 360 degrees gives the same image", "[gpu]") {
    const Coating coating = analyticCoating();
    ShadingSettings s = testSettings();
    s.alignmentDeg = 20.0;
    const Image a = renderGl(coating, RenderMode::Reference, s);
    s.alignmentDeg = 380.0;
    const Image b = renderGl(coating, RenderMode::Reference, s);
    s.alignmentDeg = 65.0;
    const Image c = renderGl(coating, RenderMode::Reference, s);
    const double same = meanRelativeDifference(b, a), other = meanRelativeDifference(c, a);
    INFO("360° apart: " << same << ", 45° apart: " << other);
    CHECK(same < 1e-4);   // float rounding of cos/sin of 380° only
    CHECK(other > 0.01);  // the alignment does change the anisotropic image
}

TEST_CASE("The table-driven shift mode matches rendering the materialized shifted images", "[gpu]") {
    const Coating coating = analyticCoating();
    const AngularGrid& g = coating.grid;
    // A shift-shaped table: each target θh takes a source θh at or below it, scaled.
    std::vector<std::uint16_t> src(g.nTheta_h() * g.nTheta_d() * g.nPhi_h());
    std::vector<float> scale(src.size());
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < g.nTheta_d(); ++id)
            for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip) {
                const std::size_t iT = g.fullIndex(ih, id, ip);
                src[iT] = static_cast<std::uint16_t>(ih > ip % 3 ? ih - ip % 3 : 0);
                scale[iT] = 0.5f + 0.1f * static_cast<float>((ih + 3 * ip) % 7);
            }
    const RenderTable table = shiftRenderTable(g, src, scale);
    Coating materialized = coating;
    for (std::size_t iT = 0; iT < src.size(); ++iT) {
        Image img = coating.characteristic->images[table.source[iT]];
        for (float& v : img.values()) v *= table.scale[iT];
        materialized.full->images[iT] = std::move(img);
    }
    const ShadingSettings s = testSettings();
    const Image viaTable = renderGl(coating, RenderMode::Shift, s, &table);
    const Image viaImages = renderGl(materialized, RenderMode::Reference, s);
    const double d = meanRelativeDifference(viaTable, viaImages);
    INFO("table vs materialized: " << d);
    CHECK(imageSum(viaImages) > 1.0);
    // Half rounding happens before the scale in one and after it in the other: < 0.1 %.
    CHECK(d < 1e-3);

    // The framework's own table and materialization (shift_table.h).
    const std::vector<double> bc = characteristicBrdf(coating);
    const std::vector<double> b = composeBrdf(g, bc, anisotropicBrdf(coating), characteristicPhiIndex(coating));
    const ShiftTable framework = buildShiftTable(g, bc, b);
    Coating shifted = coating;
    shifted.full = materializeShift(*coating.characteristic, framework);
    const RenderTable fromFramework = shiftRenderTable(g, framework.source, framework.scale);
    const double d2 = meanRelativeDifference(renderGl(coating, RenderMode::Shift, s, &fromFramework),
                                             renderGl(shifted, RenderMode::Reference, s));
    INFO("framework table vs materializeShift: " << d2);
    CHECK(d2 < 1e-3);
}

TEST_CASE("A coating without phi_h dependence renders the same in every mode", "[gpu]") {
    const Coating coating = analyticCoating(32, 0.0);
    const ShadingSettings s = testSettings();
    const Image ref = renderGl(coating, RenderMode::Reference, s);
    CHECK(imageSum(ref) > 1.0);
    // Model params without any azimuthal term: only c·exp(w·θh) (aniso_model.h, Eq. (1)).
    AnisoModelParams flat;
    flat.a1 = 0.0;
    flat.a2 = 0.0;
    for (RenderMode mode : {RenderMode::Isotropic, RenderMode::Weighting, RenderMode::Shift, RenderMode::Parametric}) {
        const RenderTable table = modeTable(coating, mode, &flat);
        const Image img = renderGl(coating, mode, s, &table);
        const double d = meanRelativeDifference(img, ref);
        INFO("mode " << renderModeName(mode) << ": " << d);
        CHECK(d < 1e-5);
    }
    // The check can fail: the anisotropic coating's shift mode differs from its isotropic one.
    const Coating aniso = analyticCoating(32, 1.0);
    const RenderTable shift = modeTable(aniso, RenderMode::Shift);
    CHECK(meanRelativeDifference(renderGl(aniso, RenderMode::Shift, s, &shift),
                                 renderGl(aniso, RenderMode::Isotropic, s)) > 0.01);
}

TEST_CASE("A render mode added as the recipe says renders through setTable and setMode", "[gpu][modes]") {
    // tests/support/test_render_mode.h: half-iso, iso's table at half the scale, registered here.
    const RenderMode half = halfIsoMode();
    const Coating coating = analyticCoating(32, 1.0);
    const ShadingSettings s = testSettings();
    CoatingRenderer& r = gl().renderer;
    // Its table follows from the characteristic tiles alone, so setCoating has set it already.
    r.setCoating(coating);
    CHECK(r.hasMode(half));
    r.setMode(half);
    CHECK(r.mode() == half);

    const Image iso = renderGl(coating, RenderMode::Isotropic, s);
    const RenderTable table = modeTable(coating, half);
    const Image img = renderGl(coating, half, s, &table);  // setTable, setMode, render
    CHECK(renderModeName(r.mode()) == std::string("half-iso"));
    // Against the CPU reference of the same table, as the builtin modes (1%).
    const CpuShadingData data(coating, table);
    std::vector<unsigned char> coverage;
    const Image cpu = renderSphereCpu(data, s, kSize, kSize, &coverage);
    const auto mask = interior(coverage, kSize, kSize);
    const double dCpu = meanRelativeDifference(img, cpu, &mask);
    // What its table means: every cell's image at half iso's scale, so on the sphere the render
    // is the iso render halved (the shading is linear in the table's scale).
    Image halfIso = iso;
    for (float& v : halfIso.values()) v *= kHalfIsoScale;
    const double dHalf = meanRelativeDifference(img, halfIso, &mask);
    const double dIso = meanRelativeDifference(img, iso, &mask);
    WARN("half-iso GL vs CPU: " << dCpu << ", vs iso GL x 0.5: " << dHalf << ", vs iso GL: " << dIso);
    CHECK(imageSum(img) > 1.0);
    CHECK(dCpu < 0.01);
    CHECK(dHalf < 1e-5);
    CHECK(dIso > 0.4);  // |0.5 − 1| / 1 = 0.5: the check can fail
}

TEST_CASE("The renderer reports problems instead of throwing from render", "[gpu]") {
    CoatingRenderer& r = gl().renderer;
    Coating coating = analyticCoating(16);
    r.setCoating(coating);
    CHECK_THROWS_AS(r.setMode(RenderMode::Parametric), ValueError);
    RenderTable bad = isotropicTable(coating.grid);
    bad.source[3] = 100000;
    CHECK_THROWS_AS(r.setTable(RenderMode::Shift, bad), ValueError);
    CHECK_FALSE(r.hasMode(RenderMode::Shift));
    Mesh broken = makeUvSphere(1.0, 8, 4);
    broken.indices.push_back(99999);
    broken.indices.push_back(0);
    broken.indices.push_back(1);
    CHECK_THROWS_AS(r.setMesh(broken), FormatError);
    r.setMode(RenderMode::Isotropic);
    r.setMesh(makeUvSphere(1.0, 16, 8));
    CHECK_FALSE(r.render(0, 64));
    CHECK_FALSE(r.lastError().empty());
    CHECK(r.render(32, 32));
    CHECK(r.lastError().empty());
    CHECK(r.readPixels().width() == 32);
}

TEST_CASE("Upload reports memory and the atlas fits the GL limits", "[gpu]") {
    CoatingRenderer& r = gl().renderer;
    const Coating coating = analyticCoating(32);
    const UploadSummary u = r.setCoating(coating);
    CHECK(r.limits().maxArrayLayers >= 256);
    CHECK(u.fullLayout.tiles == coating.full->images.size());
    CHECK(u.characteristicLayout.tiles == coating.characteristic->images.size());
    CHECK(u.fullLayout.layers <= r.limits().maxArrayLayers);
    // The table modes need the characteristic slice only: nφh times less texture memory.
    CHECK(r.gpuBytes(RenderMode::Reference) > 6 * r.gpuBytes(RenderMode::Isotropic));
    CHECK(u.gpuBytes >= r.gpuBytes(RenderMode::Reference));
}

TEST_CASE("present applies exposure and sRGB like toDisplay, and shows differences", "[gpu]") {
    CoatingRenderer& r = gl().renderer;
    const Coating coating = analyticCoating(16);
    r.setCoating(coating);
    r.setMesh(makeUvSphere(1.0, 64, 32));
    ShadingSettings s = testSettings();
    r.setSettings(s);
    REQUIRE(r.render(33, 33, 0));
    s.alignmentDeg = 45.0;
    r.setSettings(s);
    REQUIRE(r.render(33, 33, 1));
    const Image a = r.readPixels(0), b = r.readPixels(1);
    CHECK(r.colorTexture(0) != 0);
    CHECK(r.colorTexture(0) != r.colorTexture(1));
    // The OSMesa context's default framebuffer is 1×1 RGBA8: present one pixel into it, which
    // samples the centre of the render, and read it back.
    using ReadPixels = void (*)(int, int, int, int, unsigned, unsigned, void*);
    const auto readPixels = reinterpret_cast<ReadPixels>(HeadlessContext::getProcAddress()("glReadPixels"));
    REQUIRE(readPixels);
    auto presented = [&](const CoatingRenderer::PresentOptions& o) {
        REQUIRE(r.present(0, 0, 0, 1, 1, o));
        unsigned char px[4] = {0, 0, 0, 0};
        readPixels(0, 0, 1, 1, 0x1908 /* GL_RGBA */, 0x1401 /* GL_UNSIGNED_BYTE */, px);
        return px[1] / 255.0;
    };
    CoatingRenderer::PresentOptions o;
    o.exposureEv = autoEv(a);
    const double expected = toDisplayValue(a.at(16, 16, 1), o.exposureEv);
    CHECK(presented(o) == Approx(expected).margin(1.5 / 255.0));
    o.differenceFrom = 1;
    const double diff = toDisplayValue(3.0f * std::fabs(a.at(16, 16, 1) - b.at(16, 16, 1)), o.exposureEv);
    CHECK(presented(o) == Approx(diff).margin(1.5 / 255.0));
    o.slot = 5;
    CHECK_FALSE(r.present(0, 0, 0, 1, 1, o));
    CHECK_FALSE(r.lastError().empty());
}
