#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "anicoat/core/angles.h"
#include "anicoat/core/error.h"
#include "anicoat/core/synth.h"

using namespace anicoat;

TEST_CASE("synth presets: at least four aligned and four isotropic, all valid", "[synth]") {
    int aligned = 0, isotropic = 0;
    for (const auto& info : synthPresets()) {
        const SynthParams p = synthPreset(info.name);
        CHECK_NOTHROW(p.validate());
        CHECK(!info.description.empty());
        CHECK((p.alignedFraction > 0.0) == info.aligned);
        (info.aligned ? aligned : isotropic)++;
    }
    CHECK(aligned >= 4);
    CHECK(isotropic >= 4);
    CHECK_THROWS_AS(synthPreset("no-such-coating"), ValueError);
}

TEST_CASE("synth model: same seed gives the same bytes, another seed other bytes", "[synth]") {
    const SynthParams p = synthPreset("aligned-silver");
    const FlakeCoatingModel a(p, 24, 24, 42.0, 7), b(p, 24, 24, 42.0, 7), c(p, 24, 24, 42.0, 8);
    const HalfDiff hd{degToRad(10.0), degToRad(30.0), degToRad(15.0), degToRad(90.0)};
    const Image ia = a.renderImage(hd), ib = b.renderImage(hd), ic = c.renderImage(hd);
    CHECK(ia == ib);
    CHECK(!(ia == ic));
}

TEST_CASE("synth model: per-pixel reciprocity", "[synth]") {
    const SynthParams p = synthPreset("aligned-violet-interference");
    const FlakeCoatingModel m(p, 16, 16, 42.0, 3);
    const glm::dvec3 wi = sphericalDirection(degToRad(35.0), degToRad(20.0));
    const glm::dvec3 wo = sphericalDirection(degToRad(12.0), degToRad(170.0));
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            const glm::dvec3 f = m.evalPixel(x, y, wi, wo), r = m.evalPixel(x, y, wo, wi);
            for (int c = 0; c < 3; ++c) CHECK(f[c] == Approx(r[c]).epsilon(1e-5).margin(1e-9));
        }
}
