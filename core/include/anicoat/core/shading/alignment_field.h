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

struct AlignmentField {
    FieldKind kind = FieldKind::Uniform;
    double rotationDeg = 0.0;  // global rotation about the normal, added to every kind
    // Uniform: the angle. Stripes: the angle of the even stripes from `direction`. Swirl: the
    // spiral angle at the centre (0 radial, 90 concentric).
    double angleDeg = 0.0;
    double angle2Deg = 0.0;                 // Stripes: the angle of the odd stripes
    glm::dvec3 centre{0.0, 0.0, 0.0};       // Radial, Concentric, Swirl, Stripes (phase): scene units
    glm::dvec3 direction{1.0, 0.0, 0.0};    // WorldAxis: the axis; Stripes: the direction they run along
    glm::dvec3 across{0.0, 1.0, 0.0};       // Stripes: the direction in which they alternate
    double periodMm = 10.0;                 // Stripes: width of one stripe
    double transitionMm = 1.0;              // Stripes: width of the smooth turn between two stripes
    double twistDegPerMm = 0.0;             // Swirl: extra turn per millimetre of radius
    std::vector<glm::dvec3> path;           // Swipe: 2..kMaxSwipePoints points, scene units
    double widthMm = 20.0;                  // Swipe: σ of the segment weights (σ² / (σ² + d²))²
    // AngleMap / DirectionMap: the file (as given), and the image it decodes to: two channels,
    // (cos, sin) of the angle from the uv tangent, so that bilinear filtering interpolates
    // directions and angles wrap correctly (the GL renderer uploads this image as it is).
    std::string image;
    std::shared_ptr<const Image> directions;
    glm::dvec2 originMm{0.0, 0.0};          // uv (mm) of the image's first texel corner
    glm::dvec2 sizeMm{100.0, 100.0};        // uv extent (mm) one repetition of the image covers
    double valueDegrees = std::nan("");     // AngleMap: degrees per stored unit (NaN: 360 for PNG, else 1)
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
