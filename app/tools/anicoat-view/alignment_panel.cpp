#include "alignment_panel.h"

#include <cmath>
#include <limits>
#include <memory>

#include <glm/geometric.hpp>
#include <imgui.h>
#include <imgui_stdlib.h>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "anicoat/view/hover_probe.h"
#include "anicoat/core/dataset/image_io.h"

namespace anicoat {

std::optional<glm::dvec3> pickSurface(const Mesh& mesh, const Camera& c, int width, int height, double px, double py) {
    if (width <= 0 || height <= 0) return std::nullopt;
    const Ray ray = viewRay(c, width, height, px, py);
    const std::optional<MeshHit> hit = nearestHit(mesh, ray);
    if (!hit) return std::nullopt;
    return ray.origin + hit->t * ray.direction;
}

void AlignmentPanel::apply(ShadingSettings& settings) {
    if (!m_enabled) {
        settings.field.reset();
        return;
    }
    try {
        m_field.validate();
        settings.field = std::make_shared<AlignmentField>(m_field);
    } catch (const Error& e) {
        m_message = e.what();
    }
}

void AlignmentPanel::setPattern(const std::string& kind, ShadingSettings& settings) {
    if (kind == "off") {
        m_enabled = false;
    } else {
        m_field.kind = parseFieldKind(kind);
        m_enabled = true;
    }
    apply(settings);
}

void AlignmentPanel::setParam(const std::string& name, double value, ShadingSettings& settings) {
    const std::pair<const char*, double*> params[] = {
        {"rotationDeg", &m_field.rotationDeg},   {"angleDeg", &m_field.angleDeg},
        {"angle2Deg", &m_field.angle2Deg},       {"periodMm", &m_field.periodMm},
        {"transitionMm", &m_field.transitionMm}, {"twistDegPerMm", &m_field.twistDegPerMm},
        {"widthMm", &m_field.widthMm},
    };
    for (const auto& [n, v] : params)
        if (name == n) {
            const double old = *v;
            *v = value;
            try {
                m_field.validate();
            } catch (const Error&) {
                *v = old;
                throw;
            }
            if (m_enabled) apply(settings);
            return;
        }
    throw ValueError(
        "field-set: '" + name +
        "' is not one of rotationDeg, angleDeg, angle2Deg, periodMm, transitionMm, twistDegPerMm, widthMm");
}

bool AlignmentPanel::draw(ShadingSettings& settings, const Mesh& mesh, const Camera& camera, float viewX, float viewY,
                          int viewW, int viewH) {
    bool changed = false;
    // A mesh change resets the settings (defaultSettings): put the field back.
    if (m_enabled && !settings.field) {
        apply(settings);
        changed = true;
    }
    if (!ImGui::CollapsingHeader("Alignment field", ImGuiTreeNodeFlags_DefaultOpen)) return changed;
    if (ImGui::Checkbox("use a field", &m_enabled)) changed = true;
    if (drawPattern()) changed = true;
    const FieldKind k = m_field.kind;
    const bool hasCentre =
        k == FieldKind::Radial || k == FieldKind::Concentric || k == FieldKind::Swirl || k == FieldKind::Stripes;
    if (drawParameters(k, hasCentre)) changed = true;
    if (pickOnObject(mesh, camera, viewX, viewY, viewW, viewH, hasCentre)) changed = true;
    if (drawFileButtons()) changed = true;
    if (!m_message.empty()) ImGui::TextWrapped("%s", m_message.c_str());
    // A swipe needs two points before it is a field.
    if (changed && !(k == FieldKind::Swipe && m_field.path.size() < 2) &&
        !((k == FieldKind::AngleMap || k == FieldKind::DirectionMap) && !m_field.directions))
        apply(settings);
    else if (changed && !m_enabled) apply(settings);
    return changed;
}

bool AlignmentPanel::drawPattern() {
    bool changed = false;
    if (ImGui::BeginCombo("pattern", fieldKindName(m_field.kind))) {
        for (int k = 0; k <= static_cast<int>(FieldKind::DirectionMap); ++k) {
            const FieldKind kind = static_cast<FieldKind>(k);
            if (ImGui::Selectable(fieldKindName(kind), kind == m_field.kind)) {
                m_field.kind = kind;
                if (kind == FieldKind::Swipe && m_field.path.size() < 2) m_field.path.clear();
                changed = true;
            }
        }
        ImGui::EndCombo();
    }
    return changed;
}

// The rotation and the pattern's own parameters: angles, period, twist, width, direction,
// centre, the swipe's path and a map's image.
bool AlignmentPanel::drawParameters(FieldKind k, bool hasCentre) {
    bool changed = false;
    auto slider = [&](const char* label, double& v, double lo, double hi, bool log = false) {
        if (ImGui::SliderScalar(label, ImGuiDataType_Double, &v, &lo, &hi, "%.2f",
                                log ? ImGuiSliderFlags_Logarithmic : ImGuiSliderFlags_None))
            changed = true;
    };
    slider("rotation deg", m_field.rotationDeg, -180.0, 180.0);
    if (k == FieldKind::Uniform || k == FieldKind::Swirl || k == FieldKind::Stripes)
        slider(k == FieldKind::Stripes ? "even stripes deg" : "angle deg", m_field.angleDeg, -180.0, 180.0);
    if (k == FieldKind::Stripes) {
        slider("odd stripes deg", m_field.angle2Deg, -180.0, 180.0);
        slider("period mm", m_field.periodMm, 0.5, 2000.0, true);
        slider("transition mm", m_field.transitionMm, 0.0, 500.0);
    }
    if (k == FieldKind::Swirl) slider("twist deg/mm", m_field.twistDegPerMm, -20.0, 20.0);
    if (k == FieldKind::Swipe) slider("width mm", m_field.widthMm, 0.1, 2000.0, true);
    if (k == FieldKind::WorldAxis || k == FieldKind::Stripes) {
        double d[3] = {m_field.direction.x, m_field.direction.y, m_field.direction.z};
        if (ImGui::InputScalarN("direction", ImGuiDataType_Double, d, 3, nullptr, nullptr, "%.2f") &&
            glm::length(glm::dvec3(d[0], d[1], d[2])) > 1e-9) {
            m_field.direction = {d[0], d[1], d[2]};
            changed = true;
        }
    }
    if (hasCentre) {
        double c[3] = {m_field.centre.x, m_field.centre.y, m_field.centre.z};
        if (ImGui::InputScalarN("centre", ImGuiDataType_Double, c, 3, nullptr, nullptr, "%.3f")) {
            m_field.centre = {c[0], c[1], c[2]};
            changed = true;
        }
        ImGui::TextDisabled("ctrl+drag on the object: move the centre");
    }
    if (k == FieldKind::Swipe) {
        ImGui::Text("path: %zu points", m_field.path.size());
        ImGui::SameLine();
        if (ImGui::Button("clear path")) {
            m_field.path.clear();
            changed = true;
        }
        ImGui::TextDisabled("ctrl+click on the object: add a point (2 to 16)");
    }
    if ((k == FieldKind::AngleMap || k == FieldKind::DirectionMap) && drawMapImage(k)) changed = true;
    return changed;
}

// An angle or direction map: its image file and where it lies on the uv plane.
bool AlignmentPanel::drawMapImage(FieldKind k) {
    bool changed = false;
    ImGui::InputText("image", &m_image);
    ImGui::SameLine();
    if (ImGui::Button("Load image")) {
        try {
            const Image img = readImage(m_image);
            m_field.directions =
                std::make_shared<Image>(k == FieldKind::AngleMap ? decodeAngleMap(img, 360.0, m_image)
                                                                 : decodeDirectionMap(img, true, m_image));
            m_field.image = m_image;
            changed = true;
            m_message.clear();
        } catch (const Error& e) {
            m_message = e.what();
        }
    }
    double o[2] = {m_field.originMm.x, m_field.originMm.y}, sz[2] = {m_field.sizeMm.x, m_field.sizeMm.y};
    if (ImGui::InputScalarN("origin mm", ImGuiDataType_Double, o, 2, nullptr, nullptr, "%.1f")) {
        m_field.originMm = {o[0], o[1]};
        changed = true;
    }
    if (ImGui::InputScalarN("size mm", ImGuiDataType_Double, sz, 2, nullptr, nullptr, "%.1f") && sz[0] > 0 &&
        sz[1] > 0) {
        m_field.sizeMm = {sz[0], sz[1]};
        changed = true;
    }
    return changed;
}

// Picking on the object with ctrl held, outside the panel: drag the centre, click a swipe's points.
bool AlignmentPanel::pickOnObject(const Mesh& mesh, const Camera& camera, float viewX, float viewY, int viewW,
                                  int viewH, bool hasCentre) {
    const FieldKind k = m_field.kind;
    bool changed = false;
    const ImGuiIO& io = ImGui::GetIO();
    if (io.KeyCtrl && !io.WantCaptureMouse && (hasCentre || k == FieldKind::Swipe)) {
        const bool press = ImGui::IsMouseClicked(ImGuiMouseButton_Left);
        if (press) m_dragging = true;
        if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) m_dragging = false;
        if ((hasCentre && m_dragging) || (k == FieldKind::Swipe && press)) {
            if (const auto p = pickSurface(mesh, camera, viewW, viewH, io.MousePos.x - viewX, io.MousePos.y - viewY)) {
                if (hasCentre) m_field.centre = *p;
                else if (m_field.path.size() < static_cast<std::size_t>(kMaxSwipePoints)) m_field.path.push_back(*p);
                changed = true;
            }
        }
    } else {
        m_dragging = false;
    }
    return changed;
}

// The alignment.json file name with Save and Open.
bool AlignmentPanel::drawFileButtons() {
    bool changed = false;
    ImGui::InputText("file", &m_file);
    if (ImGui::Button("Save")) {
        try {
            saveAlignmentField(m_file, m_field);
            m_message = "saved " + m_file;
        } catch (const Error& e) {
            m_message = e.what();
        }
    }
    ImGui::SameLine();
    if (ImGui::Button("Open")) {
        try {
            m_field = loadAlignmentField(m_file);
            m_image = m_field.image;
            m_enabled = true;
            changed = true;
            m_message = "opened " + m_file;
        } catch (const Error& e) {
            m_message = e.what();
        }
    }
    return changed;
}

}  // namespace anicoat
