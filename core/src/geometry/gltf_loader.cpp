// glTF 2.0 through tinygltf: the only file that includes it. Every accessor is bounds-checked
// against its buffer view and buffer before it is read, node graphs are walked with a depth
// limit and a visited set (cycles), file system access is confined to the file's folder and
// images are never decoded: a broken or hostile file gives FormatError, never a crash.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <set>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "anicoat/core/util/atomic_file.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/util/json_limits.h"
#include "anicoat/core/geometry/mesh.h"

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
        if (n != components)
            fail(std::string(what) + " has " + std::to_string(n) + " components, expected " +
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
                    case TINYGLTF_COMPONENT_TYPE_BYTE:
                        v = std::max(static_cast<signed char>(*p) / 127.0f, -1.0f);
                        break;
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
            if (v >= vertexCount)
                fail("index " + std::to_string(v) + " is out of range (" + std::to_string(vertexCount) + " vertices)");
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
    if (n.translation.size() == 3)
        m = glm::translate(m, glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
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

// ---- loadGltf's steps, in the order it takes them ----

std::string lowerExtension(const std::filesystem::path& path) {
    std::string e = path.extension().string();
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
    return e;
}

// Size limits and the JSON precheck, before tinygltf sees the file.
void checkGltfFile(const std::filesystem::path& path, const std::string& file) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw IoError(file + ": no such file");
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) throw IoError(file + ": cannot read its size");
    if (size > kMaxFileBytes) throw FormatError(file + ": larger than 1 GiB");
    if (size < 4) throw FormatError(file + ": too short to be glTF");
    precheckGltfJson(path, file, lowerExtension(path) == ".glb");
}

// The file through tinygltf, confined to its folder (FsContext), images skipped.
tinygltf::Model parseGltf(const std::filesystem::path& path, const std::string& file) {
    std::error_code ec;
    FsContext ctx{std::filesystem::weakly_canonical(std::filesystem::absolute(path).parent_path(), ec)};
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(&skipImage, nullptr);
    loader.SetFsCallbacks({&fsExists, &fsExpand, &fsRead, &fsWrite, &ctx});
    tinygltf::Model model;
    std::string err, warn;
    bool ok = false;
    const std::string ext = lowerExtension(path);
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
    return model;
}

bool isPaintName(std::string n) {
    std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return n.rfind("paint", 0) == 0 || n.rfind("coating", 0) == 0 || n.rfind("body", 0) == 0;
}

// Materials: primitives whose material is named like the paint ("paint", "coating", "body",
// case-insensitive) or that have none get the coating; the others a simple material from
// their metallic-roughness factors (appended to out.materials). A file without any
// paint-named material is coating everywhere (it says nothing about which surfaces are paint).
// Returns the mesh material of each file material.
std::vector<int> readMaterials(const tinygltf::Model& model, const Reader& reader, Mesh& out) {
    bool anyPaint = false;
    for (const auto& mat : model.materials) anyPaint = anyPaint || isPaintName(mat.name);
    std::vector<int> materialOf(model.materials.size(), MeshPart::kCoatingMaterial);
    if (!anyPaint) return materialOf;
    for (std::size_t i = 0; i < model.materials.size(); ++i) {
        const auto& mat = model.materials[i];
        if (isPaintName(mat.name)) continue;
        const auto& pbr = mat.pbrMetallicRoughness;
        SimpleMaterial sm;
        sm.name = mat.name;
        if (pbr.baseColorFactor.size() >= 3)
            sm.baseColor = glm::clamp(
                glm::vec3(static_cast<float>(pbr.baseColorFactor[0]), static_cast<float>(pbr.baseColorFactor[1]),
                          static_cast<float>(pbr.baseColorFactor[2])),
                0.0f, 1.0f);
        sm.metallic = std::clamp(static_cast<float>(pbr.metallicFactor), 0.0f, 1.0f);
        sm.roughness = std::clamp(static_cast<float>(pbr.roughnessFactor), 0.0f, 1.0f);
        if (!std::isfinite(sm.metallic) || !std::isfinite(sm.roughness) || !std::isfinite(sm.baseColor.x) ||
            !std::isfinite(sm.baseColor.y) || !std::isfinite(sm.baseColor.z))
            reader.fail("material '" + mat.name + "' has a non-finite factor");
        materialOf[i] = static_cast<int>(out.materials.size());
        out.materials.push_back(sm);
    }
    return materialOf;
}

