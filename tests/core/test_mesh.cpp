// Meshes: the UV sphere, the car body, generated normals and tangents (mesh.h).
#include <map>
#include <tuple>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>

#include "anicoat/core/angles.h"
#include "anicoat/core/error.h"
#include "anicoat/core/mesh.h"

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
    CHECK(glm::dot(glm::cross(s.positions[i1] - s.positions[i0], s.positions[i2] - s.positions[i0]), s.normals[i0]) > 0);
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

TEST_CASE("The car body is closed, smooth and car sized", "[mesh]") {
    const Mesh car = makeCarBody(80, 48);
    REQUIRE_NOTHROW(car.validate());
    const Bounds b = meshBounds(car);
    CHECK(b.extent().x == Approx(4.4).epsilon(0.01));
    CHECK(b.extent().z == Approx(1.8).epsilon(0.02));
    CHECK(b.max.y == Approx(1.45).epsilon(0.02));
    CHECK(closedSurface(car));
    // Smooth: neighbouring normals along a section differ by less than 25°.
    for (int j = 0; j < 48; ++j) {
        const std::size_t a = 40 * 49 + j, c = a + 1;
        REQUIRE(glm::dot(car.normals[a], car.normals[c]) > std::cos(degToRad(25.0)));
    }
    // Normals point outwards (away from the length axis), tangents run along the length.
    const std::size_t mid = 40 * 49 + 12;
    CHECK(glm::dot(car.normals[mid], glm::vec3(0, car.positions[mid].y - 0.8f, car.positions[mid].z)) > 0);
    CHECK(std::fabs(car.tangents[mid].x) > 0.9f);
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
