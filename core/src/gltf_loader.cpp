// glTF 2.0 through tinygltf: the only file that includes it. Every accessor is bounds-checked
// against its buffer view and buffer before it is read, node graphs are walked with a depth
// limit and a visited set (cycles), file system access is confined to the file's folder and
// images are never decoded: a broken or hostile file gives FormatError, never a crash.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <set>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "anicoat/core/error.h"
#include "anicoat/core/json_limits.h"
#include "anicoat/core/mesh.h"

namespace anicoat {

namespace {

// 1 GiB: far above any mesh we draw, far below what would exhaust the machine.
constexpr std::uintmax_t kMaxFileBytes = 1ull << 30;
constexpr int kMaxNodeDepth = 64;

struct FsContext {
    std::filesystem::path base;
};

bool insideBase(const FsContext& ctx, const std::string& file) {
    std::error_code ec;
    const auto canon = std::filesystem::weakly_canonical(file, ec);
    if (ec) return false;
    const auto rel = canon.lexically_relative(ctx.base);
    return !rel.empty() && *rel.begin() != "..";
}

bool fsExists(const std::string& file, void* user) {
    std::error_code ec;
    return insideBase(*static_cast<FsContext*>(user), file) && std::filesystem::is_regular_file(file, ec);
}

// No shell expansion (tinygltf's default runs wordexp on the path).
std::string fsExpand(const std::string& file, void*) { return file; }

bool fsRead(std::vector<unsigned char>* out, std::string* err, const std::string& file, void* user) {
    if (!insideBase(*static_cast<FsContext*>(user), file)) {
        if (err) *err += "refusing to read " + file + " outside the glTF's folder\n";
        return false;
    }
    std::error_code ec;
    const auto size = std::filesystem::file_size(file, ec);
    if (ec || size > kMaxFileBytes) {
        if (err) *err += "cannot read " + file + " (missing or larger than 1 GiB)\n";
        return false;
    }
    std::ifstream in(file, std::ios::binary);
    out->resize(static_cast<std::size_t>(size));
    if (size && !in.read(reinterpret_cast<char*>(out->data()), static_cast<std::streamsize>(size))) {
        if (err) *err += "cannot read " + file + "\n";
        return false;
    }
    return true;
}

bool fsWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err += "the loader never writes\n";
    return false;
}

// Images are not needed for shading: accept them without decoding.
bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
    return true;
}

class Reader {
public:
    Reader(const tinygltf::Model& model, std::string file) : m_model(model), m_file(std::move(file)) {}

    [[noreturn]] void fail(const std::string& what) const { throw FormatError(m_file + ": " + what); }

