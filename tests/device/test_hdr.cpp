#include <catch2/catch.hpp>

#include "anicoat/core/util/error.h"
#include "anicoat/device/hdr.h"

using namespace anicoat;
using namespace anicoat::device;

namespace {
Frame frame(double ms, std::vector<std::uint16_t> samples) {
    Frame f;
    f.width = static_cast<int>(samples.size());
    f.height = 1;
    f.channels = 1;
    f.bits = 12;
    f.exposureMs = ms;
    f.samples = std::move(samples);
    return f;
}
}  // namespace

TEST_CASE("HDR merge: unclipped frames only, radiometric calibration and cos theta_i", "[device][hdr]") {
    CameraSpec cam;
    cam.bits = 12;
    cam.blackLevelDn = 64;
    cam.saturationFraction = 0.95;  // 3890 DN
    cam.dnPerRadianceMs = 400.0;
    // Sample 0: BRDF 0.5 at cosθi 0.5 -> 100 DN/ms; unclipped in both frames.
    // Sample 1: 2000 DN/ms; the 4 ms frame saturates (4095), only the 1 ms frame counts.
    // Sample 2: saturated in both: the shortest frame gives a lower bound and is counted.
    const std::vector<Frame> frames{frame(1.0, {164, 2064, 4095}), frame(4.0, {464, 4095, 4095})};
    const HdrResult r = mergeBracket(frames, cam, 0.5);
    REQUIRE(r.brdf.width() == 3);
    CHECK(r.brdf.at(0, 0, 0) == Approx((100.0 + 400.0) / 5.0 / 400.0 / 0.5));
    CHECK(r.brdf.at(1, 0, 0) == Approx(2000.0 / 400.0 / 0.5));
    CHECK(r.brdf.at(2, 0, 0) == Approx((4095.0 - 64.0) / 400.0 / 0.5));
    CHECK(r.clippedSamples == 1);
    // Below black (noise): the image is clipped at 0, the mean is not.
    const HdrResult dark = mergeBracket({frame(1.0, {60, 68})}, cam, 1.0);
    CHECK(dark.brdf.at(0, 0, 0) == 0.0f);
    CHECK(dark.meanRgb.at(0) == Approx(0.0).margin(1e-12));
    CHECK_THROWS_AS(mergeBracket({}, cam, 1.0), FormatError);
    CHECK_THROWS_AS(mergeBracket({frame(1.0, {1, 2}), frame(2.0, {1})}, cam, 1.0), FormatError);
    CHECK_THROWS_AS(mergeBracket({frame(1.0, {1})}, cam, 0.0), FormatError);
}
