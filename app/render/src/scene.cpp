#include "anicoat/app/scene.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"

namespace anicoat {

std::filesystem::path findModel(const std::string& name) {
    std::vector<std::filesystem::path> dirs;
    if (const char* env = std::getenv("ANICOAT_MODEL_DIR"); env && *env) dirs.emplace_back(env);
    std::error_code ec;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) dirs.push_back(exe.parent_path() / "models");
#ifdef ANICOAT_MODEL_SOURCE_DIR
    dirs.emplace_back(ANICOAT_MODEL_SOURCE_DIR);
#endif
    std::string searched;
    for (const auto& d : dirs) {
        if (std::filesystem::is_regular_file(d / name, ec)) return d / name;
        searched += (searched.empty() ? "" : ", ") + d.string();
    }
    throw IoError("model " + name + " not found (searched " + searched + ")");
}

SceneMesh loadSceneMesh(const std::string& spec) {
    SceneMesh s;
    if (spec == "sphere") {
        s.mesh = makeUvSphere(1.0, 192, 96);
        s.kind = MeshKind::Sphere;
    } else if (spec == "car") {
        s.mesh = loadGltf(findModel("car.gltf"));
        s.mesh.name = "car";
        s.kind = MeshKind::Car;
    } else if (spec == "panel") {
        s.mesh = makeSpeedShape();
        s.kind = MeshKind::Panel;
    } else {
        s.mesh = loadGltf(spec);
        s.kind = MeshKind::File;
    }
    return s;
}

namespace {

double boundingRadius(const Mesh& mesh, const glm::dvec3& centre) {
    double r2 = 0.0;
    for (const auto& p : mesh.positions) {
        const glm::dvec3 d = glm::dvec3(p) - centre;
        r2 = std::max(r2, glm::dot(d, d));
    }
    return std::max(std::sqrt(r2), 1e-6);
}

}  // namespace

Camera fitCamera(const Mesh& mesh, const glm::dvec3& direction, double fovYDeg, double aspect) {
    Camera c;
    c.fovYDeg = fovYDeg;
    const Bounds b = meshBounds(mesh);
    c.target = b.center();
    c.up = {0.0, 1.0, 0.0};
    const glm::dvec3 d = glm::normalize(direction);
    glm::dvec3 right = glm::cross(-d, c.up);
    if (glm::length(right) < 1e-9) right = {1.0, 0.0, 0.0};
    right = glm::normalize(right);
    const glm::dvec3 up = glm::cross(right, -d);
    // A vertex at offset o (towards the eye by o·d) fits at distance D when
    // |o·right| ≤ (D − o·d) tan(fovX/2) and |o·up| ≤ (D − o·d) tan(fovY/2); 0.92 leaves a margin.
    const double ty = 0.92 * std::tan(0.5 * degToRad(fovYDeg)), tx = ty * std::max(aspect, 1e-3);
    double dist = 1e-6;
    for (const glm::vec3& p : mesh.positions) {
        const glm::dvec3 o = glm::dvec3(p) - c.target;
        dist = std::max({dist, glm::dot(o, d) + std::fabs(glm::dot(o, right)) / tx,
                         glm::dot(o, d) + std::fabs(glm::dot(o, up)) / ty});
    }
    c.eye = c.target + d * dist;
    return c;
}

