// Meshes: the UV sphere, the car body, generated normals and tangents (mesh.h).
#include <algorithm>
#include <map>
#include <tuple>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/geometry/mesh.h"

using namespace anicoat;

namespace {

// A closed mesh has every edge shared by exactly two triangles (after welding equal positions).
bool closedSurface(const Mesh& m) {
    std::map<std::tuple<long, long, long>, std::uint32_t> weld;
    std::vector<std::uint32_t> id(m.vertexCount());
    for (std::size_t i = 0; i < m.vertexCount(); ++i) {
        const auto& p = m.positions[i];
        const auto key = std::make_tuple(std::lround(p.x * 1e4), std::lround(p.y * 1e4), std::lround(p.z * 1e4));
        id[i] = weld.emplace(key, static_cast<std::uint32_t>(weld.size())).first->second;
    }
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
    for (std::size_t t = 0; t < m.indices.size(); t += 3)
        for (int e = 0; e < 3; ++e) {
            std::uint32_t a = id[m.indices[t + e]], b = id[m.indices[t + (e + 1) % 3]];
            if (a == b) continue;
            edges[{std::min(a, b), std::max(a, b)}]++;
        }
    for (const auto& [e, n] : edges)
        if (n != 2) return false;
    return !edges.empty();
}

}  // namespace

TEST_CASE("The UV sphere has unit normals, tangents along phi and arc-length uvs", "[mesh]") {
    const Mesh s = makeUvSphere(1.0, 64, 32);
    REQUIRE_NOTHROW(s.validate());
    for (std::size_t i = 0; i < s.vertexCount(); ++i) {
        REQUIRE(glm::length(s.positions[i]) == Approx(1.0f));
        REQUIRE(glm::length(s.normals[i] - s.positions[i]) < 1e-5f);
        REQUIRE(std::fabs(glm::dot(glm::vec3(s.tangents[i]), s.normals[i])) < 1e-5f);
    }
    // uv = (φ r, θ r): the equator is 2π long.
    CHECK(s.uvs[32 * 65 / 2 + 64].x == Approx(2.0 * kPi));
    CHECK(closedSurface(s));
    // Surface 4πr² over uv area 2π·π r²: sqrt(2/π) (the tessellation adds a little).
    CHECK(estimateUvScale(s) == Approx(std::sqrt(2.0 / kPi)).epsilon(0.03));
    // Outward winding: the face normal agrees with the vertex normal.
    const auto i0 = s.indices[300], i1 = s.indices[301], i2 = s.indices[302];
    CHECK(glm::dot(glm::cross(s.positions[i1] - s.positions[i0], s.positions[i2] - s.positions[i0]), s.normals[i0]) >
          0);
}

TEST_CASE("Generated tangents follow the uv gradient and normals the faces", "[mesh]") {
    Mesh s = makeUvSphere(2.0, 48, 24);
    const auto analytic = s.tangents;
    generateTangents(s);
    int agree = 0, total = 0;
    for (std::size_t i = 0; i < s.vertexCount(); ++i) {
        const double y = s.positions[i].y / 2.0;
        if (std::fabs(y) > 0.95) continue;  // the poles have no unique uv gradient
        ++total;
        if (glm::dot(glm::vec3(s.tangents[i]), glm::vec3(analytic[i])) > 0.99f) ++agree;
    }
    CHECK(agree == total);
    const auto normals = s.normals;
    generateNormals(s);
    for (std::size_t i = 0; i < s.vertexCount(); ++i)
        if (std::fabs(s.positions[i].y / 2.0) < 0.95) REQUIRE(glm::dot(s.normals[i], normals[i]) > 0.99f);
    // Scaling the positions by 2 doubles the scene units per uv unit.
    Mesh twice = s;
    for (auto& p : twice.positions) p *= 2.0f;
    CHECK(estimateUvScale(twice) == Approx(2.0 * estimateUvScale(s)).epsilon(1e-4));
}

