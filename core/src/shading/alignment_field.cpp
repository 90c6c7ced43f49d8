#include "anicoat/core/shading/alignment_field.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/enum_names.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/util/scalar.h"

namespace anicoat {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr auto kKinds = enumNames<FieldKind>("alignment field kind", {
                                                                         {FieldKind::Uniform, "uniform"},
                                                                         {FieldKind::WorldAxis, "axis"},
                                                                         {FieldKind::Body, "body"},
                                                                         {FieldKind::Radial, "radial"},
                                                                         {FieldKind::Concentric, "concentric"},
                                                                         {FieldKind::Stripes, "stripes"},
                                                                         {FieldKind::Swirl, "swirl"},
                                                                         {FieldKind::Swipe, "swipe"},
                                                                         {FieldKind::AngleMap, "angle-map"},
                                                                         {FieldKind::DirectionMap, "direction-map"},
                                                                     });
static_assert(kKinds.unique());

bool finite3(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// The smoothed square wave of the stripes: 0 inside even stripes, 1 inside odd ones, a smoothstep
// of half-width h (in periods) across each boundary; f is the position in [0, 2) periods.
double stripeBlend(double f, double h) {
    return smoothstep(1.0 - h, 1.0 + h, f) - smoothstep(2.0 - h, 2.0 + h, f) + 1.0 - smoothstep(-h, h, f);
}

// Squared lengths below which a raw direction counts as undefined (scene units², unit vectors).
constexpr double kPointEps2 = 1e-12;
constexpr double kDirEps2 = 1e-8;

}  // namespace

// The names are string literals, so the views are null-terminated.
const char* fieldKindName(FieldKind kind) { return kKinds.name(kind).data(); }

FieldKind parseFieldKind(const std::string& name) { return kKinds.parse(name); }

void AlignmentField::validate() const {
    auto need = [](bool ok, const std::string& msg) {
        if (!ok) throw ValueError("alignment field: " + msg);
    };
    need(std::isfinite(rotationDeg) && std::isfinite(angleDeg) && std::isfinite(angle2Deg),
         "rotation, angle and angle2 must be finite");
    need(finite3(centre), "centre must be finite");
    need(finite3(direction) && glm::length(direction) > 1e-9, "direction must be a finite non-zero vector");
    need(finite3(across) && glm::length(across) > 1e-9, "across must be a finite non-zero vector");
    need(finite3(bodyAxis) && glm::length(bodyAxis) > 1e-9, "body axis must be a finite non-zero vector");
    need(std::isfinite(periodMm) && periodMm > 0.0, "periodMm must be > 0");
    need(std::isfinite(transitionMm) && transitionMm >= 0.0, "transitionMm must be >= 0");
    need(std::isfinite(twistDegPerMm), "twistDegPerMm must be finite");
    need(std::isfinite(widthMm) && widthMm > 0.0, "widthMm must be > 0");
    if (kind == FieldKind::Swipe) {
        need(path.size() >= 2 && path.size() <= static_cast<std::size_t>(kMaxSwipePoints),
             "path needs 2 to " + std::to_string(kMaxSwipePoints) + " points");
        for (const auto& p : path) need(finite3(p), "path points must be finite");
    }
    if (kind == FieldKind::AngleMap || kind == FieldKind::DirectionMap) {
        need(directions && directions->channels() == 2 && directions->width() > 0 && directions->height() > 0,
             "image: no decoded direction image");
        need(std::isfinite(originMm.x) && std::isfinite(originMm.y), "originMm must be finite");
        need(std::isfinite(sizeMm.x) && std::isfinite(sizeMm.y) && sizeMm.x > 0.0 && sizeMm.y > 0.0,
             "sizeMm must be > 0");
    }
}

glm::dvec3 bodyLengthAxis(const glm::dvec3& e) {
    if (e.y > e.x && e.y >= e.z) return {0.0, 1.0, 0.0};
    if (e.z > e.x && e.z > e.y) return {0.0, 0.0, 1.0};
    return {1.0, 0.0, 0.0};
}

glm::dvec2 sampleDirections(const AlignmentField& field, const glm::dvec2& uvMm) {
    const Image& img = *field.directions;
    const int w = img.width(), h = img.height();
    // GL_LINEAR with GL_REPEAT: texel centres at (i + 0.5) / size.
    const double s = (uvMm.x - field.originMm.x) / field.sizeMm.x, t = (uvMm.y - field.originMm.y) / field.sizeMm.y;
    const double x = s * w - 0.5, y = t * h - 0.5;
    const double x0 = std::floor(x), y0 = std::floor(y);
    const double fx = x - x0, fy = y - y0;
    auto wrap = [](double i, int n) {
        const long long m = static_cast<long long>(i) % n;
        return static_cast<int>(m < 0 ? m + n : m);
    };
    const int xa = wrap(x0, w), xb = wrap(x0 + 1.0, w), ya = wrap(y0, h), yb = wrap(y0 + 1.0, h);
    glm::dvec2 r(0.0);
    for (int c = 0; c < 2; ++c) {
        const double top = img.at(xa, ya, c) * (1.0 - fx) + img.at(xb, ya, c) * fx;
        const double bot = img.at(xa, yb, c) * (1.0 - fx) + img.at(xb, yb, c) * fx;
        r[c] = top * (1.0 - fy) + bot * fy;
    }
    return r;
}

namespace {

// Segment directions weighted by (σ² / (σ² + d²))², d the distance to the segment and σ = widthMm:
// near the path the nearest segment dominates (weights fall as d⁻⁴), corners blend over about
// widthMm, the field is continuous, and the weights stay representable in float (the shader)
// until d reaches about 10⁹ σ. One pass, no exp. Not projected on the tangent plane.
glm::dvec3 swipeSum(const AlignmentField& f, const glm::dvec3& position, double sigma) {
    const double s2 = sigma * sigma;
    glm::dvec3 sum(0.0);
    const std::size_t segs = std::min<std::size_t>(f.path.size(), kMaxSwipePoints) - 1;
    for (std::size_t i = 0; i < segs; ++i) {
        const glm::dvec3 a = f.path[i], d = f.path[i + 1] - a;
        const double len2 = std::max(glm::dot(d, d), 1e-30);
        const double t = std::clamp(glm::dot(position - a, d) / len2, 0.0, 1.0);
        const glm::dvec3 q = a + t * d - position;
        const double w = s2 / (s2 + glm::dot(q, q));
        sum += (w * w / std::sqrt(len2)) * d;
    }
    return sum;
}

}  // namespace

FieldSample evaluateField(const AlignmentField& f, const glm::dvec3& position, const glm::dvec3& normal,
                          const glm::dvec3& uvTangent, const glm::dvec2& uvScene, double metresPerUnit) {
    const glm::dvec3 n = glm::normalize(normal);
    const double mmPerUnit = metresPerUnit * 1e3;
    auto project = [&](const glm::dvec3& v) { return v - n * glm::dot(n, v); };
    auto axisOr = [&](const glm::dvec3& d) {
        const glm::dvec3 p = project(glm::normalize(d));
        return glm::dot(p, p) > kDirEps2 ? p : uvTangent;
    };
    auto fromCentre = [&] {
        const glm::dvec3 r = project(position - f.centre);
        return glm::dot(r, r) > kPointEps2 ? r : uvTangent;
    };
    switch (f.kind) {
        case FieldKind::Uniform: return {uvTangent, degToRad(f.angleDeg)};
        case FieldKind::WorldAxis: return {axisOr(f.direction), 0.0};
        case FieldKind::Body: return {axisOr(f.bodyAxis), 0.0};
        case FieldKind::Radial: return {fromCentre(), 0.0};
        case FieldKind::Concentric: return {fromCentre(), 0.5 * kPi};
        case FieldKind::Swirl: {
            const double rMm = glm::length(position - f.centre) * mmPerUnit;
            return {fromCentre(), degToRad(f.angleDeg) + degToRad(f.twistDegPerMm) * rMm};
        }
        case FieldKind::Stripes: {
            const double s = glm::dot(position - f.centre, glm::normalize(f.across)) * mmPerUnit / f.periodMm;
            const double ph = s - 2.0 * std::floor(0.5 * s);  // [0, 2)
            const double h = std::min(0.5 * f.transitionMm / f.periodMm, 0.5);
            const double w = h > 0.0 ? stripeBlend(ph, h) : (ph >= 1.0 ? 1.0 : 0.0);
            return {axisOr(f.direction), degToRad(f.angleDeg + (f.angle2Deg - f.angleDeg) * w)};
        }
        case FieldKind::Swipe: {
            // A baked swipe (bakeSwipeField): the map's direction where its four texels agree
            // (|bilinear (cos, sin)|² >= kSwipeBakeTrust2), the exact sum elsewhere.
            if (f.directions && f.bakedMetresPerUnit == metresPerUnit) {
                const glm::dvec2 c = sampleDirections(f, uvScene * mmPerUnit);
                if (glm::dot(c, c) >= kSwipeBakeTrust2) return {uvTangent, std::atan2(c.y, c.x)};
            }
            const glm::dvec3 sum = swipeSum(f, position, f.widthMm / mmPerUnit);
            const glm::dvec3 p = project(sum);
            // Undefined only where the weighted directions cancel (relative to their size).
            return {glm::dot(p, p) > 1e-16 * glm::dot(sum, sum) + 1e-30 ? p : uvTangent, 0.0};
        }
        case FieldKind::AngleMap:
        case FieldKind::DirectionMap: {
            const glm::dvec2 c = sampleDirections(f, uvScene * mmPerUnit);
            if (glm::dot(c, c) <= 1e-12) return {uvTangent, 0.0};
            return {uvTangent, std::atan2(c.y, c.x)};
        }
    }
    return {uvTangent, 0.0};
}

ShadingFrame alignmentFrame(const glm::dvec3& position, const glm::dvec3& normal, const glm::dvec3& uvTangent,
                            const glm::dvec2& uvScene, const ShadingSettings& s) {
    if (!s.field) return shadingFrame(normal, uvTangent, s);
    const FieldSample fs = evaluateField(*s.field, position, normal, uvTangent, uvScene, s.metresPerUnit);
    ShadingSettings plain;
    plain.axis = AnisotropyAxis::UvTangent;
    plain.alignmentDeg = s.alignmentDeg + s.field->rotationDeg + radToDeg(fs.angle);
    return shadingFrame(normal, fs.rawTangent, plain);
}

// ---------------------------------------------------------------------------------------------
// Baked swipe

void SwipeBakeOptions::validate() const {
    if (!(std::isfinite(texelsPerWidth) && texelsPerWidth > 0.0))
        throw ValueError("swipe bake: texelsPerWidth must be > 0");
    if (maxSize < 2 || maxSize > 16384) throw ValueError("swipe bake: maxSize must be within 2..16384");
    if (!(std::isfinite(conflictDeg) && conflictDeg > 0.0)) throw ValueError("swipe bake: conflictDeg must be > 0");
}

namespace {

// The coating's triangles (all of them for a mesh without parts).
std::vector<std::uint32_t> coatingTriangles(const Mesh& mesh) {
    std::vector<std::uint32_t> tris;
    if (mesh.parts.empty()) {
        tris = mesh.indices;
    } else {
        for (const MeshPart& part : mesh.parts)
            if (part.material == MeshPart::kCoatingMaterial)
                tris.insert(tris.end(), mesh.indices.begin() + part.firstIndex,
                            mesh.indices.begin() + part.firstIndex + part.indexCount);
    }
    if (tris.empty()) throw ValueError("swipe bake: mesh '" + mesh.name + "' has no coating triangles");
    return tris;
}

struct BakeTexel {
    glm::dvec2 c{0.0};
    double dist = std::numeric_limits<double>::max();
    bool written = false, conflict = false;
};

// Writes the swipe's tangent-space direction into every texel within the bilinear reach of one
// triangle; a texel keeps the direction of the triangle it lies deepest in, and is marked a
// conflict when two triangles disagree by more than the conflict angle (or one has none).
class SwipeRasterizer {
public:
    SwipeRasterizer(const AlignmentField& swipe, const Mesh& mesh, const AlignmentField& out, double uvMm, double texel,
                    int W, int H, double sigma, double conflictDeg)
        : m_swipe(swipe),
          m_mesh(mesh),
          m_originMm(out.originMm),
          m_uvMm(uvMm),
          m_texel(texel),
          m_W(W),
          m_H(H),
          m_sigma(sigma),
          m_cosConflict(std::cos(degToRad(conflictDeg))),
          m_tex(static_cast<std::size_t>(W) * H) {}

