// glTF loading (gltf_loader.cpp): round trips, node transforms, generated tangents, and broken or
// hostile files, each of which must give a clear error and never crash.
#include <cstring>
#include <fstream>

#include <catch2/catch.hpp>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "anicoat/core/util/error.h"
#include "anicoat/core/geometry/mesh.h"
#include "support/temp_dir.h"

using namespace anicoat;
using nlohmann::json;

namespace {

std::string base64(const std::vector<unsigned char>& d) {
    static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < d.size(); i += 3) {
        const unsigned v = d[i] << 16 | (i + 1 < d.size() ? d[i + 1] << 8 : 0) | (i + 2 < d.size() ? d[i + 2] : 0);
        out += k[v >> 18 & 63];
        out += k[v >> 12 & 63];
        out += i + 1 < d.size() ? k[v >> 6 & 63] : '=';
        out += i + 2 < d.size() ? k[v & 63] : '=';
    }
    return out;
}

// One triangle in the z = 0 plane (positions, then uint16 indices), buffer as a data URI.
json triangleGltf() {
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const std::uint16_t idx[4] = {0, 1, 2, 0};
    std::vector<unsigned char> bin(44);
    std::memcpy(bin.data(), pos, 36);
    std::memcpy(bin.data() + 36, idx, 8);
    json j;
    j["asset"] = {{"version", "2.0"}};
    j["scene"] = 0;
    j["scenes"] = json::array({{{"nodes", {0}}}});
    j["nodes"] = json::array({{{"mesh", 0}}});
    json prim = {{"attributes", {{"POSITION", 0}}}, {"indices", 1}};
    j["meshes"] = json::array({json{{"primitives", json::array({prim})}}});
    j["buffers"] = json::array({{{"byteLength", 44}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
    j["bufferViews"] = json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 36}},
                                    {{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 6}}});
    j["accessors"] = json::array({{{"bufferView", 0},
                                   {"componentType", 5126},
                                   {"count", 3},
                                   {"type", "VEC3"},
                                   {"min", {0, 0, 0}},
                                   {"max", {1, 1, 0}}},
                                  {{"bufferView", 1}, {"componentType", 5123}, {"count", 3}, {"type", "SCALAR"}}});
    return j;
}

std::filesystem::path write(const test::TempDir& dir, const std::string& name, const std::string& text) {
    const auto p = dir / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
}

}  // namespace

TEST_CASE("glTF round trip keeps positions, normals, uvs and tangents", "[gltf]") {
    test::TempDir dir("gltf");
    const Mesh s = makeUvSphere(1.0, 24, 12);
    saveGltf(s, dir / "sphere.gltf");
    const Mesh back = loadGltf(dir / "sphere.gltf");
    REQUIRE(back.vertexCount() == s.vertexCount());
    REQUIRE(back.indices == s.indices);
    for (std::size_t i = 0; i < s.vertexCount(); ++i) {
        REQUIRE(glm::length(back.positions[i] - s.positions[i]) < 1e-6f);
        REQUIRE(glm::length(back.normals[i] - s.normals[i]) < 1e-5f);
        REQUIRE(glm::length(back.tangents[i] - s.tangents[i]) < 1e-5f);
    }
    CHECK(back.uvScale == 1.0);
}