    // Reads `components` floats per element (normalized integers are converted).
    std::vector<float> readFloats(int accessorIndex, int components, const char* what) const {
        const tinygltf::Accessor& a = accessor(accessorIndex, what);
        const int n = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
        if (n != components) fail(std::string(what) + " has " + std::to_string(n) + " components, expected " +
                                  std::to_string(components));
        const int csize = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
        if (csize <= 0) fail(std::string(what) + " has an unknown component type");
        if (a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT && !a.normalized)
            fail(std::string(what) + " must be float or normalized integers");
        const unsigned char* base = nullptr;
        std::size_t stride = 0;
        locate(a, static_cast<std::size_t>(n * csize), what, base, stride);
        std::vector<float> out(a.count * static_cast<std::size_t>(n));
        for (std::size_t i = 0; i < a.count; ++i)
            for (int c = 0; c < n; ++c) {
                const unsigned char* p = base + i * stride + static_cast<std::size_t>(c) * csize;
                float v = 0.0f;
                switch (a.componentType) {
                    case TINYGLTF_COMPONENT_TYPE_FLOAT: std::memcpy(&v, p, 4); break;
                    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: v = *p / 255.0f; break;
                    case TINYGLTF_COMPONENT_TYPE_BYTE: v = std::max(static_cast<signed char>(*p) / 127.0f, -1.0f); break;
                    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                        std::uint16_t s;
                        std::memcpy(&s, p, 2);
                        v = s / 65535.0f;
                        break;
                    }
                    case TINYGLTF_COMPONENT_TYPE_SHORT: {
                        std::int16_t s;
                        std::memcpy(&s, p, 2);
                        v = std::max(s / 32767.0f, -1.0f);
                        break;
                    }
                    default: fail(std::string(what) + " has an unsupported component type");
                }
                if (!std::isfinite(v)) fail(std::string(what) + " holds a non-finite value");
                out[i * n + c] = v;
            }
        return out;
    }

    std::vector<std::uint32_t> readIndices(int accessorIndex, std::size_t vertexCount) const {
        const tinygltf::Accessor& a = accessor(accessorIndex, "indices");
        if (a.type != TINYGLTF_TYPE_SCALAR) fail("indices are not scalars");
        const int csize = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
        if (a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
            a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            fail("indices must be unsigned integers");
        const unsigned char* base = nullptr;
        std::size_t stride = 0;
        locate(a, static_cast<std::size_t>(csize), "indices", base, stride);
        std::vector<std::uint32_t> out(a.count);
        for (std::size_t i = 0; i < a.count; ++i) {
            const unsigned char* p = base + i * stride;
            std::uint32_t v = 0;
            if (csize == 1) v = *p;
            else if (csize == 2) {
                std::uint16_t s;
                std::memcpy(&s, p, 2);
                v = s;
            } else std::memcpy(&v, p, 4);
            if (v >= vertexCount) fail("index " + std::to_string(v) + " is out of range (" +
                                       std::to_string(vertexCount) + " vertices)");
            out[i] = v;
        }
        return out;
    }

    const tinygltf::Accessor& accessor(int index, const char* what) const {
        if (index < 0 || static_cast<std::size_t>(index) >= m_model.accessors.size())
            fail(std::string(what) + " refers to accessor " + std::to_string(index) + " that does not exist");
        return m_model.accessors[static_cast<std::size_t>(index)];
    }

private:
    void locate(const tinygltf::Accessor& a, std::size_t elemSize, const char* what, const unsigned char*& base,
                std::size_t& stride) const {
        if (a.sparse.isSparse) fail(std::string(what) + " is a sparse accessor (not supported)");
        if (a.bufferView < 0 || static_cast<std::size_t>(a.bufferView) >= m_model.bufferViews.size())
            fail(std::string(what) + " has no valid buffer view");
        const tinygltf::BufferView& v = m_model.bufferViews[static_cast<std::size_t>(a.bufferView)];
        if (v.buffer < 0 || static_cast<std::size_t>(v.buffer) >= m_model.buffers.size())
            fail(std::string(what) + "'s buffer view refers to a missing buffer");
        const tinygltf::Buffer& b = m_model.buffers[static_cast<std::size_t>(v.buffer)];
        stride = v.byteStride ? v.byteStride : elemSize;
        if (stride < elemSize) fail(std::string(what) + " has a byte stride smaller than its element");
        // Overflow-safe: every quantity is checked against the buffer size before it is added.
        const std::size_t bufSize = b.data.size();
        if (v.byteOffset > bufSize || v.byteLength > bufSize - v.byteOffset)
            fail(std::string(what) + "'s buffer view lies outside its buffer");
        if (a.byteOffset > v.byteLength) fail(std::string(what) + " starts outside its buffer view");
        if (a.count == 0) fail(std::string(what) + " is empty");
        const std::size_t avail = v.byteLength - a.byteOffset;
        if (a.count - 1 > (avail - std::min(avail, elemSize)) / stride || avail < elemSize)
            fail(std::string(what) + " reads past the end of its buffer view (" + std::to_string(a.count) +
                 " elements)");
        base = b.data.data() + v.byteOffset + a.byteOffset;
    }

    const tinygltf::Model& m_model;
    std::string m_file;
};