namespace {

struct TriangleStats {
    double minArea = 1e30;  // m²
    int flipped = 0;        // face normal against the mean of its vertex normals
    int badTangents = 0;    // not unit, or not orthogonal to the normal
};

TriangleStats triangleStats(const Mesh& m, std::uint32_t first, std::uint32_t count) {
    TriangleStats s;
    for (std::size_t t = first; t < first + count; t += 3) {
        const auto i0 = m.indices[t], i1 = m.indices[t + 1], i2 = m.indices[t + 2];
        const glm::dvec3 f =
            glm::cross(glm::dvec3(m.positions[i1] - m.positions[i0]), glm::dvec3(m.positions[i2] - m.positions[i0]));
        s.minArea = std::min(s.minArea, 0.5 * glm::length(f));
        const glm::dvec3 nn = glm::dvec3(m.normals[i0] + m.normals[i1] + m.normals[i2]);
        if (glm::dot(f, nn) <= 0.0) ++s.flipped;
        for (auto i : {i0, i1, i2}) {
            const glm::vec3 tt(m.tangents[i]);
            if (std::fabs(glm::length(tt) - 1.0f) > 1e-3f || std::fabs(glm::dot(tt, m.normals[i])) > 1e-3f ||
                std::fabs(m.tangents[i].w) != 1.0f)
                ++s.badTangents;
        }
    }
    return s;
}

Mesh partMesh(const Mesh& m, const std::string& name) {
    Mesh out = m;
    out.indices.clear();
    out.parts.clear();
    for (const auto& p : m.parts)
        if (p.name == name)
            out.indices.insert(out.indices.end(), m.indices.begin() + p.firstIndex,
                               m.indices.begin() + p.firstIndex + p.indexCount);
    return out;
}

}  // namespace

TEST_CASE("The car is closed, car sized, on the ground, with its parts and sound triangles", "[mesh]") {
    const Mesh car = makeCarBody();
    REQUIRE_NOTHROW(car.validate());
    const Bounds b = meshBounds(car);
    CHECK(b.extent().x == Approx(4.5).epsilon(0.02));
    CHECK(b.extent().z == Approx(1.8).epsilon(0.03));
    CHECK(b.max.y == Approx(1.42).epsilon(0.02));
    CHECK(std::fabs(b.min.y) < 1e-3);  // the tyres stand on the ground plane y = 0
    // Every part named, with its material; the paint is the coating.
    std::map<std::string, int> parts;
    for (const auto& p : car.parts) parts[p.name] = p.material;
    for (const char* n : {"paint", "glass", "tyre", "rim", "headlight", "taillight", "trim"})
        CHECK(parts.count(n) == 1);
    CHECK(parts["paint"] == MeshPart::kCoatingMaterial);
    // The body shell (paint, glass, lights, trim together) is closed, and so is every wheel
    // part; no degenerate or flipped triangles; unit tangents orthogonal to the normals.
    Mesh shell = car;
    shell.indices.clear();
    for (const auto& p : car.parts)
        if (p.name != "tyre" && p.name != "rim")
            shell.indices.insert(shell.indices.end(), car.indices.begin() + p.firstIndex,
                                 car.indices.begin() + p.firstIndex + p.indexCount);
    CHECK(closedSurface(shell));
    CHECK(closedSurface(partMesh(car, "tyre")));
    CHECK(closedSurface(partMesh(car, "rim")));
    const TriangleStats st = triangleStats(car, 0, static_cast<std::uint32_t>(car.indices.size()));
    INFO("min triangle area " << st.minArea << " m², flipped " << st.flipped << ", bad tangents " << st.badTangents);
    CHECK(st.minArea > 1e-8);
    CHECK(st.flipped == 0);
    CHECK(st.badTangents == 0);
    // Uvs for flakes: in metres, and no triangle has a zero-area or strongly stretched uv map
    // (uv area within 1 % .. 100 % of the 3D area: the box projection foreshortens by at most
    // the cosine of the face to its axis, ≥ 1/√3 in the worst case).
    double minRatio = 1e9, maxRatio = 0.0;
    for (std::size_t t = 0; t < car.indices.size(); t += 3) {
        const auto i0 = car.indices[t], i1 = car.indices[t + 1], i2 = car.indices[t + 2];
        const double a3 = 0.5 * glm::length(glm::cross(glm::dvec3(car.positions[i1] - car.positions[i0]),
                                                       glm::dvec3(car.positions[i2] - car.positions[i0])));
        const glm::dvec2 d1 = car.uvs[i1] - car.uvs[i0], d2 = car.uvs[i2] - car.uvs[i0];
        const double auv = 0.5 * std::fabs(d1.x * d2.y - d2.x * d1.y);
        minRatio = std::min(minRatio, auv / a3);
        maxRatio = std::max(maxRatio, auv / a3);
    }
    INFO("uv area / 3D area: " << minRatio << " .. " << maxRatio);
    CHECK(minRatio > 0.5);
    CHECK(maxRatio < 1.0001);
}