    void triangle(std::uint32_t ia, std::uint32_t ib, std::uint32_t ic) {
        const Mesh& mesh = m_mesh;
        const int W = m_W, H = m_H;
        // Texel coordinates of the vertices (texel centres at integer + 0.5).
        const glm::dvec2 A = (glm::dvec2(mesh.uvs[ia]) * m_uvMm - m_originMm) / m_texel,
                         B = (glm::dvec2(mesh.uvs[ib]) * m_uvMm - m_originMm) / m_texel,
                         C = (glm::dvec2(mesh.uvs[ic]) * m_uvMm - m_originMm) / m_texel;
        const double area = (B.x - A.x) * (C.y - A.y) - (B.y - A.y) * (C.x - A.x);
        if (std::fabs(area) < 1e-12) return;
        // Signed distance (texels) of q to each edge, positive inside, and the barycentrics.
        const glm::dvec2 P[3] = {A, B, C};
        double elen[3];
        for (int e = 0; e < 3; ++e) elen[e] = std::max(glm::length(P[(e + 2) % 3] - P[(e + 1) % 3]), 1e-12);
        const int x0 = std::max(0, static_cast<int>(std::floor(std::min({A.x, B.x, C.x}) - kReach - 0.5))),
                  x1 = std::min(W - 1, static_cast<int>(std::ceil(std::max({A.x, B.x, C.x}) + kReach - 0.5))),
                  y0 = std::max(0, static_cast<int>(std::floor(std::min({A.y, B.y, C.y}) - kReach - 0.5))),
                  y1 = std::min(H - 1, static_cast<int>(std::ceil(std::max({A.y, B.y, C.y}) + kReach - 0.5)));
        const glm::dvec3 pa(mesh.positions[ia]), pb(mesh.positions[ib]), pc(mesh.positions[ic]);
        const glm::dvec3 na(mesh.normals[ia]), nb(mesh.normals[ib]), nc(mesh.normals[ic]);
        const glm::dvec3 ta(glm::vec3(mesh.tangents[ia])), tb(glm::vec3(mesh.tangents[ib])),
            tc(glm::vec3(mesh.tangents[ic]));
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                const glm::dvec2 q(x + 0.5, y + 0.5);
                double b[3], outside = 0.0;
                for (int e = 0; e < 3; ++e) {
                    const glm::dvec2 u = P[(e + 1) % 3], v = P[(e + 2) % 3];
                    const double cr = (v.x - u.x) * (q.y - u.y) - (v.y - u.y) * (q.x - u.x);
                    b[e] = cr / area;                                                // barycentric of vertex e
                    outside = std::max(outside, -b[e] * std::fabs(area) / elen[e]);  // texels beyond edge e
                }
                if (outside > kReach) continue;
                // The surface point of this uv as the rasterizer interpolates it (affine in the
                // triangle, extrapolated on its plane just outside it).
                const glm::dvec3 p = b[0] * pa + b[1] * pb + b[2] * pc;
                const glm::dvec3 n = glm::normalize(b[0] * na + b[1] * nb + b[2] * nc);
                const glm::dvec3 tu = b[0] * ta + b[1] * tb + b[2] * tc;
                write(x, y, direction(p, n, tu), outside);
            }
    }

