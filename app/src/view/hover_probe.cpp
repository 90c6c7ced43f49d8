#include "hover_probe.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "anicoat/core/angles.h"

namespace anicoat {

Ray viewRay(const Camera& c, int width, int height, double px, double py) {
    const glm::dvec3 fwd = glm::normalize(c.target - c.eye);
    const glm::dvec3 right = glm::normalize(glm::cross(fwd, c.up));
    const glm::dvec3 up = glm::cross(right, fwd);
    const double ty = std::tan(degToRad(c.fovYDeg) * 0.5), tx = ty * width / std::max(height, 1);
    const double x = (2.0 * px / width - 1.0) * tx, y = (1.0 - 2.0 * py / height) * ty;
    return {c.eye, glm::normalize(fwd + x * right + y * up)};
}

std::size_t nearestIndex(const std::vector<double>& values, double v) {
    if (values.empty()) return 0;
    const auto it = std::lower_bound(values.begin(), values.end(), v);
    if (it == values.begin()) return 0;
    if (it == values.end()) return values.size() - 1;
    const std::size_t i = static_cast<std::size_t>(it - values.begin());
    return v - values[i - 1] <= values[i] - v ? i - 1 : i;
}

ProbeResult probeView(const Mesh& mesh, const ShadingSettings& s, int width, int height, double px, double py,
                      const AngularGrid& grid, const std::vector<double>& meanBrdf) {
    ProbeResult r;
    if (width <= 0 || height <= 0) return r;
    const Ray ray = viewRay(s.camera, width, height, px, py);
    double best = std::numeric_limits<double>::infinity();
    std::size_t tri = 0;
    double bu = 0.0, bv = 0.0;
    const std::size_t n = mesh.triangleCount();
    for (std::size_t k = 0; k < n; ++k) {
        // Möller & Trumbore 1997: the ray against triangle k, no culling (the renderer draws both).
        const glm::dvec3 a = mesh.positions[mesh.indices[3 * k]], b = mesh.positions[mesh.indices[3 * k + 1]],
                         c = mesh.positions[mesh.indices[3 * k + 2]];
        const glm::dvec3 e1 = b - a, e2 = c - a, p = glm::cross(ray.direction, e2);
        const double det = glm::dot(e1, p);
        if (std::fabs(det) < 1e-14) continue;
        const double inv = 1.0 / det;
        const glm::dvec3 t0 = ray.origin - a;
        const double u = glm::dot(t0, p) * inv;
        if (u < 0.0 || u > 1.0) continue;
        const glm::dvec3 q = glm::cross(t0, e1);
        const double v = glm::dot(ray.direction, q) * inv;
        if (v < 0.0 || u + v > 1.0) continue;
        const double t = glm::dot(e2, q) * inv;
        if (t > 1e-9 && t < best) {
            best = t;
            tri = k;
            bu = u;
            bv = v;
        }
    }
    if (!std::isfinite(best)) return r;
    r.hit = true;
    const std::uint32_t i0 = mesh.indices[3 * tri], i1 = mesh.indices[3 * tri + 1], i2 = mesh.indices[3 * tri + 2];
    const double w0 = 1.0 - bu - bv;
    r.position = ray.origin + best * ray.direction;
    r.normal = glm::normalize(w0 * glm::dvec3(mesh.normals[i0]) + bu * glm::dvec3(mesh.normals[i1]) +
                              bv * glm::dvec3(mesh.normals[i2]));
    glm::dvec3 tangent{1.0, 0.0, 0.0};
    if (mesh.tangents.size() == mesh.positions.size())
        tangent = w0 * glm::dvec3(mesh.tangents[i0]) + bu * glm::dvec3(mesh.tangents[i1]) +
                  bv * glm::dvec3(mesh.tangents[i2]);
    const ShadingFrame f = shadingFrame(r.normal, tangent, s);
    const glm::dvec3 wi = glm::normalize(s.light.position - r.position);
    const glm::dvec3 wo = glm::normalize(s.camera.eye - r.position);
    const glm::dvec3 wiL{glm::dot(wi, f.t), glm::dot(wi, f.b), glm::dot(wi, f.n)};
    const glm::dvec3 woL{glm::dot(wo, f.t), glm::dot(wo, f.b), glm::dot(wo, f.n)};
    r.lit = wiL.z > 0.0 && woL.z > 0.0;
    r.angles = lookupAngles(wiL, woL);
    r.ih = nearestIndex(grid.theta_h, r.angles.theta_h);
    r.id = nearestIndex(grid.theta_d, r.angles.theta_d);
    // φh wraps: the nearest of the cells either side of 2π.
    double phi = std::fmod(r.angles.phi_h, 2.0 * kPi);
    if (phi < 0.0) phi += 2.0 * kPi;
    r.ip = nearestIndex(grid.phi_h, phi);
    if (!grid.phi_h.empty() && 2.0 * kPi - phi < std::fabs(phi - grid.phi_h[r.ip])) r.ip = 0;
    if (r.lit && meanBrdf.size() == grid.nTheta_h() * grid.nTheta_d() * grid.nPhi_h())
        r.brdf = meanBrdf[grid.fullIndex(r.ih, r.id, r.ip)];
    return r;
}

}  // namespace anicoat
