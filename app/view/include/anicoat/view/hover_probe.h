// What is under the pointer: the ray through a pixel of the view, its nearest hit on the mesh
// and the lookup angles there (θh, φh, θd of Rusinkiewicz 1998 in the shading frame the renderer
// uses), the grid cell they fall in and the mean BRDF of that cell. Window-free, so it is tested
// against the CPU geometry of the same pixel.
#pragma once

#include <optional>

#include <cstddef>
#include <vector>

#include <glm/vec3.hpp>

#include "anicoat/core/geometry/grid.h"
#include "anicoat/core/geometry/mesh.h"
#include "anicoat/core/shading/shading.h"

namespace anicoat {

struct ProbeResult {
    bool hit = false;
    bool lit = false;  // light and viewer above the surface (else the pixel is black)
    glm::dvec3 position{0.0}, normal{0.0};
    LookupAngles angles;
    std::size_t ih = 0, id = 0, ip = 0;  // the nearest grid cell (θh, θd, φh)
    double brdf = 0.0;                   // the mean BRDF B at that cell (1/sr, luminance); 0 when !lit
};

// The ray through (px, py) of a width × height view, pixel units with rows from the top, as the
// renderer's projection (vertical field of view, aspect width/height) and the CPU renderer
// place pixel centres at +0.5.
struct Ray {
    glm::dvec3 origin, direction;
};
Ray viewRay(const Camera& camera, int width, int height, double px, double py);

// The nearest hit of a ray on a mesh: distance along the ray, triangle, barycentrics of its
// second and third vertices. Möller & Trumbore 1997 over every triangle, no culling (the renderer
// draws both sides). Shared by the hover readout and the alignment panel's picking.
struct MeshHit {
    double t = 0.0;
    std::size_t triangle = 0;
    double u = 0.0, v = 0.0;
};
std::optional<MeshHit> nearestHit(const Mesh& mesh, const Ray& ray);

// Nearest hit of the ray on the mesh (Möller–Trumbore over every triangle; about 0.3 ms for the
// 37k triangles of the built-in sphere), with the vertex normal and tangent interpolated, then
// the angles in shadingFrame. `meanBrdf` (fullIndex layout of `grid`, may be empty) gives brdf.
ProbeResult probeView(const Mesh& mesh, const ShadingSettings& settings, int width, int height, double px, double py,
                      const AngularGrid& grid, const std::vector<double>& meanBrdf);

// The lookup angles (θh, φh in [0, 2π)) of every pixel centre of a width × height view, rows from
// the top: the mesh rasterized on the CPU (nearest depth wins, attributes interpolated linearly
// in screen space, good enough to show where a cell of the slice is seen), NaN where no surface
// is or the light or the viewer is below it. For the plots' "where is this (θh, φh) on the object".
struct AngleMap {
    int width = 0, height = 0;
    std::vector<float> theta_h, phi_h;
};
AngleMap angleMap(const Mesh& mesh, const ShadingSettings& settings, int width, int height);

// Index of the grid value nearest to v (values increasing).
std::size_t nearestIndex(const std::vector<double>& values, double v);

}  // namespace anicoat