    // The texels as a two-channel image (zero where unwritten or exact) and their counts.
    std::shared_ptr<Image> image(SwipeBakeSummary& sum) const {
        auto img = std::make_shared<Image>(m_W, m_H, 2, 0.0f);
        for (int y = 0; y < m_H; ++y)
            for (int x = 0; x < m_W; ++x) {
                const BakeTexel& k = m_tex[static_cast<std::size_t>(y) * m_W + x];
                if (!k.written) continue;
                ++sum.texelsWritten;
                if (k.conflict || glm::dot(k.c, k.c) == 0.0) {
                    ++sum.texelsExact;
                    continue;
                }
                img->at(x, y, 0) = static_cast<float>(k.c.x);
                img->at(x, y, 1) = static_cast<float>(k.c.y);
            }
        return img;
    }

private:
    static constexpr double kReach = 1.4142135623730951;  // √2 texels: the bilinear footprint of a point

    // The swipe's direction at surface point p in the (tangent, bitangent) frame of normal n and
    // interpolated tangent tu; zero where either is degenerate.
    glm::dvec2 direction(const glm::dvec3& p, const glm::dvec3& n, const glm::dvec3& tu) const {
        // shadingFrame's tangent and bitangent (shading.cpp, common_shading.glsl).
        glm::dvec3 tt = tu - n * glm::dot(n, tu);
        glm::dvec2 c(0.0);
        const glm::dvec3 sum = swipeSum(m_swipe, p, m_sigma), sp = sum - n * glm::dot(n, sum);
        if (glm::dot(tt, tt) > 1e-12 && glm::dot(sp, sp) > 1e-16 * glm::dot(sum, sum) + 1e-30) {
            tt = glm::normalize(tt);
            const glm::dvec3 bt = glm::cross(n, tt);
            c = glm::normalize(glm::dvec2(glm::dot(sp, tt), glm::dot(sp, bt)));
        }
        return c;
    }

