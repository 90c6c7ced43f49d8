// Triangle meshes the renderer draws: the UV sphere, the project's car body (models/car.gltf) and
// any glTF file (loaded by gltf_loader.cpp, the only tinygltf user).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace anicoat {

// A surface that is not the coating (tyres, rims, glass, lights, underbody): the glTF 2.0
// metallic-roughness model (glTF 2.0 specification, Appendix B: Lambert diffuse, GGX
// distribution with separable Smith masking, Schlick Fresnel; F0 = 0.04 for dielectrics).
struct SimpleMaterial {
    std::string name;
    glm::vec3 baseColor{0.5f};  // linear Rec.709
    float metallic = 0.0f;
    float roughness = 0.5f;  // perceptual roughness; GGX α = roughness²
};

// A range of triangles with one material: `material` indexes Mesh::materials, or is
// kCoatingMaterial for the effect coating. A mesh without parts is coating everywhere.
struct MeshPart {
    static constexpr int kCoatingMaterial = -1;
    std::uint32_t firstIndex = 0;  // into Mesh::indices, a multiple of 3
    std::uint32_t indexCount = 0;
    int material = kCoatingMaterial;
    std::string name;
};

// An indexed triangle list in scene units. Texture coordinates are in scene units along the
// surface (uvScale converts a file's own uv units), so that tile coordinate = uv · uvScale ·
// metresPerUnit / tileSize (Filip et al. 2021, Sec. 4: tiles of 6.3 mm repeat over the object).
struct Mesh {
    std::string name;
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;  // unit length
    std::vector<glm::vec2> uvs;
    std::vector<glm::vec4> tangents;  // xyz unit tangent along +u, w = ±1 handedness (glTF convention)
    std::vector<std::uint32_t> indices;
    double uvScale = 1.0;  // scene units per uv unit
    std::vector<SimpleMaterial> materials;
    std::vector<MeshPart> parts;  // consecutive, covering `indices`; empty: all coating

    std::size_t vertexCount() const { return positions.size(); }
    std::size_t triangleCount() const { return indices.size() / 3; }

    // Throws FormatError naming the mesh when arrays disagree in length, an index is out of
    // range, or a value is not finite.
    void validate() const;
};

struct Bounds {
    glm::dvec3 min{0.0};
    glm::dvec3 max{0.0};
    glm::dvec3 center() const { return (min + max) * 0.5; }
    glm::dvec3 extent() const { return max - min; }
};

Bounds meshBounds(const Mesh& mesh);

// UV sphere of the given radius at the origin, y up: latitude θ from +y, longitude φ about y.
// uv = (φ·r, θ·r) (arc length), tangent = ∂P/∂φ normalized (the east direction).
Mesh makeUvSphere(double radius = 1.0, int longitudeSegments = 128, int latitudeSegments = 64);

// The project's car (models/car.gltf is this mesh, car_model.cpp): a saloon 4.5 m long along x
// (front at +x), 1.8 m wide along z, 1.42 m high, standing on y = 0 (the ground plane), in
// metres. The body shell is the zero set of a smooth signed distance field (bonnet, cabin,
// boot, wheel arches, a shoulder character line) polygonized by marching tetrahedra on a grid
// of `cellSize`, with normals from the field's gradient; it is closed. Parts: the coating
// (body), glass (the greenhouse above the beltline), head and tail lights, a dark underbody,
// and four wheels (tyre and rim, each closed). Uvs: per-face box projection (boxProjectUvs) in
// metres, tangents from them.
Mesh makeCarBody(double cellSize = 0.035);

// A speed shape: the coating industry's demonstration panel, 0.6 × 0.3 m, curved in two
// directions (radius 0.55 m along x, 1.1 m along z), centred on x, z = 0 with its lowest point
// on y = 0, convex side up (+y). Uv = arc lengths in metres, tangent along x.
Mesh makeSpeedShape(int segmentsX = 96, int segmentsZ = 48);

// Per-face box projection for meshes without usable uvs: each triangle takes the two world axes
// other than the dominant axis of its face normal, in scene units (so every face with non-zero
// area has non-zero uv area; a single planar projection gives zero-area uvs on faces
// perpendicular to it). Vertices shared by faces of different axes are duplicated. Normals are
// kept (generated first if missing); tangents are regenerated from the new uvs.
void boxProjectUvs(Mesh& mesh);

// Per-vertex normals from area-weighted face normals (for files without normals).
void generateNormals(Mesh& mesh);

// Per-vertex tangents from uv gradients (Lengyel 2001, "Computing tangent space basis vectors"),
// orthogonalized against the normal; vertices with degenerate uvs get any unit vector ⟂ normal.
void generateTangents(Mesh& mesh);

// Scene units per uv unit estimated from the ratio of surface area to uv area, so that a file's
// [0, 1] uvs map to physical size. Returns 1 when the uv area is zero.
double estimateUvScale(const Mesh& mesh);

// Options of the glTF loader.
struct GltfLoadOptions {
    std::size_t maxVertices = 20'000'000;  // refuse files that would exhaust memory
    std::size_t maxIndices = 60'000'000;
};

// Loads every triangle primitive of the default scene (or all root nodes), node transforms
// applied, into one mesh. Uvs are brought to scene units by estimateUvScale per primitive, except
// in files written by saveGltf (asset.generator "anicoat"), whose uvs are scene units already. Missing normals or tangents are generated, missing uvs are replaced by
// a planar projection. Throws IoError / FormatError naming the file and what is wrong; never
// crashes on broken or hostile input (bounds are checked before every access).
Mesh loadGltf(const std::filesystem::path& path, const GltfLoadOptions& options = {});

// Writes a mesh as glTF 2.0 (.gltf JSON + .bin next to it) with POSITION, NORMAL, TEXCOORD_0 and
// TANGENT. Atomic (temporary names, then renamed).
void saveGltf(const Mesh& mesh, const std::filesystem::path& path);

}  // namespace anicoat
