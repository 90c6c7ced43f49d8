// The open sets of the shading: render modes named through one registry (render_mode.h), with a
// test-only mode added by its recipe, and lights as a variant visited without a default (light.h).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <unordered_set>

#include <nlohmann/json.hpp>

#include "anicoat/core/framework/reconstruct.h"
#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/shading/light.h"
#include "anicoat/core/shading/render_modes.h"
#include "anicoat/core/util/error.h"
#include "support/test_coating.h"
#include "support/test_render_mode.h"

using namespace anicoat;

namespace testlights {
// A light kind that exists only in this test, added as docs/development.md "A light" says: a
// struct, its two overloads, one more alternative. (A grey directional light given by the
// direction it shines from.)
struct GreyDirectionalLight {
    glm::dvec3 from{0.0, 1.0, 0.0};
    double irradiance = 1.0;
};
LightSample lightSample(const GreyDirectionalLight& l, const glm::dvec3& p) {
    return lightSample(DirectionalLight{l.from, glm::dvec3(l.irradiance)}, p);
}
PackedLight packedLight(const GreyDirectionalLight& l) {
    return packedLight(DirectionalLight{l.from, glm::dvec3(l.irradiance)});
}
}  // namespace testlights

TEST_CASE("every render mode is named, parsed and tabled through the one list", "[shading][modes]") {
    const Coating coating = test::analyticCoating();
    std::set<std::string> names;
    for (const RenderModeSpec& m : renderModes()) {
        INFO("mode " << m.name);
        CHECK(names.insert(std::string(m.name)).second);
        CHECK(std::string(renderModeName(m.mode)) == m.name);
        CHECK(renderModeSpec(m.mode).name == m.name);
        CHECK(parseRenderMode(std::string(m.name)) == m.mode);
        if (!m.alias.empty()) CHECK(parseRenderMode(std::string(m.alias)) == m.mode);
        // The reconstruction methods are exactly the modes marked so.
        if (m.reconstructs()) CHECK(parseReconstructMethod(std::string(m.name)) == m.mode);
        else CHECK_THROWS_WITH(parseReconstructMethod(std::string(m.name)), Catch::Contains("shift, iso, weight"));
        // Every mode has a table for a coating with both slices and the full set (parametric
        // with params), and names what it lacks otherwise.
        const AnisoModelParams params;
        const RenderTable t = modeTable(coating, m.mode, m.mode == RenderMode::Parametric ? &params : nullptr);
        CHECK(t.source.size() == coating.grid.nTheta_h() * coating.grid.nTheta_d() * coating.grid.nPhi_h());
        Coating bare = coating;
        bare.full.reset();
        bare.characteristic.reset();
        CHECK_THROWS_WITH(modeTable(bare, m.mode, &params),
                          Catch::Contains(std::string("mode ") + std::string(m.name)));
    }
    // The builtins, in this order, and first in every list (a registered mode follows them).
    std::string builtins, builtinMethods;
    for (const RenderModeSpec& m : builtinRenderModes()) {
        builtins += (builtins.empty() ? "" : ", ") + std::string(m.name);
        if (m.reconstructs()) builtinMethods += (builtinMethods.empty() ? "" : ", ") + std::string(m.name);
    }
    CHECK(builtins == "reference, shift, iso, weight, parametric");
    CHECK(builtinMethods == "shift, iso, weight");
    CHECK(renderModeNames().starts_with("reference, shift, iso, weight, parametric"));
    CHECK(renderModeNames(true).starts_with("shift, iso, weight"));
    // Handles key ordered and hashed containers (the renderer's tables, a viewer's caches).
    std::map<RenderMode, std::string> ordered;
    std::unordered_set<RenderMode> hashed;
    for (const RenderModeSpec& m : renderModes()) {
        ordered.emplace(m.mode, std::string(m.name));
        hashed.insert(m.mode);
    }
    CHECK(ordered.size() == renderModes().size());
    CHECK(hashed.size() == renderModes().size());
    CHECK(ordered.begin()->second == "reference");
    CHECK(hashed.count(RenderMode::Weighting) == 1);
    CHECK(renderModeName(RenderMode::Shift) == std::string("shift"));
    CHECK(renderModeName(RenderMode::Isotropic) == std::string("iso"));
    CHECK(std::string(renderModeName(RenderMode(60000))) == "?");
    CHECK_THROWS_WITH(modeTable(coating, RenderMode(60000)), Catch::Contains("unknown render mode"));
    CHECK_THROWS_WITH(parseRenderMode("bogus"), Catch::Contains("reference, shift, iso, weight, parametric"));
    ReconstructOptions o;
    o.method = RenderMode::Parametric;
    CHECK_THROWS_WITH(o.validate(), Catch::Contains("method = parametric"));
}

