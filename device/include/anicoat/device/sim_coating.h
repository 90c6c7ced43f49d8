// The scene the simulated instrument photographs: a function from sample-frame directions to a
// linear-RGB BRDF tile, filled by default from the synthetic flake coatings of core/synth.h.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include <glm/vec3.hpp>

#include "anicoat/core/dataset/image.h"

namespace anicoat::device {

// BRDF tile (1/sr, linear RGB, without the cosine factor) for light direction wi and camera
// direction wo in the sample frame (z normal, x the φ = 0 axis).
using SceneRenderer = std::function<Image(const glm::dvec3& wi, const glm::dvec3& wo)>;

// A FlakeCoatingModel of the named synth preset (synthPresets()); throws ValueError listing the
// valid names for an unknown one.
SceneRenderer makeSynthScene(const std::string& preset, int widthPx, int heightPx, double pixelPitchUm,
                             std::uint64_t seed);

}  // namespace anicoat::device
