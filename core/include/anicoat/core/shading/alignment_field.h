// Flake-alignment fields: the local anisotropy direction as a field over the coated surface
// (Filip et al. 2021, Sec. 8.5 and Fig. 18: "appropriate azimuthal alignment over the coated
// object body"). A field replaces the single global angle / world axis of ShadingSettings; it is
// evaluated per fragment by the GL renderer (shaders/common_alignment.glsl, the same function
// names) and per point by the CPU reference. Schema of alignment.json: docs/alignment-fields.md.
#pragma once

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "anicoat/core/dataset/image.h"
#include "anicoat/core/geometry/mesh.h"
#include "anicoat/core/shading/shading.h"

namespace anicoat {

enum class FieldKind {
    Uniform,       // one angle from the uv tangent (today's --alignment)
    WorldAxis,     // a world direction projected on the surface (today's --axis)
    Body,          // the mesh's length direction (longest bounding-box extent) projected on the surface
    Radial,        // away from a centre point
    Concentric,    // rings around a centre point (radial turned by 90°)
    Stripes,       // parallel stripes whose direction alternates between two angles
    Swirl,         // a spiral around a centre: radial turned by angle + twist · radius
    Swipe,         // following a path of points drawn across the surface
    AngleMap,      // an image in uv space: one channel, an angle from the uv tangent
    DirectionMap,  // an image in uv space: two channels, a direction in the (uv tangent, bitangent) frame
};
const char* fieldKindName(FieldKind kind);
FieldKind parseFieldKind(const std::string& name);  // throws ValueError listing the names

inline constexpr int kMaxSwipePoints = 16;  // the GL uniform array holds this many
// A baked swipe's map is used where the bilinear (cos, sin) has at least this squared length,
// cos²(2°): its four texels agree to within about 4° (a zero texel, where the bake could not
// decide, pulls it below). Elsewhere the exact sum is evaluated. The same constant in the GLSL.
inline constexpr double kSwipeBakeTrust2 = 0.99878202512991221;

struct AlignmentField {
    FieldKind kind = FieldKind::Uniform;
    double rotationDeg = 0.0;  // global rotation about the normal, added to every kind
    // Uniform: the angle. Stripes: the angle of the even stripes from `direction`. Swirl: the
    // spiral angle at the centre (0 radial, 90 concentric).
    double angleDeg = 0.0;
    double angle2Deg = 0.0;               // Stripes: the angle of the odd stripes
    glm::dvec3 centre{0.0, 0.0, 0.0};     // Radial, Concentric, Swirl, Stripes (phase): scene units
    glm::dvec3 direction{1.0, 0.0, 0.0};  // WorldAxis: the axis; Stripes: the direction they run along
    glm::dvec3 across{0.0, 1.0, 0.0};     // Stripes: the direction in which they alternate
    double periodMm = 10.0;               // Stripes: width of one stripe
    double transitionMm = 1.0;            // Stripes: width of the smooth turn between two stripes
    double twistDegPerMm = 0.0;           // Swirl: extra turn per millimetre of radius
    std::vector<glm::dvec3> path;         // Swipe: 2..kMaxSwipePoints points, scene units
    double widthMm = 20.0;                // Swipe: σ of the segment weights (σ² / (σ² + d²))²
    // AngleMap / DirectionMap: the file (as given), and the image it decodes to: two channels,
    // (cos, sin) of the angle from the uv tangent, so that bilinear filtering interpolates
    // directions and angles wrap correctly (the GL renderer uploads this image as it is).
    std::string image;
    std::shared_ptr<const Image> directions;
    glm::dvec2 originMm{0.0, 0.0};       // uv (mm) of the image's first texel corner
    glm::dvec2 sizeMm{100.0, 100.0};     // uv extent (mm) one repetition of the image covers
    double valueDegrees = std::nan("");  // AngleMap: degrees per stored unit (NaN: 360 for PNG, else 1)
    // Swipe baked by bakeSwipeField: `directions` then holds the path's directions in uv space
    // (the mesh's, at this metres-per-unit; NaN: not baked). Never written to alignment.json.
    double bakedMetresPerUnit = std::nan("");
    // Body: set from the mesh by whoever renders (bodyLengthAxis); the default is scene x.
    glm::dvec3 bodyAxis{1.0, 0.0, 0.0};