TEST_CASE("The committed car model is makeCarBody's, with its parts and materials", "[gltf]") {
    const std::filesystem::path car = std::filesystem::path(ANICOAT_SOURCE_DIR) / "models" / "car.gltf";
    const Mesh m = loadGltf(car);
    const Mesh made = makeCarBody();
    // Regenerated whenever car_model.cpp changes (anicoat-make-car models/car.gltf).
    // The same triangles (vertices on part boundaries load once per part).
    REQUIRE(m.triangleCount() == made.triangleCount());
    CHECK(m.vertexCount() < made.vertexCount() * 11 / 10);
    for (std::size_t k = 0; k < m.indices.size(); k += 97)
        REQUIRE(glm::length(m.positions[m.indices[k]] - made.positions[made.indices[k]]) < 1e-6f);
    CHECK(meshBounds(m).extent().x == Approx(4.5).epsilon(0.02));
    REQUIRE(m.parts.size() == made.parts.size());
    for (std::size_t k = 0; k < m.parts.size(); ++k) {
        CHECK(m.parts[k].name == made.parts[k].name);
        CHECK(m.parts[k].material == made.parts[k].material);
        CHECK(m.parts[k].indexCount == made.parts[k].indexCount);
    }
    REQUIRE(m.materials.size() == made.materials.size());
    for (std::size_t k = 0; k < m.materials.size(); ++k) {
        CHECK(m.materials[k].name == made.materials[k].name);
        CHECK(glm::length(m.materials[k].baseColor - made.materials[k].baseColor) < 1e-6f);
        CHECK(m.materials[k].roughness == Approx(made.materials[k].roughness));
    }
    // 150 k triangles with normals, uvs and tangents: a few MB (the old slab was 1.1 MB).
    const auto bytes = std::filesystem::file_size(car) + std::filesystem::file_size(car.parent_path() / "car.bin");
    CHECK(bytes < 8u * 1024 * 1024);
}

TEST_CASE("A box without TEXCOORD_0 gets non-zero uv area on every face", "[gltf]") {
    test::TempDir dir("gltf");
    // A unit cube, 8 shared corners, 12 triangles, no normals and no uvs.
    float pos[24];
    for (int k = 0; k < 8; ++k) {
        pos[3 * k] = k & 1 ? 1.0f : 0.0f;
        pos[3 * k + 1] = k & 2 ? 1.0f : 0.0f;
        pos[3 * k + 2] = k & 4 ? 1.0f : 0.0f;
    }
    const std::uint16_t idx[36] = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                                   2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
    std::vector<unsigned char> bin(96 + 72);
    std::memcpy(bin.data(), pos, 96);
    std::memcpy(bin.data() + 96, idx, 72);
    json j = triangleGltf();
    j["buffers"] =
        json::array({{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
    j["bufferViews"] = json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 96}},
                                    {{"buffer", 0}, {"byteOffset", 96}, {"byteLength", 72}}});
    j["accessors"] = json::array({{{"bufferView", 0},
                                   {"componentType", 5126},
                                   {"count", 8},
                                   {"type", "VEC3"},
                                   {"min", {0, 0, 0}},
                                   {"max", {1, 1, 1}}},
                                  {{"bufferView", 1}, {"componentType", 5123}, {"count", 36}, {"type", "SCALAR"}}});
    const Mesh m = loadGltf(write(dir, "cube.gltf", j.dump()));
    REQUIRE(m.triangleCount() == 12);
    for (std::size_t t = 0; t < m.indices.size(); t += 3) {
        const glm::dvec2 d1 = m.uvs[m.indices[t + 1]] - m.uvs[m.indices[t]];
        const glm::dvec2 d2 = m.uvs[m.indices[t + 2]] - m.uvs[m.indices[t]];
        INFO("triangle " << t / 3);
        CHECK(0.5 * std::fabs(d1.x * d2.y - d2.x * d1.y) == Approx(0.5));
    }
    CHECK(m.parts.empty());  // no materials: coating everywhere
}

TEST_CASE("glTF node transforms are applied and missing normals and tangents generated", "[gltf]") {
    test::TempDir dir("gltf");
    json j = triangleGltf();
    j["nodes"] = json::array({{{"children", {1}}, {"translation", {10, 0, 0}}},
                              {{"mesh", 0}, {"scale", {2, 2, 2}}, {"rotation", {0, 0, 0.7071068, 0.7071068}}}});
    const Mesh m = loadGltf(write(dir, "t.gltf", j.dump()));
    REQUIRE(m.vertexCount() == 3);
    // (1,0,0) scaled ×2, turned 90° about z, moved by +10 in x: (10, 2, 0).
    CHECK(m.positions[1].x == Approx(10.0f));
    CHECK(m.positions[1].y == Approx(2.0f));
    CHECK(glm::length(m.normals[0] - glm::vec3(0, 0, 1)) < 1e-5f);
    CHECK(std::fabs(glm::dot(glm::vec3(m.tangents[0]), m.normals[0])) < 1e-5f);
    CHECK(glm::length(glm::vec3(m.tangents[0])) == Approx(1.0f));
}

