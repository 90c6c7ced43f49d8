// The open sets of the shading: render modes named through one list (render_mode.h) and lights
// as a variant visited without a default (light.h).
#include <catch2/catch.hpp>

#include <set>
#include <string>

#include "anicoat/core/framework/reconstruct.h"
#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/shading/light.h"
#include "anicoat/core/shading/render_modes.h"
#include "anicoat/core/util/error.h"
#include "support/test_coating.h"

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
    for (const RenderModeInfo& m : kRenderModes) {
        INFO("mode " << m.name);
        CHECK(names.insert(std::string(m.name)).second);
        CHECK(std::string(renderModeName(m.mode)) == m.name);
        CHECK(parseRenderMode(std::string(m.name)) == m.mode);
        if (!m.alias.empty()) CHECK(parseRenderMode(std::string(m.alias)) == m.mode);
        // The reconstruction methods are exactly the modes marked so.
        if (m.reconstructs) CHECK(parseReconstructMethod(std::string(m.name)) == m.mode);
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
    CHECK(renderModeNames() == "reference, shift, iso, weight, parametric");
    CHECK(renderModeNames(true) == "shift, iso, weight");
    CHECK_THROWS_WITH(parseRenderMode("bogus"), Catch::Contains("reference, shift, iso, weight, parametric"));
    ReconstructOptions o;
    o.method = RenderMode::Parametric;
    CHECK_THROWS_WITH(o.validate(), Catch::Contains("method = parametric"));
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