    void write(int x, int y, const glm::dvec2& c, double outside) {
        BakeTexel& k = m_tex[static_cast<std::size_t>(y) * m_W + x];
        if (k.written) {
            const bool zero = glm::dot(c, c) == 0.0 || glm::dot(k.c, k.c) == 0.0;
            if (zero || glm::dot(c, k.c) < m_cosConflict) k.conflict = true;
        }
        if (!k.written || outside < k.dist) {
            k.c = c;
            k.dist = outside;
        }
        k.written = true;
    }

    const AlignmentField& m_swipe;
    const Mesh& m_mesh;
    glm::dvec2 m_originMm;
    double m_uvMm, m_texel;
    int m_W, m_H;
    double m_sigma, m_cosConflict;
    std::vector<BakeTexel> m_tex;
};

}  // namespace

AlignmentField bakeSwipeField(const AlignmentField& swipe, const Mesh& mesh, double metresPerUnit,
                              const SwipeBakeOptions& o, SwipeBakeSummary* summary) {
    const auto t0 = std::chrono::steady_clock::now();
    swipe.validate();
    o.validate();
    if (swipe.kind != FieldKind::Swipe) throw ValueError("swipe bake: the field is not a swipe");
    if (!(std::isfinite(metresPerUnit) && metresPerUnit > 0.0))
        throw ValueError("swipe bake: metres per unit must be > 0");
    mesh.validate();
    if (mesh.uvs.size() != mesh.positions.size() || mesh.tangents.size() != mesh.positions.size())
        throw ValueError("swipe bake: mesh '" + mesh.name + "' has no uvs or tangents");
    const double mmPerUnit = metresPerUnit * 1e3, uvMm = mesh.uvScale * mmPerUnit, sigma = swipe.widthMm / mmPerUnit;

    const std::vector<std::uint32_t> tris = coatingTriangles(mesh);
    glm::dvec2 lo(std::numeric_limits<double>::max()), hi(std::numeric_limits<double>::lowest());
    for (const std::uint32_t i : tris) {
        const glm::dvec2 uv = glm::dvec2(mesh.uvs[i]) * uvMm;
        lo = glm::min(lo, uv);
        hi = glm::max(hi, uv);
    }
    // One texel of margin on every side, so that GL_REPEAT never pairs opposite edges of the
    // mesh's uv range; the size cap makes texels larger (less accurate, more exact fallbacks).
    double texel = swipe.widthMm / o.texelsPerWidth;
    const glm::dvec2 ext = glm::max(hi - lo, glm::dvec2(1e-9));
    texel = std::max({texel, ext.x / (o.maxSize - 2), ext.y / (o.maxSize - 2)});
    const int W = static_cast<int>(std::ceil(ext.x / texel)) + 2, H = static_cast<int>(std::ceil(ext.y / texel)) + 2;
    AlignmentField out = swipe;
    out.originMm = lo - glm::dvec2(texel);
    out.sizeMm = glm::dvec2(W * texel, H * texel);
    out.bakedMetresPerUnit = metresPerUnit;

    SwipeRasterizer raster(swipe, mesh, out, uvMm, texel, W, H, sigma, o.conflictDeg);
    for (std::size_t t = 0; t + 2 < tris.size(); t += 3) raster.triangle(tris[t], tris[t + 1], tris[t + 2]);
    SwipeBakeSummary sum;
    out.directions = raster.image(sum);
    sum.width = W;
    sum.height = H;
    sum.texelMm = texel;
    sum.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (summary) *summary = sum;
    return out;
}

