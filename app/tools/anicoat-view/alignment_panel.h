// The viewer's alignment-field panel: pick a pattern, ctrl+drag its centre on the object (or
// ctrl+click the points of a swipe), tune its parameters, save and load alignment.json
// (docs/alignment-fields.md). Drawn from the main panel with one call.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <glm/vec3.hpp>

#include "anicoat/core/shading/alignment_field.h"
#include "anicoat/core/geometry/mesh.h"
#include "anicoat/core/shading/shading.h"

namespace anicoat {

// The nearest surface point of `mesh` under pixel (px, py) of a width × height view seen by
// `camera` (pixel centres at +0.5, rows top to bottom, as the renderer's projection); nothing
// when the ray misses. Möller–Trumbore over every triangle, so a click on a large mesh costs a
// few milliseconds.
std::optional<glm::dvec3> pickSurface(const Mesh& mesh, const Camera& camera, int width, int height, double px,
                                      double py);

class AlignmentPanel {
public:
    // The ImGui section (call between ImGui::Begin and End); `viewW` × `viewH` is the view the
    // mouse is over, `camera` the one it was rendered with. Puts the field into `settings` (or
    // removes it) and returns true when the image must be redrawn.
    // (viewX, viewY, viewW, viewH): the 3D view's rectangle in window pixels, where picking happens.
    bool draw(ShadingSettings& settings, const Mesh& mesh, const Camera& camera, float viewX, float viewY, int viewW,
              int viewH);

    // The panel's controls for scripts (view_script.h field, field-set, field-save): the pattern
    // ("off" unticks "use a field"), a parameter by its alignment.json name (rotationDeg,
    // angleDeg, angle2Deg, periodMm, transitionMm, twistDegPerMm, widthMm), and Save. ValueError
    // for an unknown kind or name; the field goes into `settings` as the panel's own edits do.
    void setPattern(const std::string& kind, ShadingSettings& settings);
    void setParam(const std::string& name, double value, ShadingSettings& settings);
    void save(const std::filesystem::path& path) const { saveAlignmentField(path, m_field); }

    const AlignmentField& field() const { return m_field; }
    bool enabled() const { return m_enabled; }

private:
    void apply(ShadingSettings& settings);
    // draw's steps; each returns true when it changed the field.
    bool drawPattern();
    bool drawParameters(FieldKind k, bool hasCentre);
    bool drawMapImage(FieldKind k);
    bool pickOnObject(const Mesh& mesh, const Camera& camera, float viewX, float viewY, int viewW, int viewH,
                      bool hasCentre);
    bool drawFileButtons();
    AlignmentField m_field;
    bool m_enabled = false;
    bool m_dragging = false;
    std::string m_file = "alignment.json";
    std::string m_image;
    std::string m_message;
};

}  // namespace anicoat