TEST_CASE("The speed shape panel is curved in two directions and sound", "[mesh]") {
    const Mesh p = makeSpeedShape();
    REQUIRE_NOTHROW(p.validate());
    const Bounds b = meshBounds(p);
    // Arc lengths 0.6 and 0.3 m on radii 0.55 and 1.1 m: chords 2 R sin(L / 2R).
    CHECK(b.extent().x == Approx(2 * 0.55 * std::sin(0.3 / 0.55)).epsilon(0.002));
    CHECK(b.extent().z == Approx(2 * 1.1 * std::sin(0.15 / 1.1)).epsilon(0.002));
    CHECK(std::fabs(b.min.y) < 1e-6);
    // Convex up in both directions: the centre is the highest point, and the normals at the
    // ends lean outwards along x and along z.
    const std::size_t nx = 97, centre = 24 * nx + 48;
    CHECK(p.positions[centre].y == Approx(b.max.y).epsilon(1e-4));
    CHECK(p.normals[24 * nx + 0].x < -0.4f);
    CHECK(p.normals[24 * nx + 96].x > 0.4f);
    CHECK(p.normals[0 * nx + 48].z < -0.1f);
    CHECK(p.normals[48 * nx + 48].z > 0.1f);
    const TriangleStats st = triangleStats(p, 0, static_cast<std::uint32_t>(p.indices.size()));
    CHECK(st.minArea > 1e-6);
    CHECK(st.flipped == 0);
    CHECK(st.badTangents == 0);
    // Uv = arc lengths: the panel's uv area equals its surface area within 1 %.
    CHECK(estimateUvScale(p) == Approx(1.0).epsilon(0.01));
}

TEST_CASE("Box projection gives every face of a box non-zero uv area", "[mesh]") {
    // A unit cube with shared corner vertices (8 of them) and no uvs: a single planar
    // projection gives two of its faces zero uv area.
    Mesh cube;
    cube.name = "cube";
    for (int k = 0; k < 8; ++k)
        cube.positions.emplace_back(k & 1 ? 1.0f : 0.0f, k & 2 ? 1.0f : 0.0f, k & 4 ? 1.0f : 0.0f);
    cube.indices = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                    2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
    generateNormals(cube);
    boxProjectUvs(cube);
    REQUIRE_NOTHROW(cube.validate());
    CHECK(cube.vertexCount() == 24);  // each corner once per face axis
    for (std::size_t t = 0; t < cube.indices.size(); t += 3) {
        const glm::dvec2 d1 = cube.uvs[cube.indices[t + 1]] - cube.uvs[cube.indices[t]];
        const glm::dvec2 d2 = cube.uvs[cube.indices[t + 2]] - cube.uvs[cube.indices[t]];
        CHECK(0.5 * std::fabs(d1.x * d2.y - d2.x * d1.y) == Approx(0.5));  // the face's own area
    }
    for (const auto& t : cube.tangents) CHECK(glm::length(glm::vec3(t)) == Approx(1.0f));
}

TEST_CASE("Mesh validation names what is wrong", "[mesh]") {
    Mesh m = makeUvSphere(1.0, 8, 4);
    m.indices.push_back(1000);
    m.indices.push_back(0);
    m.indices.push_back(1);
    CHECK_THROWS_WITH(m.validate(), Catch::Contains("out of range"));
    m = makeUvSphere(1.0, 8, 4);
    m.normals.pop_back();
    CHECK_THROWS_AS(m.validate(), FormatError);
    m = makeUvSphere(1.0, 8, 4);
    m.positions[3].x = std::nanf("");
    CHECK_THROWS_WITH(m.validate(), Catch::Contains("non-finite"));
    CHECK_THROWS_AS(makeUvSphere(-1.0), ValueError);
}