glm::dmat4 nodeMatrix(const tinygltf::Node& n) {
    if (n.matrix.size() == 16) return glm::make_mat4(n.matrix.data());
    glm::dmat4 m(1.0);
    if (n.translation.size() == 3) m = glm::translate(m, glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
    if (n.rotation.size() == 4) {
        const glm::dquat q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);  // glTF stores x, y, z, w
        m = m * glm::mat4_cast(glm::normalize(q));
    }
    if (n.scale.size() == 3) m = glm::scale(m, glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
    return m;
}

// tinygltf parses with nlohmann::json's recursive DOM: 30,000 nested arrays (60 kB) overflow the
// stack. The JSON (the whole .gltf, or the JSON chunk of a .glb) is depth-scanned first.
void precheckGltfJson(const std::filesystem::path& path, const std::string& file, bool binary) {
    std::string text = readFileBounded(path, kMaxFileBytes);
    if (binary && text.size() >= 20 && text.compare(0, 4, "glTF") == 0) {
        std::uint32_t chunkLen = 0;
        std::memcpy(&chunkLen, text.data() + 12, 4);  // little-endian, as glTF 2.0 Sec. 4.4 specifies
        text = text.substr(20, std::min<std::size_t>(chunkLen, text.size() - 20));
    }
    checkJsonDepth(text, file + ": glTF", kMaxJsonDepth);
}

}  // namespace