TEST_CASE("a render mode added as the recipe says is parsed, listed, tabled and reconstructed", "[shading][modes]") {
    // tests/support/test_render_mode.h: one spec, one registerRenderMode call.
    const RenderMode half = test::halfIsoMode();
    CHECK(half != RenderMode::Isotropic);
    CHECK(half.id() >= builtinRenderModes().size());
    CHECK(parseRenderMode("half-iso") == half);
    CHECK(parseRenderMode("half-isotropic") == half);
    CHECK(parseReconstructMethod("half-iso") == half);
    CHECK(std::string(renderModeName(half)) == "half-iso");
    CHECK(renderModeNames() == "reference, shift, iso, weight, parametric, half-iso");
    CHECK(renderModeNames(true) == "shift, iso, weight, half-iso");
    CHECK_THROWS_WITH(parseRenderMode("bogus"), Catch::Contains("parametric, half-iso"));
    CHECK_THROWS_WITH(parseReconstructMethod("warp"), Catch::Contains("not one of shift, iso, weight, half-iso"));
    // Words are unique over names and aliases, and a spec needs a table builder.
    RenderModeSpec again = test::kHalfIsoSpec;
    CHECK_THROWS_WITH(registerRenderMode(again),
                      Catch::Contains("the word 'half-iso' is already render mode half-iso"));
    again.name = "half-iso-2";
    again.alias = "isotropic";
    CHECK_THROWS_WITH(registerRenderMode(again), Catch::Contains("the word 'isotropic' is already render mode iso"));
    again.alias = "";
    again.table = nullptr;
    CHECK_THROWS_WITH(registerRenderMode(again), Catch::Contains("'half-iso-2': no table builder"));
    again.name = "";
    CHECK_THROWS_WITH(registerRenderMode(again), Catch::Contains("the name must not be empty"));
    CHECK(parseRenderMode("half-iso") == half);  // the refused specs changed nothing

    // Its table: iso's sources at half the scale.
    const Coating coating = test::analyticCoating();
    const RenderTable iso = modeTable(coating, RenderMode::Isotropic);
    const RenderTable t = modeTable(coating, half);
    CHECK(t.tiles == TileSource::Characteristic);
    REQUIRE(t.source.size() == iso.source.size());
    REQUIRE(t.scale.size() == iso.scale.size());
    std::size_t same = 0;
    for (std::size_t i = 0; i < t.source.size(); ++i)
        same += t.source[i] == iso.source[i] && t.scale[i] == 0.5f * iso.scale[i];
    CHECK(same == t.source.size());
    CHECK(iso.scale[0] == 1.0f);

    // What it needs, by name, and availableModes agrees.
    Coating bare = coating;
    bare.characteristic.reset();
    CHECK_THROWS_WITH(modeTable(bare, half), "mode half-iso needs the coating's characteristic slice");
    const std::vector<RenderMode> withSlices = availableModes(coating), without = availableModes(bare);
    CHECK(std::count(withSlices.begin(), withSlices.end(), half) == 1);
    CHECK(std::count(without.begin(), without.end(), half) == 0);

    // As a reconstruction method: the isotropic baseline halved, recorded under its name.
    ReconstructOptions o;
    o.method = parseReconstructMethod("half-iso");
    const Coating rec = reconstructCoating(coating, o);
    o.method = RenderMode::Isotropic;
    const Coating recIso = reconstructCoating(coating, o);
    REQUIRE(rec.full);
    REQUIRE(recIso.full);
    REQUIRE(rec.full->images.size() == recIso.full->images.size());
    double maxDiff = 0.0, sum = 0.0;
    for (std::size_t i = 0; i < rec.full->images.size(); ++i)
        for (std::size_t k = 0; k < rec.full->images[i].values().size(); ++k) {
            const float a = rec.full->images[i].values()[k], b = recIso.full->images[i].values()[k];
            maxDiff = std::max(maxDiff, double(std::fabs(a - 0.5f * b)));
            sum += b;
        }
    CHECK(sum > 0.0);
    CHECK(maxDiff == 0.0);
    CHECK(rec.provenance["reconstruction"]["method"] == "half-iso");
    CHECK_THROWS_WITH(reconstructCoating(bare, o), Catch::Contains("characteristic"));
}