TEST_CASE("Broken and hostile glTF files give clear errors", "[gltf]") {
    test::TempDir dir("gltf");
    CHECK_THROWS_AS(loadGltf(dir / "missing.gltf"), IoError);
    CHECK_THROWS_AS(loadGltf(write(dir, "empty.gltf", "")), FormatError);
    CHECK_THROWS_WITH(loadGltf(write(dir, "garbage.gltf", "{ this is not json")), Catch::Contains("garbage.gltf"));
    CHECK_THROWS_AS(loadGltf(write(dir, "garbage.glb", std::string(100, '\xff'))), FormatError);

    auto expectError = [&](const std::string& name, json j, const std::string& fragment) {
        INFO(name);
        const auto p = write(dir, name + ".gltf", j.dump());
        CHECK_THROWS_AS(loadGltf(p), FormatError);
        CHECK_THROWS_WITH(loadGltf(p), Catch::Contains(fragment));
    };
    json j = triangleGltf();
    j["accessors"][0]["count"] = 1000000;
    expectError("count", j, "past the end");
    j = triangleGltf();
    j["accessors"][0]["count"] = 4611686018427387904ull;  // overflows count × stride
    expectError("huge", j, "past the end");
    j = triangleGltf();
    j["bufferViews"][0]["byteOffset"] = 40;
    expectError("view", j, "view");
    j = triangleGltf();
    j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 7;
    expectError("accessor", j, "accessor");
    j = triangleGltf();
    j["nodes"] = json::array({{{"mesh", 0}, {"children", {1}}}, {{"children", {0}}}});
    expectError("cycle", j, "cycle");
    j = triangleGltf();
    j["accessors"][1]["componentType"] = 5126;
    expectError("indextype", j, "indices");
    j = triangleGltf();
    j["nodes"][0]["mesh"] = 5;
    expectError("mesh", j, "mesh");
    j = triangleGltf();
    j["buffers"][0]["uri"] = "../../../../etc/passwd";
    expectError("escape", j, "not found");  // fsExists refuses paths outside the folder
    j = triangleGltf();
    j["meshes"][0]["primitives"][0]["attributes"].erase("POSITION");
    expectError("noposition", j, "POSITION");

    // An index past the vertices: hand-made buffer with index 9.
    j = triangleGltf();
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const std::uint16_t idx[4] = {0, 1, 9, 0};
    std::vector<unsigned char> bin(44);
    std::memcpy(bin.data(), pos, 36);
    std::memcpy(bin.data() + 36, idx, 8);
    j["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(bin);
    expectError("index", j, "out of range");
}

TEST_CASE("glTF nested 30,000 levels deep is refused before tinygltf parses it", "[gltf][hostile]") {
    test::TempDir dir("gltf-deep");
    // 60 kB: {"asset":{"version":"2.0"},"extras":[[[...]]]}
    const std::string deep =
        "{\"asset\":{\"version\":\"2.0\"},\"extras\":" + std::string(30000, '[') + std::string(30000, ']') + "}";
    CHECK_THROWS_WITH(loadGltf(write(dir, "deep.gltf", deep)),
                      Catch::Contains("deep.gltf") && Catch::Contains("nests deeper"));
    // The same JSON as the chunk of a binary glTF (glTF 2.0 Sec. 4.4: 12-byte header, chunk
    // length and type, then the JSON).
    std::string glb = "glTF";
    auto u32 = [&](std::uint32_t v) { glb.append(reinterpret_cast<const char*>(&v), 4); };
    u32(2);
    u32(static_cast<std::uint32_t>(20 + deep.size()));
    u32(static_cast<std::uint32_t>(deep.size()));
    glb += "JSON";
    glb += deep;
    CHECK_THROWS_WITH(loadGltf(write(dir, "deep.glb", glb)),
                      Catch::Contains("deep.glb") && Catch::Contains("nests deeper"));
    // A strings with brackets inside does not count as nesting.
    json j = triangleGltf();
    j["asset"]["generator"] = std::string(1000, '[');
    CHECK_NOTHROW(loadGltf(write(dir, "brackets.gltf", j.dump())));
}
