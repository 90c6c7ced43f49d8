#include "anicoat/device/sim_coating.h"

#include <memory>

#include "anicoat/core/synth/synth.h"

namespace anicoat::device {

SceneRenderer makeSynthScene(const std::string& preset, int widthPx, int heightPx, double pixelPitchUm,
                             std::uint64_t seed) {
    auto model = std::make_shared<FlakeCoatingModel>(synthPreset(preset), widthPx, heightPx, pixelPitchUm, seed);
    return [model](const glm::dvec3& wi, const glm::dvec3& wo) { return model->renderImage(wi, wo); };
}

}  // namespace anicoat::device
