#include "anicoat/core/mesh.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

#include "anicoat/core/angles.h"
#include "anicoat/core/error.h"

namespace anicoat {

namespace {

bool finite3(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Any unit vector orthogonal to n.
glm::vec3 anyOrthogonal(const glm::vec3& n) {
    const glm::vec3 a = std::fabs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    return glm::normalize(glm::cross(n, a));
}

}  // namespace

void Mesh::validate() const {
    const std::string what = "mesh '" + name + "'";
    const std::size_t n = positions.size();
    if (n == 0) throw FormatError(what + " has no vertices");
    if (normals.size() != n || uvs.size() != n || tangents.size() != n)
        throw FormatError(what + ": normals/uvs/tangents do not match the " + std::to_string(n) + " positions");
    if (indices.empty() || indices.size() % 3 != 0)
        throw FormatError(what + ": index count " + std::to_string(indices.size()) + " is not a positive multiple of 3");
    for (std::uint32_t i : indices)
        if (i >= n) throw FormatError(what + ": index " + std::to_string(i) + " out of range");
    for (std::size_t i = 0; i < n; ++i) {
        if (!finite3(positions[i]) || !finite3(normals[i]) || !std::isfinite(uvs[i].x) || !std::isfinite(uvs[i].y) ||
            !finite3(glm::vec3(tangents[i])))
            throw FormatError(what + ": vertex " + std::to_string(i) + " holds a non-finite value");
    }
    if (!(uvScale > 0.0) || !std::isfinite(uvScale)) throw FormatError(what + ": uvScale must be positive");
}

Bounds meshBounds(const Mesh& mesh) {
    Bounds b;
    if (mesh.positions.empty()) return b;
    b.min = b.max = glm::dvec3(mesh.positions[0]);
    for (const auto& p : mesh.positions) {
        b.min = glm::min(b.min, glm::dvec3(p));
        b.max = glm::max(b.max, glm::dvec3(p));
    }
    return b;
}

Mesh makeUvSphere(double radius, int longitudeSegments, int latitudeSegments) {
    if (!(radius > 0.0)) throw ValueError("sphere radius must be positive");
    if (longitudeSegments < 3 || latitudeSegments < 2) throw ValueError("sphere needs >= 3 x 2 segments");
    Mesh m;
    m.name = "sphere";
    const int nu = longitudeSegments, nv = latitudeSegments;
    for (int j = 0; j <= nv; ++j) {
        const double theta = kPi * j / nv;
        for (int i = 0; i <= nu; ++i) {
            const double phi = 2.0 * kPi * i / nu;
            const glm::dvec3 n{std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi)};
            m.positions.emplace_back(n * radius);
            m.normals.emplace_back(n);
            m.uvs.emplace_back(phi * radius, theta * radius);
            // ∂P/∂φ direction; well defined also at the poles (limit along the meridian).
            // Bitangent ∂P/∂v = ∂P/∂θ = −cross(n, t): handedness −1.
            m.tangents.emplace_back(-std::sin(phi), 0.0, -std::cos(phi), -1.0);
        }
    }
    for (int j = 0; j < nv; ++j) {
        for (int i = 0; i < nu; ++i) {
            const std::uint32_t a = j * (nu + 1) + i, b = a + 1, c = a + (nu + 1), d = c + 1;
            // Counter-clockwise seen from outside.
            if (j != 0) m.indices.insert(m.indices.end(), {a, c, b});
            if (j != nv - 1) m.indices.insert(m.indices.end(), {b, c, d});
        }
    }
    return m;
}

namespace {

double smoothstep(double a, double b, double x) {
    const double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

// A point of the car body at length parameter s ∈ [0, 1] and section angle t ∈ [0, 2π).
glm::dvec3 carPoint(double s, double t) {
    constexpr double kLength = 4.4, kHalfWidth = 0.9, kBottom = 0.3;
    const double x = -0.5 * kLength * std::cos(kPi * s);  // denser rings at both ends
    const double r = std::fabs(2.0 * x / kLength);
    // Ends close like a superellipsoid: the section shrinks to a point at x = ±L/2.
    const double close = std::pow(std::max(0.0, 1.0 - std::pow(r, 3.0)), 1.0 / 3.0);
    // Beltline 1.0 m, a cabin rising to 1.45 m between the windscreen and the rear window,
    // a slightly lower hood at the front.
    const double cabin = smoothstep(0.75, 0.2, x) * smoothstep(-1.55, -0.85, x);
    const double hood = 0.08 * smoothstep(0.6, 2.2, x);
    const double top = 1.0 - hood + 0.45 * cabin;
    const double yc = 0.5 * (top + kBottom), h = 0.5 * (top - kBottom) * close;
    const double w = kHalfWidth * close * (1.0 - 0.12 * cabin * std::max(0.0, std::sin(t)));
    // Superellipse exponent 2/4: boxy sides with rounded edges.
    auto sp = [](double v) { return std::copysign(std::pow(std::fabs(v), 0.5), v); };
    return {x, yc + h * sp(std::sin(t)), w * sp(std::cos(t))};
}

}  // namespace

Mesh makeCarBody(int ns, int nt) {
    if (ns < 8 || nt < 8) throw ValueError("car body needs at least 8 x 8 segments");
    Mesh m;
    m.name = "car";
    // Arc length around each section for v, along the top line for u.
    std::vector<double> uAlong(ns + 1, 0.0);
    for (int i = 1; i <= ns; ++i)
        uAlong[i] = uAlong[i - 1] + glm::length(carPoint(double(i) / ns, kPi / 2) - carPoint(double(i - 1) / ns, kPi / 2));
    for (int i = 0; i <= ns; ++i) {
        const double s = double(i) / ns;
        double v = 0.0;
        glm::dvec3 prev = carPoint(s, 0.0);
        for (int j = 0; j <= nt; ++j) {
            const double t = 2.0 * kPi * j / nt;
            const glm::dvec3 p = carPoint(s, t);
            v += glm::length(p - prev);
            prev = p;
            // Central differences of the parametric surface: smooth across the t seam.
            const double hs = 1e-4, ht = 1e-4;
            const glm::dvec3 ds = carPoint(std::min(1.0, s + hs), t) - carPoint(std::max(0.0, s - hs), t);
            const glm::dvec3 dt = carPoint(s, t + ht) - carPoint(s, t - ht);
            glm::dvec3 n = glm::cross(ds, dt);
            if (glm::length(n) < 1e-12) n = glm::dvec3(i == 0 ? -1.0 : 1.0, 0.0, 0.0);  // the end points
            n = glm::normalize(n);
            // Outward: away from the section centre.
            const glm::dvec3 c{p.x, carPoint(s, kPi / 2).y * 0.5 + carPoint(s, 3 * kPi / 2).y * 0.5, 0.0};
            if (glm::dot(n, p - c) < 0.0 && glm::length(p - c) > 1e-9) n = -n;
            glm::dvec3 tan = ds - n * glm::dot(n, ds);
            if (glm::length(tan) < 1e-12) tan = glm::cross(n, glm::dvec3(0, 1, 0));
            if (glm::length(tan) < 1e-12) tan = glm::dvec3(0, 0, 1);
            tan = glm::normalize(tan);
            m.positions.emplace_back(p);
            m.normals.emplace_back(n);
            m.uvs.emplace_back(uAlong[i], v);
            const double hand = glm::dot(glm::cross(n, tan), dt) < 0.0 ? -1.0 : 1.0;
            m.tangents.emplace_back(glm::vec3(tan), static_cast<float>(hand));
        }
    }
    for (int i = 0; i < ns; ++i)
        for (int j = 0; j < nt; ++j) {
            const std::uint32_t a = i * (nt + 1) + j, b = a + 1, c = a + (nt + 1), d = c + 1;
            // Orient each triangle so that its face normal agrees with the vertex normals.
            auto tri = [&](std::uint32_t p0, std::uint32_t p1, std::uint32_t p2) {
                const glm::vec3 f = glm::cross(m.positions[p1] - m.positions[p0], m.positions[p2] - m.positions[p0]);
                if (glm::length(f) < 1e-14f) return;  // degenerate at the closed ends
                const glm::vec3 nn = m.normals[p0] + m.normals[p1] + m.normals[p2];
                if (glm::dot(f, nn) >= 0.0f) m.indices.insert(m.indices.end(), {p0, p1, p2});
                else m.indices.insert(m.indices.end(), {p0, p2, p1});
            };
            tri(a, c, b);
            tri(b, c, d);
        }
    return m;
}

void generateNormals(Mesh& mesh) {
    mesh.normals.assign(mesh.positions.size(), glm::vec3(0.0f));
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const auto i0 = mesh.indices[t], i1 = mesh.indices[t + 1], i2 = mesh.indices[t + 2];
        // Unnormalized cross product: area weighting.
        const glm::vec3 f = glm::cross(mesh.positions[i1] - mesh.positions[i0], mesh.positions[i2] - mesh.positions[i0]);
        mesh.normals[i0] += f;
        mesh.normals[i1] += f;
        mesh.normals[i2] += f;
    }
    for (auto& n : mesh.normals) {
        const float len = glm::length(n);
        n = len > 0.0f && std::isfinite(len) ? n / len : glm::vec3(0, 1, 0);
    }
}

void generateTangents(Mesh& mesh) {
    const std::size_t n = mesh.positions.size();
    std::vector<glm::vec3> tan(n, glm::vec3(0.0f)), bit(n, glm::vec3(0.0f));
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const auto i0 = mesh.indices[t], i1 = mesh.indices[t + 1], i2 = mesh.indices[t + 2];
        const glm::vec3 e1 = mesh.positions[i1] - mesh.positions[i0], e2 = mesh.positions[i2] - mesh.positions[i0];
        const glm::vec2 d1 = mesh.uvs[i1] - mesh.uvs[i0], d2 = mesh.uvs[i2] - mesh.uvs[i0];
        const float det = d1.x * d2.y - d2.x * d1.y;
        if (std::fabs(det) < 1e-20f) continue;
        const float r = 1.0f / det;
        const glm::vec3 sdir = (e1 * d2.y - e2 * d1.y) * r;  // Lengyel 2001
        const glm::vec3 tdir = (e2 * d1.x - e1 * d2.x) * r;
        if (!finite3(sdir) || !finite3(tdir)) continue;
        for (auto i : {i0, i1, i2}) {
            tan[i] += sdir;
            bit[i] += tdir;
        }
    }
    mesh.tangents.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const glm::vec3 nn = mesh.normals[i];
        glm::vec3 t = tan[i] - nn * glm::dot(nn, tan[i]);  // Gram-Schmidt
        const float len = glm::length(t);
        t = len > 1e-12f && std::isfinite(len) ? t / len : anyOrthogonal(nn);
        const float w = glm::dot(glm::cross(nn, t), bit[i]) < 0.0f ? -1.0f : 1.0f;
        mesh.tangents[i] = glm::vec4(t, w);
    }
}

double estimateUvScale(const Mesh& mesh) {
    double area3 = 0.0, areaUv = 0.0;
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const auto i0 = mesh.indices[t], i1 = mesh.indices[t + 1], i2 = mesh.indices[t + 2];
        area3 += 0.5 * glm::length(glm::cross(glm::dvec3(mesh.positions[i1] - mesh.positions[i0]),
                                              glm::dvec3(mesh.positions[i2] - mesh.positions[i0])));
        const glm::dvec2 d1 = mesh.uvs[i1] - mesh.uvs[i0], d2 = mesh.uvs[i2] - mesh.uvs[i0];
        areaUv += 0.5 * std::fabs(d1.x * d2.y - d2.x * d1.y);
    }
    if (!(areaUv > 0.0) || !std::isfinite(area3 / areaUv)) return 1.0;
    return std::sqrt(area3 / areaUv);
}

}  // namespace anicoat