// ---------------------------------------------------------------------------------------------
// Images

Image decodeAngleMap(const Image& img, double valueDegrees, const std::string& what) {
    if (img.width() <= 0 || img.height() <= 0) throw FormatError(what + ": image: empty");
    if (img.channels() != 1 && img.channels() != 3 && img.channels() != 4 && img.channels() != 2)
        throw FormatError(what + ": image: an angle map needs one channel (got " + std::to_string(img.channels()) +
                          ")");
    Image out(img.width(), img.height(), 2);
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) {
            const double v = img.at(x, y, 0);
            if (!std::isfinite(v))
                throw FormatError(what + ": image: non-finite value at (" + std::to_string(x) + ", " +
                                  std::to_string(y) + ")");
            const double a = degToRad(v * valueDegrees);
            out.at(x, y, 0) = static_cast<float>(std::cos(a));
            out.at(x, y, 1) = static_cast<float>(std::sin(a));
        }
    return out;
}

Image decodeDirectionMap(const Image& img, bool unsignedEncoding, const std::string& what) {
    if (img.width() <= 0 || img.height() <= 0) throw FormatError(what + ": image: empty");
    if (img.channels() < 2)
        throw FormatError(what + ": image: a direction map needs two channels (got " + std::to_string(img.channels()) +
                          ")");
    Image out(img.width(), img.height(), 2);
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) {
            double dx = img.at(x, y, 0), dy = img.at(x, y, 1);
            if (!std::isfinite(dx) || !std::isfinite(dy))
                throw FormatError(what + ": image: non-finite value at (" + std::to_string(x) + ", " +
                                  std::to_string(y) + ")");
            if (unsignedEncoding) dx = 2.0 * dx - 1.0, dy = 2.0 * dy - 1.0;
            // Unit length per texel, so that the map and the equivalent angle map hold the same
            // (cos, sin); zero stays zero (undefined: the uv tangent).
            const double len = std::hypot(dx, dy);
            out.at(x, y, 0) = static_cast<float>(len > 1e-9 ? dx / len : 0.0);
            out.at(x, y, 1) = static_cast<float>(len > 1e-9 ? dy / len : 0.0);
        }
    return out;
}