ShadingSettings defaultSettings(const SceneMesh& m, double aspect) {
    ShadingSettings s;
    const Bounds b = meshBounds(m.mesh);
    const glm::dvec3 dir = m.kind == MeshKind::Sphere  ? glm::dvec3(0.0, 0.15, 1.0)
                           : m.kind == MeshKind::Panel ? glm::dvec3(0.35, 1.0, 1.2)
                                                       : glm::dvec3(0.9, 0.45, 1.25);
    if (m.kind == MeshKind::Sphere) {
        // The sphere keeps its bounding-sphere framing (a box around it would leave it small).
        s.camera.fovYDeg = 30.0;
        s.camera.target = b.center();
        const double dist = 1.08 * boundingRadius(m.mesh, b.center()) / std::sin(0.5 * degToRad(30.0));
        s.camera.eye = s.camera.target + glm::normalize(dir) * dist;
        s.camera.up = {0.0, 1.0, 0.0};
    } else {
        s.camera = fitCamera(m.mesh, dir, 30.0, aspect);
    }
    const glm::dvec3 fwd = glm::normalize(s.camera.target - s.camera.eye);
    const glm::dvec3 right = glm::normalize(glm::cross(fwd, s.camera.up));
    const glm::dvec3 up = glm::cross(right, fwd);
    const double radius = boundingRadius(m.mesh, b.center());
    s.light.position = s.camera.eye + right * (0.9 * radius) + up * (1.1 * radius);
    const glm::dvec3 toCentre = s.light.position - b.center();
    s.light.intensity = glm::dot(toCentre, toCentre);
    if (m.kind == MeshKind::Sphere) {
        s.axis = AnisotropyAxis::UvTangent;
        s.metresPerUnit = 0.01;
    } else {
        // Across the car's length (x): the length direction projected on the surface, turned by
        // 90° about the normal (Filip & Kolafová 2018: the alignment viewers preferred).
        s.axis = AnisotropyAxis::WorldDirection;
        s.axisDirection = {1.0, 0.0, 0.0};
        s.alignmentDeg = m.kind == MeshKind::Car ? 90.0 : 0.0;
        s.metresPerUnit = 1.0;
    }
    return s;
}

double autoExposureEv(const Image& img) { return autoExposureEv(img, {}); }

double autoExposureEv(const Image& img, const std::vector<unsigned char>& mask) {
    std::vector<float> y;
    y.reserve(img.pixelCount());
    for (int yy = 0; yy < img.height(); ++yy)
        for (int x = 0; x < img.width(); ++x) {
            if (!mask.empty() && !mask[static_cast<std::size_t>(yy) * img.width() + x]) continue;
            const double l = img.channels() >= 3 ? luminance709(img.at(x, yy, 0), img.at(x, yy, 1), img.at(x, yy, 2))
                                                 : img.at(x, yy, 0);
            if (l > 0.0 && std::isfinite(l)) y.push_back(static_cast<float>(l));
        }
    if (y.empty()) return 0.0;
    const std::size_t k = std::min(y.size() - 1, static_cast<std::size_t>(0.995 * y.size()));
    std::nth_element(y.begin(), y.begin() + k, y.end());
    return std::log2(0.8 / y[k]);
}

Image toDisplay(const Image& linear, double ev, ToneCurve curve) {
    Image out = linear;
    const float k = static_cast<float>(std::exp2(ev));
    if (curve == ToneCurve::Clip || linear.channels() < 3) {
        for (float& v : out.values()) {
            float x = std::clamp(v * k, 0.0f, 1.0f);
            if (!std::isfinite(x)) x = 0.0f;
            v = static_cast<float>(srgbEncode(x));
        }
        return out;
    }
    for (int y = 0; y < out.height(); ++y)
        for (int x = 0; x < out.width(); ++x) {
            glm::dvec3 c(out.at(x, y, 0), out.at(x, y, 1), out.at(x, y, 2));
            for (int i = 0; i < 3; ++i)
                if (!std::isfinite(c[i])) c[i] = 0.0;
            const glm::dvec3 d = applyToneCurve(curve, c * static_cast<double>(k));
            for (int i = 0; i < 3; ++i) out.at(x, y, i) = static_cast<float>(srgbEncode(d[i]));
        }
    return out;
}

GroundPlane groundUnder(const Mesh& mesh) {
    const Bounds b = meshBounds(mesh);
    GroundPlane g;
    g.enabled = true;
    g.height = b.min.y;
    g.centre = b.center();
    g.halfExtent = glm::max(0.5 * b.extent(), glm::dvec3(1e-6));
    return g;
}

Image downsampleBox(const Image& im, int k) {
    if (k <= 1) return im;
    if (im.width() % k || im.height() % k) throw ValueError("downsampleBox: the size is not a multiple of the factor");
    Image out(im.width() / k, im.height() / k, im.channels());
    const float inv = 1.0f / static_cast<float>(k * k);
    for (int y = 0; y < out.height(); ++y)
        for (int x = 0; x < out.width(); ++x)
            for (int c = 0; c < im.channels(); ++c) {
                float s = 0.0f;
                for (int yy = 0; yy < k; ++yy)
                    for (int xx = 0; xx < k; ++xx) s += im.at(x * k + xx, y * k + yy, c);
                out.at(x, y, c) = s * inv;
            }
    return out;
}

}  // namespace anicoat