Mesh loadGltf(const std::filesystem::path& path, const GltfLoadOptions& options) {
    const std::string file = path.string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw IoError(file + ": no such file");
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) throw IoError(file + ": cannot read its size");
    if (size > kMaxFileBytes) throw FormatError(file + ": larger than 1 GiB");
    if (size < 4) throw FormatError(file + ": too short to be glTF");

    {
        std::string e = path.extension().string();
        std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
        precheckGltfJson(path, file, e == ".glb");
    }

    FsContext ctx{std::filesystem::weakly_canonical(std::filesystem::absolute(path).parent_path(), ec)};
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(&skipImage, nullptr);
    loader.SetFsCallbacks({&fsExists, &fsExpand, &fsRead, &fsWrite, &ctx});
    tinygltf::Model model;
    std::string err, warn;
    bool ok = false;
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    try {
        ok = ext == ".glb" ? loader.LoadBinaryFromFile(&model, &err, &warn, file)
                           : loader.LoadASCIIFromFile(&model, &err, &warn, file);
    } catch (const std::exception& e) {
        throw FormatError(file + ": not valid glTF (" + e.what() + ")");
    }
    if (!ok) {
        while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
        std::replace(err.begin(), err.end(), '\n', ';');
        throw FormatError(file + ": not valid glTF (" + (err.empty() ? std::string("unknown error") : err) + ")");
    }

    const Reader reader(model, file);
    const bool sceneUnitUvs = model.asset.generator.rfind("anicoat", 0) == 0;
    Mesh out;
    out.name = path.stem().string();

    auto addPrimitive = [&](const tinygltf::Primitive& prim, const glm::dmat4& m) {
        if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) return;  // points and lines carry no surface
        const auto pos = prim.attributes.find("POSITION");
        if (pos == prim.attributes.end()) reader.fail("a primitive has no POSITION");
        Mesh p;
        const auto positions = reader.readFloats(pos->second, 3, "POSITION");
        const std::size_t n = positions.size() / 3;
        if (out.positions.size() + n > options.maxVertices)
            reader.fail("more than " + std::to_string(options.maxVertices) + " vertices");
        const glm::dmat3 nm = glm::inverseTranspose(glm::dmat3(m));
        for (std::size_t i = 0; i < n; ++i)
            p.positions.emplace_back(glm::dvec3(m * glm::dvec4(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2], 1.0)));
        if (prim.indices >= 0) {
            p.indices = reader.readIndices(prim.indices, n);
        } else {
            for (std::size_t i = 0; i < n; ++i) p.indices.push_back(static_cast<std::uint32_t>(i));
        }
        p.indices.resize(p.indices.size() / 3 * 3);
        if (out.indices.size() + p.indices.size() > options.maxIndices)
            reader.fail("more than " + std::to_string(options.maxIndices) + " indices");
        if (p.indices.empty()) return;
        auto attr = [&](const char* name, int comps) -> std::vector<float> {
            const auto it = prim.attributes.find(name);
            if (it == prim.attributes.end()) return {};
            auto v = reader.readFloats(it->second, comps, name);
            if (v.size() / comps != n) reader.fail(std::string(name) + " count differs from POSITION");
            return v;
        };
        const auto normals = attr("NORMAL", 3);
        const auto uvs = attr("TEXCOORD_0", 2);
        const auto tangents = attr("TANGENT", 4);
        if (!normals.empty()) {
            for (std::size_t i = 0; i < n; ++i) {
                glm::dvec3 v = nm * glm::dvec3(normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]);
                const double len = glm::length(v);
                p.normals.emplace_back(len > 1e-20 ? v / len : glm::dvec3(0, 1, 0));
            }
        } else {
            generateNormals(p);
        }
        if (!uvs.empty()) {
            for (std::size_t i = 0; i < n; ++i) p.uvs.emplace_back(uvs[2 * i], uvs[2 * i + 1]);
        } else {
            // No uvs: a planar projection on the two widest axes, in scene units.
            const Bounds b = meshBounds(p);
            const glm::dvec3 e = b.extent();
            int drop = 0;
            if (e.y < e[drop]) drop = 1;
            if (e.z < e[drop]) drop = 2;
            const int a0 = drop == 0 ? 1 : 0, a1 = drop == 2 ? 1 : 2;
            for (const auto& q : p.positions) p.uvs.emplace_back(q[a0], q[a1]);
        }
        // Bring this primitive's uvs to scene units so that one scale serves the whole mesh;
        // files written by anicoat (saveGltf) already hold scene units.
        if (!sceneUnitUvs && !uvs.empty()) {
            const float k = static_cast<float>(estimateUvScale(p));
            for (auto& uv : p.uvs) uv *= k;
        }
        if (!tangents.empty()) {
            for (std::size_t i = 0; i < n; ++i) {
                glm::dvec3 t = glm::dmat3(m) * glm::dvec3(tangents[4 * i], tangents[4 * i + 1], tangents[4 * i + 2]);
                const double len = glm::length(t);
                t = len > 1e-20 ? t / len : glm::dvec3(1, 0, 0);
                p.tangents.emplace_back(glm::vec3(t), tangents[4 * i + 3] < 0.0f ? -1.0f : 1.0f);
            }
        } else {
            generateTangents(p);
        }
        const auto offset = static_cast<std::uint32_t>(out.positions.size());
        out.positions.insert(out.positions.end(), p.positions.begin(), p.positions.end());
        out.normals.insert(out.normals.end(), p.normals.begin(), p.normals.end());
        out.uvs.insert(out.uvs.end(), p.uvs.begin(), p.uvs.end());
        out.tangents.insert(out.tangents.end(), p.tangents.begin(), p.tangents.end());
        for (auto i : p.indices) out.indices.push_back(i + offset);
    };

    std::set<int> visiting;
    std::function<void(int, const glm::dmat4&, int)> visit = [&](int index, const glm::dmat4& parent, int depth) {
        if (index < 0 || static_cast<std::size_t>(index) >= model.nodes.size())
            reader.fail("node " + std::to_string(index) + " does not exist");
        if (depth > kMaxNodeDepth) reader.fail("the node hierarchy is deeper than 64");
        if (!visiting.insert(index).second) reader.fail("the node hierarchy has a cycle at node " + std::to_string(index));
        const tinygltf::Node& node = model.nodes[static_cast<std::size_t>(index)];
        const glm::dmat4 m = parent * nodeMatrix(node);
        if (node.mesh >= 0) {
            if (static_cast<std::size_t>(node.mesh) >= model.meshes.size())
                reader.fail("node " + std::to_string(index) + " refers to a missing mesh");
            for (const auto& prim : model.meshes[static_cast<std::size_t>(node.mesh)].primitives) addPrimitive(prim, m);
        }
        for (int child : node.children) visit(child, m, depth + 1);
        visiting.erase(index);
    };

    std::vector<int> roots;
    if (!model.scenes.empty()) {
        const int s = model.defaultScene >= 0 && static_cast<std::size_t>(model.defaultScene) < model.scenes.size()
                          ? model.defaultScene
                          : 0;
        roots = model.scenes[static_cast<std::size_t>(s)].nodes;
    } else {
        std::vector<bool> isChild(model.nodes.size(), false);
        for (const auto& n : model.nodes)
            for (int c : n.children)
                if (c >= 0 && static_cast<std::size_t>(c) < isChild.size()) isChild[static_cast<std::size_t>(c)] = true;
        for (std::size_t i = 0; i < model.nodes.size(); ++i)
            if (!isChild[i]) roots.push_back(static_cast<int>(i));
    }
    for (int r : roots) visit(r, glm::dmat4(1.0), 0);
    if (out.indices.empty()) reader.fail("no triangles in the scene");
    out.uvScale = 1.0;
    out.validate();
    return out;
}

