#include "anicoat/view/hover_probe.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "anicoat/core/shading/alignment_field.h"
#include "anicoat/core/geometry/angles.h"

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

std::optional<MeshHit> nearestHit(const Mesh& mesh, const Ray& ray) {
    std::optional<MeshHit> best;
    const std::size_t n = mesh.triangleCount();
    for (std::size_t k = 0; k < n; ++k) {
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
        if (t > 1e-9 && (!best || t < best->t)) best = MeshHit{t, k, u, v};
    }
    return best;
}

ProbeResult probeView(const Mesh& mesh, const ShadingSettings& s, int width, int height, double px, double py,
                      const AngularGrid& grid, const std::vector<double>& meanBrdf) {
    ProbeResult r;
    if (width <= 0 || height <= 0) return r;
    const Ray ray = viewRay(s.camera, width, height, px, py);
    const std::optional<MeshHit> hit = nearestHit(mesh, ray);
    if (!hit) return r;
    const double best = hit->t, bu = hit->u, bv = hit->v;
    const std::size_t tri = hit->triangle;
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
    glm::dvec2 uv{0.0};
    if (mesh.uvs.size() == mesh.positions.size())
        uv = w0 * glm::dvec2(mesh.uvs[i0]) + bu * glm::dvec2(mesh.uvs[i1]) + bv * glm::dvec2(mesh.uvs[i2]);
    // The frame the renderer uses, alignment field included (alignment_field.h).
    const ShadingFrame f = alignmentFrame(r.position, r.normal, tangent, uv * mesh.uvScale, s);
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

AngleMap angleMap(const Mesh& mesh, const ShadingSettings& s, int width, int height) {
    AngleMap m;
    if (width <= 0 || height <= 0) return m;
    m.width = width;
    m.height = height;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    m.theta_h.assign(static_cast<std::size_t>(width) * height, nan);
    m.phi_h.assign(m.theta_h.size(), nan);
    std::vector<double> depth(m.theta_h.size(), std::numeric_limits<double>::infinity());
    const Camera& c = s.camera;
    const glm::dvec3 fwd = glm::normalize(c.target - c.eye), right = glm::normalize(glm::cross(fwd, c.up));
    const glm::dvec3 up = glm::cross(right, fwd);
    const double ty = std::tan(degToRad(c.fovYDeg) * 0.5), tx = ty * width / height;
    // Screen position (pixels, rows from the top) and view depth of each vertex.
    std::vector<glm::dvec3> screen(mesh.positions.size());
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        const glm::dvec3 d = glm::dvec3(mesh.positions[i]) - c.eye;
        const double z = glm::dot(d, fwd);
        screen[i] = z > 1e-9 ? glm::dvec3((glm::dot(d, right) / (z * tx) + 1.0) * 0.5 * width,
                                          (1.0 - glm::dot(d, up) / (z * ty)) * 0.5 * height, z)
                             : glm::dvec3(std::numeric_limits<double>::quiet_NaN());
    }
    const bool tangents = mesh.tangents.size() == mesh.positions.size();
    for (std::size_t k = 0; k + 2 < mesh.indices.size(); k += 3) {
        const std::uint32_t i[3] = {mesh.indices[k], mesh.indices[k + 1], mesh.indices[k + 2]};
        const glm::dvec3 a = screen[i[0]], b = screen[i[1]], cc = screen[i[2]];
        if (!(a.z > 0.0 && b.z > 0.0 && cc.z > 0.0)) continue;
        const double area = (b.x - a.x) * (cc.y - a.y) - (b.y - a.y) * (cc.x - a.x);
        if (std::fabs(area) < 1e-12) continue;
        const int x0 = std::max(0, int(std::floor(std::min({a.x, b.x, cc.x})))),
                  x1 = std::min(width - 1, int(std::ceil(std::max({a.x, b.x, cc.x}))));
        const int y0 = std::max(0, int(std::floor(std::min({a.y, b.y, cc.y})))),
                  y1 = std::min(height - 1, int(std::ceil(std::max({a.y, b.y, cc.y}))));
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                const double px = x + 0.5, py = y + 0.5;
                const double w1 = ((px - a.x) * (cc.y - a.y) - (py - a.y) * (cc.x - a.x)) / area;
                const double w2 = ((b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x)) / area;
                const double w0 = 1.0 - w1 - w2;
                if (w0 < 0.0 || w1 < 0.0 || w2 < 0.0) continue;
                const double z = w0 * a.z + w1 * b.z + w2 * cc.z;
                const std::size_t at = static_cast<std::size_t>(y) * width + x;
                if (z >= depth[at]) continue;
                depth[at] = z;
                const glm::dvec3 pos = w0 * glm::dvec3(mesh.positions[i[0]]) + w1 * glm::dvec3(mesh.positions[i[1]]) +
                                       w2 * glm::dvec3(mesh.positions[i[2]]);
                const glm::dvec3 n =
                    glm::normalize(w0 * glm::dvec3(mesh.normals[i[0]]) + w1 * glm::dvec3(mesh.normals[i[1]]) +
                                   w2 * glm::dvec3(mesh.normals[i[2]]));
                const glm::dvec3 t = tangents
                                         ? w0 * glm::dvec3(mesh.tangents[i[0]]) + w1 * glm::dvec3(mesh.tangents[i[1]]) +
                                               w2 * glm::dvec3(mesh.tangents[i[2]])
                                         : glm::dvec3(1.0, 0.0, 0.0);
                const ShadingFrame f = shadingFrame(n, t, s);
                const glm::dvec3 wi = glm::normalize(s.light.position - pos), wo = glm::normalize(c.eye - pos);
                const glm::dvec3 wiL{glm::dot(wi, f.t), glm::dot(wi, f.b), glm::dot(wi, f.n)};
                const glm::dvec3 woL{glm::dot(wo, f.t), glm::dot(wo, f.b), glm::dot(wo, f.n)};
                if (wiL.z <= 0.0 || woL.z <= 0.0) {
                    m.theta_h[at] = m.phi_h[at] = nan;
                    continue;
                }
                const LookupAngles l = lookupAngles(wiL, woL);
                double phi = std::fmod(l.phi_h, 2.0 * kPi);
                if (phi < 0.0) phi += 2.0 * kPi;
                m.theta_h[at] = static_cast<float>(l.theta_h);
                m.phi_h[at] = static_cast<float>(phi);
            }
    }
    return m;
}

}  // namespace anicoat