// Appends the triangle primitives of the scene's nodes to one mesh, each in world space, and
// remembers where each ends and its material (for the parts).
class PrimitiveAppender {
public:
    PrimitiveAppender(const tinygltf::Model& model, const Reader& reader, const GltfLoadOptions& options, Mesh& out)
        : m_reader(reader), m_options(options), m_out(out) {
        m_sceneUnitUvs = model.asset.generator.rfind("anicoat", 0) == 0;
        m_materialOf = readMaterials(model, reader, out);
        // POSITION accessors used by more than one primitive (saveGltf's parts share one).
        for (const auto& mesh : model.meshes)
            for (const auto& prim : mesh.primitives)
                if (const auto it = prim.attributes.find("POSITION"); it != prim.attributes.end())
                    ++m_positionUses[it->second];
    }

    void add(const tinygltf::Primitive& prim, const glm::dmat4& m);
    // Consecutive primitives of one material form one part (none when every part is paint).
    void groupParts() const;

private:
    Mesh readGeometry(const tinygltf::Primitive& prim, int positionAccessor, const glm::dmat4& m) const;
    void readSurfaceFrame(const tinygltf::Primitive& prim, const glm::dmat4& m, Mesh& p) const;
    void append(const Mesh& p, const tinygltf::Primitive& prim);

    const Reader& m_reader;
    const GltfLoadOptions& m_options;
    Mesh& m_out;
    bool m_sceneUnitUvs = false;
    std::vector<int> m_materialOf;
    std::map<int, int> m_positionUses;
    std::vector<int> m_partMaterials;  // per primitive added
    std::vector<std::uint32_t> m_primitiveIndexEnd;
};

// Positions (transformed by m) and triangle indices of one primitive.
Mesh PrimitiveAppender::readGeometry(const tinygltf::Primitive& prim, int positionAccessor, const glm::dmat4& m) const {
    Mesh p;
    const auto positions = m_reader.readFloats(positionAccessor, 3, "POSITION");
    const std::size_t n = positions.size() / 3;
    if (m_out.positions.size() + n > m_options.maxVertices)
        m_reader.fail("more than " + std::to_string(m_options.maxVertices) + " vertices");
    for (std::size_t i = 0; i < n; ++i)
        p.positions.emplace_back(
            glm::dvec3(m * glm::dvec4(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2], 1.0)));
    if (prim.indices >= 0) {
        p.indices = m_reader.readIndices(prim.indices, n);
    } else {
        for (std::size_t i = 0; i < n; ++i) p.indices.push_back(static_cast<std::uint32_t>(i));
    }
    p.indices.resize(p.indices.size() / 3 * 3);
    if (m_out.indices.size() + p.indices.size() > m_options.maxIndices)
        m_reader.fail("more than " + std::to_string(m_options.maxIndices) + " indices");
    return p;
}

// Normals, uvs (in scene units) and tangents: the file's where it has them, else made.
void PrimitiveAppender::readSurfaceFrame(const tinygltf::Primitive& prim, const glm::dmat4& m, Mesh& p) const {
    const std::size_t n = p.positions.size();
    auto attr = [&](const char* name, int comps) -> std::vector<float> {
        const auto it = prim.attributes.find(name);
        if (it == prim.attributes.end()) return {};
        auto v = m_reader.readFloats(it->second, comps, name);
        if (v.size() / comps != n) m_reader.fail(std::string(name) + " count differs from POSITION");
        return v;
    };
    const auto normals = attr("NORMAL", 3);
    const auto uvs = attr("TEXCOORD_0", 2);
    const auto tangents = attr("TANGENT", 4);
    const glm::dmat3 nm = glm::inverseTranspose(glm::dmat3(m));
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
    }
    // Bring this primitive's uvs to scene units so that one scale serves the whole mesh;
    // files written by anicoat (saveGltf) already hold scene units.
    if (!m_sceneUnitUvs && !uvs.empty()) {
        const float k = static_cast<float>(estimateUvScale(p));
        for (auto& uv : p.uvs) uv *= k;
    }
    if (uvs.empty()) {
        // No uvs: per-face box projection in scene units (mesh.h boxProjectUvs); it splits
        // vertices where the projection axis changes and makes its own tangents (a file's
        // tangents belong to uvs it does not have).
        boxProjectUvs(p);
        if (m_out.positions.size() + p.positions.size() > m_options.maxVertices)
            m_reader.fail("more than " + std::to_string(m_options.maxVertices) + " vertices");
    } else if (!tangents.empty()) {
        for (std::size_t i = 0; i < n; ++i) {
            glm::dvec3 t = glm::dmat3(m) * glm::dvec3(tangents[4 * i], tangents[4 * i + 1], tangents[4 * i + 2]);
            const double len = glm::length(t);
            t = len > 1e-20 ? t / len : glm::dvec3(1, 0, 0);
            p.tangents.emplace_back(glm::vec3(t), tangents[4 * i + 3] < 0.0f ? -1.0f : 1.0f);
        }
    } else {
        generateTangents(p);
    }
}

