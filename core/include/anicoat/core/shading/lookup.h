// The per-fragment lookup of the table-driven shading (surface_coating.frag, cpu_render.h): the
// shading frame, the lookup angles and the eight grid corners with their trilinear weights. Built
// on the half/difference twin (halfdiff_lookup.h); no framework dependency.
#pragma once

#include <array>

#include <glm/vec3.hpp>

#include "anicoat/core/geometry/grid.h"
#include "anicoat/core/shading/halfdiff_lookup.h"
#include "anicoat/core/shading/scene_settings.h"

namespace anicoat {

// The local shading frame: n = z, t = x (φ = 0), b = y (MERL convention, halfdiff.h).
struct ShadingFrame {
    glm::dvec3 t, b, n;
};

// Frame from a normal and a raw tangent (orthogonalized, then rotated by `alignment` radians
// about n). For WorldDirection the raw tangent is the direction projected onto the plane; when
// it is parallel to n the uv tangent is used instead.
ShadingFrame shadingFrame(const glm::dvec3& normal, const glm::dvec3& uvTangent, const ShadingSettings& s);

// The lookup angles of one fragment. θd = angle(ωi, h) (Rusinkiewicz 1998); φd is not looked
// up: it is fixed by the capture (Filip et al. 2021, Sec. 4).
struct LookupAngles {
    double theta_h = 0.0, phi_h = 0.0, theta_d = 0.0;
    double cosTheta_i = 0.0, cosTheta_o = 0.0;
};
LookupAngles lookupAngles(const glm::dvec3& wiLocal, const glm::dvec3& woLocal);

// ---------------------------------------------------------------------------------------------
// Trilinear lookup over the grid

// A uniform grid as the shader sees it: start, step and count per axis.
struct UniformAxes {
    double theta_h0 = 0, dTheta_h = 0, theta_d0 = 0, dTheta_d = 0, phi_h0 = 0, dPhi_h = 0;
    int nTheta_h = 0, nTheta_d = 0, nPhi_h = 0;
};
// Throws ValueError when an axis is not uniform (within 1e-6 rad) or φh does not cover the full
// circle (nφh · Δφh = 2π); the GL renderer needs both.
UniformAxes uniformAxes(const AngularGrid& grid);

// The eight (θh, θd, φh) grid corners around a lookup, with weights summing to 1.
// Clamping (documented in docs/renderer.md): θh and θd outside the captured range take the
// nearest captured value (the edge image, no extrapolation); φh wraps around the circle.
struct Corner {
    int ih, id, ip;
    double weight;
};
std::array<Corner, 8> lookupCorners(const UniformAxes& axes, double theta_h, double theta_d, double phi_h);

}  // namespace anicoat