    void validate() const;  // throws ValueError naming the field
};

// The mesh's length direction: the axis of its longest bounding-box extent (x for ties).
glm::dvec3 bodyLengthAxis(const glm::dvec3& boundsExtent);

// The shading frame at a surface point under a field (position and normal in world space, uv
// in scene units). The effective rotation about n is field.rotationDeg + settings.alignmentDeg,
// so an alignment sweep turns the whole pattern. Without a field (settings.field null) this is
// shadingFrame(normal, uvTangent, settings). Undefined points (the centre of a radial,
// concentric or swirl pattern, a projected axis parallel to n, a zero direction texel, a swipe
// whose weighted direction vanishes) take the uv tangent; see docs/alignment-fields.md.
ShadingFrame alignmentFrame(const glm::dvec3& position, const glm::dvec3& normal, const glm::dvec3& uvTangent,
                            const glm::dvec2& uvScene, const ShadingSettings& settings);

// The raw tangent (not normalized, in the tangent plane or the uv tangent) and the extra rotation
// in radians the field gives at a point; alignmentFrame builds the frame from them. Exposed for
// the tests and for the GL uniforms, which carry the same quantities.
struct FieldSample {
    glm::dvec3 rawTangent;
    double angle = 0.0;  // radians, about n, before field.rotationDeg and settings.alignmentDeg
};
FieldSample evaluateField(const AlignmentField& field, const glm::dvec3& position, const glm::dvec3& normal,
                          const glm::dvec3& uvTangent, const glm::dvec2& uvScene, double metresPerUnit);

// Bilinear lookup of the (cos, sin) image with repeat wrap, exactly as GL_LINEAR + GL_REPEAT
// (texel centres at (i + 0.5) / size); uv in mm.
glm::dvec2 sampleDirections(const AlignmentField& field, const glm::dvec2& uvMm);

// The swipe baked into a direction map in the mesh's uv space, once on the CPU, so that a fragment
// costs one bilinear fetch instead of a loop over the path (docs/alignment-fields.md, "Baked
// swipe"). Texel centres hold the exact field of the surface point there, expressed as (cos, sin)
// of its angle from the uv tangent; each triangle writes the texels within √2 texels of it (the
// bilinear footprint of any of its points), so a fragment only reads values of its own triangle
// or its neighbours. Texels where two triangles disagree by more than conflictDeg (overlapping
// uv charts of different surface parts, a pole of the uv sphere) and undefined points stay zero:
// evaluateField and the shader evaluate the exact sum there (kSwipeBakeTrust2).
struct SwipeBakeOptions {
    double texelsPerWidth = 8.0;  // texel = widthMm / texelsPerWidth (before the size cap)
    int maxSize = 2048;           // texels per side at most (RG32F: 32 MiB)
    double conflictDeg = 0.5;
    void validate() const;
};
struct SwipeBakeSummary {
    int width = 0, height = 0;
    double texelMm = 0.0;           // the texel's side (the larger of u and v)
    std::size_t texelsWritten = 0;  // texels some triangle wrote
    std::size_t texelsExact = 0;    // of those, left zero: conflicting or undefined
    double ms = 0.0;
};
// Needs a swipe (validate()) and a mesh with uvs; the coating parts only (MeshPart). Throws
// ValueError naming the field or the mesh.
AlignmentField bakeSwipeField(const AlignmentField& swipe, const Mesh& mesh, double metresPerUnit,
                              const SwipeBakeOptions& options = {}, SwipeBakeSummary* summary = nullptr);

// alignment.json. Reading: at most 16 levels of nesting, unknown keys refused, images resolved
// relative to the JSON's folder; every failure is a FormatError / IoError naming the file and the
// field ("alignment.json: centre: needs 3 numbers"). Writing is atomic (temporary file, rename).
AlignmentField alignmentFieldFromJsonText(const std::string& text, const std::filesystem::path& baseDir,
                                          const std::string& what);
AlignmentField loadAlignmentField(const std::filesystem::path& path);
std::string alignmentFieldToJson(const AlignmentField& field);
void saveAlignmentField(const std::filesystem::path& path, const AlignmentField& field);

// Decodes an angle or direction map into the (cos, sin) image. Angle maps: channel 0; a stored
// value v means v · valueDegrees degrees. Direction maps: channels 0 and 1 as (x, y); PNG
// values are first mapped from [0, 1] to [−1, 1] (as normal maps). Throws FormatError naming the
// file for a wrong channel count, non-finite values or an empty image.
Image decodeAngleMap(const Image& img, double valueDegrees, const std::string& what);
Image decodeDirectionMap(const Image& img, bool unsignedEncoding, const std::string& what);

}  // namespace anicoat