// Only the vertices the indices use, renumbered in first-use order.
void keepUsedVertices(Mesh& p) {
    std::vector<std::uint32_t> remap(p.positions.size(), UINT32_MAX);
    Mesh c;
    for (auto& i : p.indices) {
        if (remap[i] == UINT32_MAX) {
            remap[i] = static_cast<std::uint32_t>(c.positions.size());
            c.positions.push_back(p.positions[i]);
            c.normals.push_back(p.normals[i]);
            c.uvs.push_back(p.uvs[i]);
            c.tangents.push_back(p.tangents[i]);
        }
        i = remap[i];
    }
    p.positions = std::move(c.positions);
    p.normals = std::move(c.normals);
    p.uvs = std::move(c.uvs);
    p.tangents = std::move(c.tangents);
}

void PrimitiveAppender::add(const tinygltf::Primitive& prim, const glm::dmat4& m) {
    if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) return;  // points and lines carry no surface
    const auto pos = prim.attributes.find("POSITION");
    if (pos == prim.attributes.end()) m_reader.fail("a primitive has no POSITION");
    Mesh p = readGeometry(prim, pos->second, m);
    if (p.indices.empty()) return;
    readSurfaceFrame(prim, m, p);
    // Only the vertices this primitive uses where primitives share one vertex accessor
    // (saveGltf's parts do), which would otherwise be appended once per primitive.
    if (m_positionUses[pos->second] > 1) keepUsedVertices(p);
    append(p, prim);
}

void PrimitiveAppender::append(const Mesh& p, const tinygltf::Primitive& prim) {
    const auto offset = static_cast<std::uint32_t>(m_out.positions.size());
    m_out.positions.insert(m_out.positions.end(), p.positions.begin(), p.positions.end());
    m_out.normals.insert(m_out.normals.end(), p.normals.begin(), p.normals.end());
    m_out.uvs.insert(m_out.uvs.end(), p.uvs.begin(), p.uvs.end());
    m_out.tangents.insert(m_out.tangents.end(), p.tangents.begin(), p.tangents.end());
    for (auto i : p.indices) m_out.indices.push_back(i + offset);
    m_partMaterials.push_back(prim.material >= 0 && static_cast<std::size_t>(prim.material) < m_materialOf.size()
                                  ? m_materialOf[static_cast<std::size_t>(prim.material)]
                                  : MeshPart::kCoatingMaterial);
    m_primitiveIndexEnd.push_back(static_cast<std::uint32_t>(m_out.indices.size()));
}

void PrimitiveAppender::groupParts() const {
    if (m_out.materials.empty()) return;
    std::uint32_t begin = 0;
    for (std::size_t k = 0; k < m_partMaterials.size(); ++k) {
        const std::uint32_t end = m_primitiveIndexEnd[k];
        if (end == begin) continue;
        const int mat = m_partMaterials[k];
        if (!m_out.parts.empty() && m_out.parts.back().material == mat) {
            m_out.parts.back().indexCount += end - begin;
        } else {
            m_out.parts.push_back(
                {begin, end - begin, mat,
                 mat == MeshPart::kCoatingMaterial ? "paint" : m_out.materials[static_cast<std::size_t>(mat)].name});
        }
        begin = end;
    }
}

// The default scene's root nodes (scene 0 when the default is missing); without scenes, every
// node that is no other node's child.
std::vector<int> rootNodes(const tinygltf::Model& model) {
    std::vector<int> roots;
    if (!model.scenes.empty()) {
        const int s = model.defaultScene >= 0 && static_cast<std::size_t>(model.defaultScene) < model.scenes.size()
                          ? model.defaultScene
                          : 0;
        return model.scenes[static_cast<std::size_t>(s)].nodes;
    }
    std::vector<bool> isChild(model.nodes.size(), false);
    for (const auto& n : model.nodes)
        for (int c : n.children)
            if (c >= 0 && static_cast<std::size_t>(c) < isChild.size()) isChild[static_cast<std::size_t>(c)] = true;
    for (std::size_t i = 0; i < model.nodes.size(); ++i)
        if (!isChild[i]) roots.push_back(static_cast<int>(i));
    return roots;
}

// Walks the node hierarchy from `index` depth first, adding each node's primitives with its
// world matrix; a missing node or mesh, a cycle or a hierarchy deeper than 64 is an error.
class NodeVisitor {
public:
    NodeVisitor(const tinygltf::Model& model, const Reader& reader, PrimitiveAppender& appender)
        : m_model(model), m_reader(reader), m_appender(appender) {}

