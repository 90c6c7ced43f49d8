#include "anicoat/device/hdr.h"

#include <algorithm>

#include "anicoat/core/util/error.h"

namespace anicoat::device {

double HdrResult::meanLuminance() const {
    if (meanRgb.size() == 3) return luminance709(meanRgb[0], meanRgb[1], meanRgb[2]);
    return meanRgb.empty() ? 0.0 : meanRgb[0];
}

HdrResult mergeBracket(const std::vector<Frame>& frames, const CameraSpec& camera, double cosTheta_i) {
    if (frames.empty()) throw FormatError("HDR merge: no frames");
    if (!(cosTheta_i > 0.0)) throw FormatError("HDR merge: light below the horizon (cos theta_i <= 0)");
    const Frame& f0 = frames.front();
    for (const Frame& f : frames)
        if (f.width != f0.width || f.height != f0.height || f.channels != f0.channels ||
            f.samples.size() != f0.samples.size() || !(f.exposureMs > 0.0))
            throw FormatError("HDR merge: frames of one bracket differ in size or have no exposure time");
    std::size_t shortest = 0;
    for (std::size_t k = 1; k < frames.size(); ++k)
        if (frames[k].exposureMs < frames[shortest].exposureMs) shortest = k;
    const double full = double((1 << f0.bits) - 1);
    const double saturation = camera.saturationFraction * full;
    const double scale = 1.0 / (camera.dnPerRadianceMs * cosTheta_i);
    HdrResult r;
    r.brdf = Image(f0.width, f0.height, f0.channels, 0.0f);
    auto& out = r.brdf.values();
    r.meanRgb.assign(static_cast<std::size_t>(f0.channels), 0.0);
    for (std::size_t i = 0; i < out.size(); ++i) {
        double sum = 0.0, time = 0.0;
        for (const Frame& f : frames) {
            const double dn = f.samples[i];
            if (dn >= saturation) continue;
            sum += dn - camera.blackLevelDn;
            time += f.exposureMs;
        }
        if (time <= 0.0) {
            ++r.clippedSamples;
            sum = frames[shortest].samples[i] - camera.blackLevelDn;
            time = frames[shortest].exposureMs;
        }
        const double v = sum / time * scale;
        r.meanRgb[i % static_cast<std::size_t>(f0.channels)] += v;
        out[i] = static_cast<float>(std::max(0.0, v));
    }
    for (double& m : r.meanRgb) m /= double(r.brdf.pixelCount());
    return r;
}

}  // namespace anicoat::device
