#include "anicoat/core/geometry/mesh.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"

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
        throw FormatError(what + ": index count " + std::to_string(indices.size()) +
                          " is not a positive multiple of 3");
    for (std::uint32_t i : indices)
        if (i >= n) throw FormatError(what + ": index " + std::to_string(i) + " out of range");
    for (std::size_t i = 0; i < n; ++i) {
        if (!finite3(positions[i]) || !finite3(normals[i]) || !std::isfinite(uvs[i].x) || !std::isfinite(uvs[i].y) ||
            !finite3(glm::vec3(tangents[i])))
            throw FormatError(what + ": vertex " + std::to_string(i) + " holds a non-finite value");
    }
    if (!(uvScale > 0.0) || !std::isfinite(uvScale)) throw FormatError(what + ": uvScale must be positive");
    std::size_t next = 0;
    for (const MeshPart& p : parts) {
        if (p.firstIndex != next || p.indexCount % 3 != 0 || p.indexCount == 0)
            throw FormatError(what + ": part '" + p.name + "' does not continue the previous one with whole triangles");
        if (p.material != MeshPart::kCoatingMaterial &&
            (p.material < 0 || static_cast<std::size_t>(p.material) >= materials.size()))
            throw FormatError(what + ": part '" + p.name + "' refers to material " + std::to_string(p.material) +
                              " of " + std::to_string(materials.size()));
        next += p.indexCount;
    }
    if (!parts.empty() && next != indices.size())
        throw FormatError(what + ": the parts cover " + std::to_string(next) + " of " + std::to_string(indices.size()) +
                          " indices");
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

void generateNormals(Mesh& mesh) {
    mesh.normals.assign(mesh.positions.size(), glm::vec3(0.0f));
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const auto i0 = mesh.indices[t], i1 = mesh.indices[t + 1], i2 = mesh.indices[t + 2];
        // Unnormalized cross product: area weighting.
        const glm::vec3 f =
            glm::cross(mesh.positions[i1] - mesh.positions[i0], mesh.positions[i2] - mesh.positions[i0]);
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

void boxProjectUvs(Mesh& mesh) {
    if (mesh.normals.size() != mesh.positions.size()) generateNormals(mesh);
    // One copy of a vertex per projection axis that uses it.
    std::vector<std::uint32_t> copy(mesh.positions.size() * 3, UINT32_MAX);
    std::vector<glm::vec3> pos, nor;
    std::vector<glm::vec2> uv;
    pos.reserve(mesh.positions.size());
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const glm::vec3 a = mesh.positions[mesh.indices[t]], b = mesh.positions[mesh.indices[t + 1]],
                        c = mesh.positions[mesh.indices[t + 2]];
        const glm::vec3 f = glm::abs(glm::cross(b - a, c - a));
        const int axis = f.x >= f.y && f.x >= f.z ? 0 : f.y >= f.z ? 1 : 2;
        // The two other axes, in an order that keeps the projection right-handed about +axis.
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t i = mesh.indices[t + k];
            std::uint32_t& c3 = copy[static_cast<std::size_t>(i) * 3 + axis];
            if (c3 == UINT32_MAX) {
                c3 = static_cast<std::uint32_t>(pos.size());
                pos.push_back(mesh.positions[i]);
                nor.push_back(mesh.normals[i]);
                uv.emplace_back(mesh.positions[i][u], mesh.positions[i][v]);
            }
            mesh.indices[t + k] = c3;
        }
    }
    mesh.positions = std::move(pos);
    mesh.normals = std::move(nor);
    mesh.uvs = std::move(uv);
    mesh.uvScale = 1.0;
    generateTangents(mesh);
}

Mesh makeSpeedShape(int nx, int nz) {
    if (nx < 4 || nz < 4) throw ValueError("speed shape needs at least 4 x 4 segments");
    // A patch of a torus-like double curvature: radius Rx along x, Rz along z (convex, +y up).
    constexpr double kRx = 0.55, kRz = 1.1, kHalfX = 0.3, kHalfZ = 0.15;
    Mesh m;
    m.name = "panel";
    const double ax = kHalfX / kRx, az = kHalfZ / kRz;  // half angles
    auto point = [&](double a, double b) {
        // Rotate by a about z (curvature along x, radius kRx) on a circle of radius kRz about x.
        const glm::dvec3 onZ{0.0, kRz * std::cos(b) - (kRz - kRx), kRz * std::sin(b)};
        const double r = onZ.y;  // distance from the x-curvature centre (at y = 0 before the shift)
        return glm::dvec3(r * std::sin(a), r * std::cos(a), onZ.z);
    };
    double ymin = 1e9;
    for (int i = 0; i <= nx; ++i)
        for (int j = 0; j <= nz; ++j) ymin = std::min(ymin, point(-ax + 2 * ax * i / nx, -az + 2 * az * j / nz).y);
    for (int j = 0; j <= nz; ++j) {
        const double b = -az + 2.0 * az * j / nz;
        for (int i = 0; i <= nx; ++i) {
            const double a = -ax + 2.0 * ax * i / nx;
            const glm::dvec3 p = point(a, b);
            const double h = 1e-5;
            const glm::dvec3 da = point(a + h, b) - point(a - h, b), db = point(a, b + h) - point(a, b - h);
            glm::dvec3 n = glm::normalize(glm::cross(db, da));
            if (n.y < 0) n = -n;
            m.positions.emplace_back(p - glm::dvec3(0.0, ymin, 0.0));
            m.normals.emplace_back(n);
            // Arc lengths: along x on this row's circle (radius kRz cos b − (kRz − kRx)), along z
            // on the kRz circle.
            m.uvs.emplace_back(a * (kRz * std::cos(b) - (kRz - kRx)), b * kRz);
            const glm::dvec3 t = glm::normalize(da);
            m.tangents.emplace_back(glm::vec3(t), glm::dot(glm::cross(n, t), db) < 0.0 ? -1.0f : 1.0f);
        }
    }
    for (int j = 0; j < nz; ++j)
        for (int i = 0; i < nx; ++i) {
            const std::uint32_t a = j * (nx + 1) + i, b = a + 1, c = a + (nx + 1), d = c + 1;
            // Counter-clockwise seen from +y: (x, z) → a, c, b has normal +y.
            m.indices.insert(m.indices.end(), {a, c, b, b, c, d});
        }
    return m;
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
