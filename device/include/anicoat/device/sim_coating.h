// The scene the simulated instrument photographs: a function from sample-frame directions to a
// linear-RGB BRDF tile, and a small built-in anisotropic flake coating to fill it when no
// synthetic coating model is given.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include <glm/vec3.hpp>

#include "anicoat/core/image.h"

namespace anicoat::device {

// BRDF tile (1/sr, linear RGB, without the cosine factor) for light direction wi and camera
// direction wo in the sample frame (z normal, x the φ = 0 axis).
using SceneRenderer = std::function<Image(const glm::dvec3& wi, const glm::dvec3& wo)>;

// A compact anisotropic effect coating: a Lambertian base, an anisotropic Ward lobe
// (Ward 1992, Eq. 5a) elongated along y, and per-pixel flakes whose normals scatter more along y
// than along x, which give the sparkle. Deterministic in `seed`.
class SimpleFlakeCoating {
public:
    SimpleFlakeCoating(int widthPx, int heightPx, std::uint64_t seed);
    Image render(const glm::dvec3& wi, const glm::dvec3& wo) const;
    int width() const { return m_width; }
    int height() const { return m_height; }

private:
    struct Pixel {
        glm::dvec3 albedo;
        glm::dvec3 flakeNormal;
        double flakeWeight;
    };
    int m_width, m_height;
    std::vector<Pixel> m_pixels;
};

SceneRenderer makeSimpleFlakeScene(int widthPx, int heightPx, std::uint64_t seed);

}  // namespace anicoat::device