TEST_CASE("lights: one list, packed for the GL texture and sampled by the CPU reference", "[shading][light]") {
    ShadingSettings s;
    s.light.position = {1.0, 2.0, 2.0};
    s.light.intensity = 9.0;
    s.lights = {{{0.0, 3.0, 4.0}, {0.5, 0.25, 0.125}}, {{1.0, 0.0, 0.0}, {2.0, 2.0, 2.0}}};
    const std::vector<Light> lights = sceneLights(s);
    REQUIRE(lights.size() == 3);
    CHECK(std::holds_alternative<PointLight>(lights[0]));
    CHECK(std::holds_alternative<DirectionalLight>(lights[1]));

    // A point light 3 units away: direction towards it, intensity / r².
    const LightSample p = sampleLight(lights[0], glm::dvec3(0.0));
    CHECK(p.direction.x == Approx(1.0 / 3.0));
    CHECK(p.direction.z == Approx(2.0 / 3.0));
    CHECK(p.irradiance.y == Approx(1.0));
    const LightSample d = sampleLight(lights[1], glm::dvec3(5.0, -1.0, 2.0));  // the same anywhere
    CHECK(d.direction.y == Approx(0.6));
    CHECK(d.direction.z == Approx(0.8));
    CHECK(d.irradiance.z == Approx(0.125));

    // The GL texels: position with w = 1 and the intensity; unit direction with w = 0.
    const PackedLight pp = packLight(lights[0]), pd = packLight(lights[1]);
    CHECK(pp.where.w == 1.0f);
    CHECK(pp.where.y == 2.0f);
    CHECK(pp.value.x == 9.0f);
    CHECK(pd.where.w == 0.0f);
    CHECK(pd.where.z == Approx(0.8f));
    CHECK(pd.value.x == 0.5f);

    // A light of no intensity is not in the list (the shaders loop over what is).
    s.light.intensity = 0.0;
    CHECK(sceneLights(s).size() == 2);
}

TEST_CASE("a light kind added as the recipe says goes through the sampling and the packing", "[shading][light]") {
    using TestLight = std::variant<PointLight, DirectionalLight, testlights::GreyDirectionalLight>;
    const std::vector<TestLight> lights = {PointLight{{0.0, 0.0, 2.0}, 4.0},
                                           DirectionalLight{{0.0, 0.0, 2.0}, {1.0, 1.0, 1.0}},
                                           testlights::GreyDirectionalLight{{0.0, 0.0, 2.0}, 1.0}};
    const glm::dvec3 p(0.0);
    // All three deliver irradiance 1 from +z at the origin, and the new kind packs as a
    // directional light (w = 0) the shader already reads.
    for (const TestLight& l : lights) {
        const LightSample s = sampleLight(l, p);
        CHECK(s.direction.z == Approx(1.0));
        CHECK(s.irradiance.x == Approx(1.0));
    }
    const PackedLight a = packLight(lights[1]), b = packLight(lights[2]);
    CHECK(a.where == b.where);
    CHECK(a.value == b.value);
    CHECK(packLight(lights[0]).where.w == 1.0f);
}