    void visit(int index, const glm::dmat4& parent, int depth) {
        if (index < 0 || static_cast<std::size_t>(index) >= m_model.nodes.size())
            m_reader.fail("node " + std::to_string(index) + " does not exist");
        if (depth > kMaxNodeDepth) m_reader.fail("the node hierarchy is deeper than 64");
        if (!m_visiting.insert(index).second)
            m_reader.fail("the node hierarchy has a cycle at node " + std::to_string(index));
        const tinygltf::Node& node = m_model.nodes[static_cast<std::size_t>(index)];
        const glm::dmat4 m = parent * nodeMatrix(node);
        if (node.mesh >= 0) {
            if (static_cast<std::size_t>(node.mesh) >= m_model.meshes.size())
                m_reader.fail("node " + std::to_string(index) + " refers to a missing mesh");
            for (const auto& prim : m_model.meshes[static_cast<std::size_t>(node.mesh)].primitives)
                m_appender.add(prim, m);
        }
        for (int child : node.children) visit(child, m, depth + 1);
        m_visiting.erase(index);
    }

private:
    const tinygltf::Model& m_model;
    const Reader& m_reader;
    PrimitiveAppender& m_appender;
    std::set<int> m_visiting;
};

}  // namespace

Mesh loadGltf(const std::filesystem::path& path, const GltfLoadOptions& options) {
    const std::string file = path.string();
    checkGltfFile(path, file);
    const tinygltf::Model model = parseGltf(path, file);
    const Reader reader(model, file);
    Mesh out;
    out.name = path.stem().string();
    PrimitiveAppender appender(model, reader, options, out);
    NodeVisitor nodes(model, reader, appender);
    for (int r : rootNodes(model)) nodes.visit(r, glm::dmat4(1.0), 0);
    if (out.indices.empty()) reader.fail("no triangles in the scene");
    appender.groupParts();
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
    // One primitive per part, each with its own index accessor over the shared index view;
    // the coating parts refer to a material named "paint" (loadGltf's convention).
    std::vector<MeshPart> parts = mesh.parts;
    if (parts.empty())
        parts.push_back({0, static_cast<std::uint32_t>(mesh.indices.size()), MeshPart::kCoatingMaterial, "paint"});
    json primitives = json::array(), materials = json::array();
    const bool withMaterials = !mesh.parts.empty();
    if (withMaterials) {
        materials.push_back({{"name", "paint"}, {"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.5, 0.5, 1.0}}}}});
        for (const SimpleMaterial& m : mesh.materials)
            materials.push_back({{"name", m.name},
                                 {"pbrMetallicRoughness",
                                  {{"baseColorFactor", {m.baseColor.x, m.baseColor.y, m.baseColor.z, 1.0}},
                                   {"metallicFactor", m.metallic},
                                   {"roughnessFactor", m.roughness}}}});
    }
    for (std::size_t k = 0; k < parts.size(); ++k) {
        json prim = {{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}, {"TANGENT", 3}}},
                     {"indices", 4 + k},
                     {"mode", 4}};
        if (withMaterials) prim["material"] = parts[k].material + 1;
        primitives.push_back(prim);
    }
    j["meshes"] = json::array({{{"name", mesh.name}, {"primitives", primitives}}});
    if (withMaterials) j["materials"] = materials;
    j["buffers"] = json::array({{{"uri", binName}, {"byteLength", bin.size()}}});
    const std::size_t sizes[] = {n * 12, n * 12, n * 8, n * 16, mesh.indices.size() * 4};
    json views = json::array();
    for (int i = 0; i < 5; ++i) {
        json v = {{"buffer", 0}, {"byteOffset", offsets[i]}, {"byteLength", sizes[i]}};
        v["target"] = i < 4 ? 34962 : 34963;  // ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER
        views.push_back(v);
    }
    j["bufferViews"] = views;
    json accessors = json::array({
        {{"bufferView", 0},
         {"componentType", 5126},
         {"count", n},
         {"type", "VEC3"},
         {"min", {b.min.x, b.min.y, b.min.z}},
         {"max", {b.max.x, b.max.y, b.max.z}}},
        {{"bufferView", 1}, {"componentType", 5126}, {"count", n}, {"type", "VEC3"}},
        {{"bufferView", 2}, {"componentType", 5126}, {"count", n}, {"type", "VEC2"}},
        {{"bufferView", 3}, {"componentType", 5126}, {"count", n}, {"type", "VEC4"}},
    });
    for (const MeshPart& part : parts)
        accessors.push_back({{"bufferView", 4},
                             {"byteOffset", std::size_t{part.firstIndex} * 4},
                             {"componentType", 5125},
                             {"count", part.indexCount},
                             {"type", "SCALAR"}});
    j["accessors"] = accessors;
    auto writeAtomic = [](const std::filesystem::path& p, const void* data, std::size_t bytes) {
        writeFileAtomic(p, std::string_view(static_cast<const char*>(data), bytes));
    };
    writeAtomic(path.parent_path() / binName, bin.data(), bin.size());
    const std::string text = j.dump(1);
    writeAtomic(path, text.data(), text.size());
}

}  // namespace anicoat