// ---------------------------------------------------------------------------------------------
// alignment.json

namespace {

constexpr int kMaxFieldJsonDepth = 16;

bool isPng(const fs::path& p) {
    std::string e = p.extension().string();
    for (auto& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return e == ".png" || e == ".jpg" || e == ".jpeg";
}

struct Reader {
    const json& j;
    std::string what;
    std::set<std::string> used;

    [[noreturn]] void fail(const std::string& key, const std::string& msg) const {
        throw FormatError(what + ": " + key + ": " + msg);
    }
    const json* get(const std::string& key) {
        used.insert(key);
        const auto it = j.find(key);
        return it == j.end() ? nullptr : &*it;
    }
    void number(const std::string& key, double& out) {
        if (const json* v = get(key)) {
            if (!v->is_number()) fail(key, "must be a number");
            out = v->get<double>();
            if (!std::isfinite(out)) fail(key, "must be finite");
        }
    }
    glm::dvec3 vec3(const json& v, const std::string& key) const {
        if (!v.is_array() || v.size() != 3) fail(key, "needs 3 numbers");
        glm::dvec3 r;
        for (int i = 0; i < 3; ++i) {
            if (!v[static_cast<std::size_t>(i)].is_number()) fail(key, "needs 3 numbers");
            r[i] = v[static_cast<std::size_t>(i)].get<double>();
        }
        if (!finite3(r)) fail(key, "must be finite");
        return r;
    }
    void vector3(const std::string& key, glm::dvec3& out) {
        if (const json* v = get(key)) out = vec3(*v, key);
    }
    void vector2(const std::string& key, glm::dvec2& out) {
        if (const json* v = get(key)) {
            if (!v->is_array() || v->size() != 2 || !(*v)[0].is_number() || !(*v)[1].is_number())
                fail(key, "needs 2 numbers");
            out = {(*v)[0].get<double>(), (*v)[1].get<double>()};
            if (!std::isfinite(out.x) || !std::isfinite(out.y)) fail(key, "must be finite");
        }
    }
};

}  // namespace

AlignmentField alignmentFieldFromJsonText(const std::string& text, const fs::path& baseDir, const std::string& what) {
    json j;
    try {
        // Depth limit: the parser callback sees every nesting level before it is built.
        j = json::parse(text, [&](int depth, json::parse_event_t, json&) {
            if (depth > kMaxFieldJsonDepth)
                throw FormatError(what + ": nested deeper than " + std::to_string(kMaxFieldJsonDepth) + " levels");
            return true;
        });
    } catch (const json::exception& e) {
        throw FormatError(what + ": not valid JSON (" + e.what() + ")");
    }
    if (!j.is_object()) throw FormatError(what + ": the top level must be an object");
    Reader r{j, what, {}};
    AlignmentField f;
    if (const json* fmt = r.get("format"); fmt && (!fmt->is_string() || *fmt != "anicoat-alignment-field"))
        r.fail("format", "must be \"anicoat-alignment-field\"");
    if (const json* v = r.get("version"); v && (!v->is_number_integer() || v->get<int>() != 1))
        r.fail("version", "must be 1");
    const json* kind = r.get("kind");
    if (!kind) r.fail("kind", "missing");
    if (!kind->is_string()) r.fail("kind", "must be a string");
    try {
        f.kind = parseFieldKind(kind->get<std::string>());
    } catch (const ValueError& e) {
        r.fail("kind", e.what());
    }
    r.number("rotationDeg", f.rotationDeg);
    r.number("angleDeg", f.angleDeg);
    if (const json* a = r.get("anglesDeg")) {
        if (!a->is_array() || a->size() != 2 || !(*a)[0].is_number() || !(*a)[1].is_number())
            r.fail("anglesDeg", "needs 2 numbers");
        f.angleDeg = (*a)[0].get<double>();
        f.angle2Deg = (*a)[1].get<double>();
    }
    r.vector3("centre", f.centre);
    r.vector3("direction", f.direction);
    r.vector3("across", f.across);
    r.number("periodMm", f.periodMm);
    r.number("transitionMm", f.transitionMm);
    r.number("twistDegPerMm", f.twistDegPerMm);
    r.number("widthMm", f.widthMm);
    if (const json* p = r.get("path")) {
        if (!p->is_array()) r.fail("path", "must be an array of [x, y, z] points");
        for (const json& q : *p) f.path.push_back(r.vec3(q, "path"));
    }
    r.vector2("originMm", f.originMm);
    r.vector2("sizeMm", f.sizeMm);
    r.number("valueDegrees", f.valueDegrees);
    const double valueDegrees = f.valueDegrees;
    if (const json* im = r.get("image")) {
        if (!im->is_string() || im->get<std::string>().empty()) r.fail("image", "must be a file name");
        f.image = im->get<std::string>();
    }
    for (auto it = j.begin(); it != j.end(); ++it)
        if (!r.used.count(it.key())) r.fail(it.key(), "unknown key");
    const bool map = f.kind == FieldKind::AngleMap || f.kind == FieldKind::DirectionMap;
    if (map) {
        if (f.image.empty()) r.fail("image", "missing (the " + std::string(fieldKindName(f.kind)) + " file)");
        const fs::path file = fs::path(f.image).is_absolute() ? fs::path(f.image) : baseDir / f.image;
        Image img;
        try {
            img = readImage(file);
        } catch (const Error& e) {
            r.fail("image", e.what());
        }
        const std::string iw = what + ": image " + file.string();
        try {
            if (f.kind == FieldKind::AngleMap)
                f.directions = std::make_shared<Image>(
                    decodeAngleMap(img, std::isnan(valueDegrees) ? (isPng(file) ? 360.0 : 1.0) : valueDegrees, iw));
            else f.directions = std::make_shared<Image>(decodeDirectionMap(img, isPng(file), iw));
        } catch (const FormatError& e) {
            throw FormatError(e.what());
        }
    }
    if (f.kind == FieldKind::Swipe && (f.path.size() < 2 || f.path.size() > static_cast<std::size_t>(kMaxSwipePoints)))
        r.fail("path", "needs 2 to " + std::to_string(kMaxSwipePoints) + " points");
    try {
        f.validate();
    } catch (const ValueError& e) {
        throw FormatError(what + ": " + e.what());
    }
    return f;
}

AlignmentField loadAlignmentField(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path.string() + ": cannot open the alignment field");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (ss.str().size() > (1u << 20)) throw FormatError(path.string() + ": larger than 1 MiB");
    return alignmentFieldFromJsonText(ss.str(), path.parent_path(), path.string());
}