void saveGltf(const Mesh& mesh, const std::filesystem::path& path) {
    mesh.validate();
    const std::size_t n = mesh.vertexCount();
    std::vector<unsigned char> bin;
    auto append = [&](const void* data, std::size_t bytes) {
        const auto* p = static_cast<const unsigned char*>(data);
        bin.insert(bin.end(), p, p + bytes);
        while (bin.size() % 4) bin.push_back(0);
    };
    std::vector<float> uvs(2 * n);
    for (std::size_t i = 0; i < n; ++i) {
        uvs[2 * i] = static_cast<float>(mesh.uvs[i].x * mesh.uvScale);
        uvs[2 * i + 1] = static_cast<float>(mesh.uvs[i].y * mesh.uvScale);
    }
    const Bounds b = meshBounds(mesh);
    std::vector<std::size_t> offsets;
    offsets.push_back(bin.size());
    append(mesh.positions.data(), n * 12);
    offsets.push_back(bin.size());
    append(mesh.normals.data(), n * 12);
    offsets.push_back(bin.size());
    append(uvs.data(), n * 8);
    offsets.push_back(bin.size());
    append(mesh.tangents.data(), n * 16);
    offsets.push_back(bin.size());
    append(mesh.indices.data(), mesh.indices.size() * 4);

    using nlohmann::json;
    const std::string binName = path.stem().string() + ".bin";
    json j;
    j["asset"] = {{"version", "2.0"}, {"generator", "anicoat"}};
    j["scene"] = 0;
    j["scenes"] = json::array({{{"nodes", {0}}}});
    j["nodes"] = json::array({{{"mesh", 0}, {"name", mesh.name}}});
    j["meshes"] = json::array({{{"name", mesh.name},
                                {"primitives",
                                 json::array({{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}, {"TANGENT", 3}}},
                                               {"indices", 4},
                                               {"mode", 4}}})}}});
    j["buffers"] = json::array({{{"uri", binName}, {"byteLength", bin.size()}}});
    const std::size_t sizes[] = {n * 12, n * 12, n * 8, n * 16, mesh.indices.size() * 4};
    json views = json::array();
    for (int i = 0; i < 5; ++i) {
        json v = {{"buffer", 0}, {"byteOffset", offsets[i]}, {"byteLength", sizes[i]}};
        v["target"] = i < 4 ? 34962 : 34963;  // ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER
        views.push_back(v);
    }
    j["bufferViews"] = views;
    j["accessors"] = json::array({
        {{"bufferView", 0}, {"componentType", 5126}, {"count", n}, {"type", "VEC3"},
         {"min", {b.min.x, b.min.y, b.min.z}}, {"max", {b.max.x, b.max.y, b.max.z}}},
        {{"bufferView", 1}, {"componentType", 5126}, {"count", n}, {"type", "VEC3"}},
        {{"bufferView", 2}, {"componentType", 5126}, {"count", n}, {"type", "VEC2"}},
        {{"bufferView", 3}, {"componentType", 5126}, {"count", n}, {"type", "VEC4"}},
        {{"bufferView", 4}, {"componentType", 5125}, {"count", mesh.indices.size()}, {"type", "SCALAR"}},
    });
    auto writeAtomic = [](const std::filesystem::path& p, const void* data, std::size_t bytes) {
        const auto tmp = p.string() + ".tmp";
        {
            std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
            if (!out.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes)))
                throw IoError(p.string() + ": cannot write");
        }
        std::error_code ec;
        std::filesystem::rename(tmp, p, ec);
        if (ec) throw IoError(p.string() + ": cannot rename into place (" + ec.message() + ")");
    };
    writeAtomic(path.parent_path() / binName, bin.data(), bin.size());
    const std::string text = j.dump(1);
    writeAtomic(path, text.data(), text.size());
}

}  // namespace anicoat