std::string alignmentFieldToJson(const AlignmentField& f) {
    auto v3 = [](const glm::dvec3& v) { return json::array({v.x, v.y, v.z}); };
    json j = {{"format", "anicoat-alignment-field"},
              {"version", 1},
              {"kind", fieldKindName(f.kind)},
              {"rotationDeg", f.rotationDeg}};
    switch (f.kind) {
        case FieldKind::Uniform: j["angleDeg"] = f.angleDeg; break;
        case FieldKind::WorldAxis: j["direction"] = v3(f.direction); break;
        case FieldKind::Body: break;
        case FieldKind::Radial:
        case FieldKind::Concentric: j["centre"] = v3(f.centre); break;
        case FieldKind::Swirl:
            j["centre"] = v3(f.centre);
            j["angleDeg"] = f.angleDeg;
            j["twistDegPerMm"] = f.twistDegPerMm;
            break;
        case FieldKind::Stripes:
            j["centre"] = v3(f.centre);
            j["direction"] = v3(f.direction);
            j["across"] = v3(f.across);
            j["anglesDeg"] = json::array({f.angleDeg, f.angle2Deg});
            j["periodMm"] = f.periodMm;
            j["transitionMm"] = f.transitionMm;
            break;
        case FieldKind::Swipe: {
            json p = json::array();
            for (const auto& q : f.path) p.push_back(v3(q));
            j["path"] = p;
            j["widthMm"] = f.widthMm;
            break;
        }
        case FieldKind::AngleMap:
        case FieldKind::DirectionMap:
            j["image"] = f.image;
            j["originMm"] = json::array({f.originMm.x, f.originMm.y});
            j["sizeMm"] = json::array({f.sizeMm.x, f.sizeMm.y});
            if (f.kind == FieldKind::AngleMap && std::isfinite(f.valueDegrees)) j["valueDegrees"] = f.valueDegrees;
            break;
    }
    return j.dump(2) + "\n";
}

void saveAlignmentField(const fs::path& path, const AlignmentField& f) {
    f.validate();
    const fs::path tmp = path.string() + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw IoError(path.string() + ": cannot write the alignment field");
        out << alignmentFieldToJson(f);
        if (!out) throw IoError(path.string() + ": write failed");
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) throw IoError(path.string() + ": cannot rename into place (" + ec.message() + ")");
}

}  // namespace anicoat
