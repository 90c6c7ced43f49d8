// The project's car (mesh.h makeCarBody): a saloon body shell from a smooth signed distance
// field, polygonized by naive surface nets, plus wheels as closed surfaces of revolution, with
// the non-paint parts (glass, lights, tyres, rims, underbody) as their own simple materials.
// Generated in code (models/car.gltf is written from it) so that the project can redistribute it.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <iterator>
#include <map>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/geometry/mesh.h"
#include "anicoat/core/util/scalar.h"

namespace anicoat {

namespace {

// Dimensions in metres: a mid-size saloon (length 4.5, width 1.8, height 1.42, wheelbase 2.7).
constexpr double kHalfLength = 2.25, kHalfWidth = 0.9, kRoof = 1.42, kBottom = 0.17;
constexpr double kAxleX = 1.36, kWheelRadius = 0.33, kTyreHalfWidth = 0.11, kWheelZ = 0.76;
constexpr double kArchRadius = 0.41, kArchInnerZ = 0.6;

double clamp01(double x) { return std::clamp(x, 0.0, 1.0); }
// Polynomial smooth minimum / maximum (Quilez 2013, "smooth minimum"): rounds the junction of
// two fields over a width k, which gives the body its fillets.
double smin(double a, double b, double k) {
    const double h = clamp01(0.5 + 0.5 * (b - a) / k);
    return b + (a - b) * h - k * h * (1.0 - h);
}
double smax(double a, double b, double k) { return -smin(-a, -b, k); }

// Top of the lower body (bonnet, beltline, boot deck) along the length.
double lowerTop(double x) {
    // Nose 0.72 → bonnet 0.93 at the windscreen base (x 0.85) → belt 0.98 → boot deck 1.0 → tail.
    const double bonnet = 0.72 + 0.21 * smoothstep(2.25, 0.85, x);
    const double belt = 0.05 * smoothstep(0.85, -1.4, x);
    const double tail = -0.06 * smoothstep(-1.9, -2.25, x);
    return bonnet + belt + tail;
}

// The greenhouse (cabin) profile in the side view: windscreen, roof, rear window, as half-planes.
// Windscreen from (0.85, 0.95) to (0.1, 1.40); rear window from (-0.9, 1.40) to (-1.6, 1.0):
// signed distances, positive outside.
double sidePlane(const glm::dvec3& p, glm::dvec2 a, glm::dvec2 b, bool front) {
    const glm::dvec2 d = glm::normalize(b - a);
    glm::dvec2 n{d.y, -d.x};
    if ((front && n.x < 0) || (!front && n.x > 0)) n = -n;
    return glm::dot(glm::dvec2{p.x, p.y} - a, n);
}
double windscreenPlane(const glm::dvec3& p) { return sidePlane(p, {0.85, 0.95}, {0.1, kRoof - 0.02}, true); }
double rearWindowPlane(const glm::dvec3& p) { return sidePlane(p, {-0.9, kRoof - 0.02}, {-1.6, 1.0}, false); }

double cabinField(const glm::dvec3& p) {
    const double wind = windscreenPlane(p), rear = rearWindowPlane(p);
    const double roof = p.y - kRoof;
    // Tumblehome: the cabin narrows from 0.78 at the belt to 0.64 at the roof.
    const double halfW = 0.78 - 0.14 * smoothstep(0.95, kRoof, p.y);
    const double side = std::fabs(p.z) - halfW;
    const double bottom = 0.8 - p.y;
    double d = smax(wind, rear, 0.25);
    d = smax(d, roof, 0.18);
    d = smax(d, side, 0.12);
    return smax(d, bottom, 0.02);
}

double lowerField(const glm::dvec3& p) {
    // Front face leans back above the bumper, the tail a little.
    const double front = p.x - kHalfLength + 0.28 * smoothstep(0.45, 0.85, p.y) + 0.06 * smoothstep(0.35, 0.15, p.y);
    const double back = -p.x - kHalfLength + 0.1 * smoothstep(0.6, 1.0, p.y) + 0.05 * smoothstep(0.35, 0.15, p.y);
    // Sides: a shoulder character line at y 0.84 (the side steps out 18 mm above it and falls
    // back towards the belt), a slight tumblehome, and a sill that tucks in at the bottom.
    const double shoulder = 0.018 * std::max(0.0, 1.0 - std::fabs(p.y - 0.84) / 0.09);
    const double halfW =
        kHalfWidth - 0.05 * smoothstep(0.86, 1.0, p.y) - 0.03 * smoothstep(0.32, 0.18, p.y) + shoulder - 0.018;
    const double side = std::fabs(p.z) - halfW;
    const double top = p.y - lowerTop(p.x);
    const double bottom = kBottom - p.y;
    double d = smax(front, back, 0.05);
    d = smax(d, side, 0.38);  // rounded corners in plan view
    d = smax(d, top, 0.1);
    return smax(d, bottom, 0.06);
}

// Wheel arches: cylinders about the axles, cut from the outer part of the body.
double archField(const glm::dvec3& p) {
    double d = 1e9;
    for (double ax : {kAxleX, -kAxleX}) {
        const double r = std::hypot(p.x - ax, p.y - kWheelRadius) - kArchRadius;
        d = std::min(d, smax(r, kArchInnerZ - std::fabs(p.z), 0.06));
    }
    return d;
}

double bodyField(const glm::dvec3& p) {
    const double body = smin(lowerField(p), cabinField(p), 0.06);
    return smax(body, -archField(p), 0.08);  // a rolled arch lip wider than the cells, so the grid resolves it
}

glm::dvec3 fieldGradient(const glm::dvec3& p) {
    const double h = 1e-4;
    const glm::dvec3 g{bodyField(p + glm::dvec3(h, 0, 0)) - bodyField(p - glm::dvec3(h, 0, 0)),
                       bodyField(p + glm::dvec3(0, h, 0)) - bodyField(p - glm::dvec3(0, h, 0)),
                       bodyField(p + glm::dvec3(0, 0, h)) - bodyField(p - glm::dvec3(0, 0, h))};
    const double len = glm::length(g);
    return len > 1e-12 ? g / len : glm::dvec3(0, 1, 0);
}

enum Material : int { kGlass = 0, kTyre, kRim, kHeadlight, kTaillight, kTrim, kMaterialCount };

// The non-paint parts of the body as regions of the surface: positive inside, zero on the
// boundary, smooth functions of the position and the surface normal there (the field's gradient,
// not a triangle's), so that the boundaries are cut into the mesh along smooth curves
// (cutAlongRegions) instead of following the cells. The first region that contains a point
// names its material; outside all of them it is paint.
struct Region {
    int material;
    double (*inside)(const glm::dvec3& p, const glm::dvec3& n);
};

double min3(double a, double b, double c) { return std::min(a, std::min(b, c)); }

// Window graphics: a soft minimum rounds the corners of the glass over 4 cm, as a real window's.
double softMin(std::initializer_list<double> v) {
    double d = 1e9;
    for (double x : v) d = smin(d, x, 0.04);
    return d;
}

double cabinSurface(const glm::dvec3& p) { return 0.02 - std::fabs(cabinField(p)); }

// Boundaries from positions (the window planes, the bonnet line) rather than from normal
// thresholds: on a gently curved surface a normal threshold moves far with a small change of
// curvature and its boundary wobbles.
const Region kRegions[] = {
    // Underbody and the sills below the bumper line, facing down: dark.
    {kTrim, [](const glm::dvec3& p, const glm::dvec3& n) { return std::min(0.3 - p.y, -0.3 - n.y); }},
    // Wheel wells: the inner surface of the arches.
    {kTrim,
     [](const glm::dvec3& p, const glm::dvec3&) {
         const double a = archField(p);
         return min3(a + 0.02, 0.03 - a, kHalfWidth - 0.04 - std::fabs(p.z));
     }},
    // Side glass: above the belt, from the A pillar (10 cm behind the windscreen plane) to the C
    // pillar, the B pillar excluded, on the cabin's sides.
    {kGlass,
     [](const glm::dvec3& p, const glm::dvec3&) {
         const double pillarB = std::max(p.x + 0.3, -0.42 - p.x);
         return std::min(softMin({p.y - 1.0, kRoof - 0.09 - p.y, -0.1 - windscreenPlane(p), p.x + 1.3, pillarB}),
                         std::min(cabinSurface(p), std::fabs(p.z) - 0.5));
     }},
    // Windscreen and rear window: where the cabin's surface is the window plane (within 2 cm).
    {kGlass,
     [](const glm::dvec3& p, const glm::dvec3&) {
         return std::min(softMin({p.y - 1.0, kRoof - 0.05 - p.y, 0.6 - std::fabs(p.z)}),
                         std::min(cabinSurface(p), windscreenPlane(p) + 0.02));
     }},
    {kGlass,
     [](const glm::dvec3& p, const glm::dvec3&) {
         return std::min(softMin({p.y - 1.0, kRoof - 0.05 - p.y, 0.56 - std::fabs(p.z)}),
                         std::min(cabinSurface(p), rearWindowPlane(p) + 0.02));
     }},
    // Head lamps in the front corners below the bonnet line, the grille between them, tail lamps
    // at the rear below the boot deck.
    {kHeadlight,
     [](const glm::dvec3& p, const glm::dvec3&) {
         return softMin({p.x - 1.85, p.y - 0.6, std::min(0.78, lowerTop(p.x) - 0.03) - p.y, std::fabs(p.z) - 0.42,
                         0.84 - std::fabs(p.z)});
     }},
    {kTrim,
     [](const glm::dvec3& p, const glm::dvec3&) {
         return softMin({p.x - 2.0, p.y - 0.34, 0.56 - p.y, 0.48 - std::fabs(p.z)});
     }},
    {kTaillight,
     [](const glm::dvec3& p, const glm::dvec3&) {
         return softMin({-2.0 - p.x, p.y - 0.78, std::min(0.93, lowerTop(p.x) - 0.03) - p.y, std::fabs(p.z) - 0.4,
                         0.86 - std::fabs(p.z)});
     }},
};

struct Assembly {
    Mesh mesh;
    std::vector<int> triMaterial;

    void append(const Mesh& m, int material) {
        const auto offset = static_cast<std::uint32_t>(mesh.positions.size());
        mesh.positions.insert(mesh.positions.end(), m.positions.begin(), m.positions.end());
        mesh.normals.insert(mesh.normals.end(), m.normals.begin(), m.normals.end());
        for (auto i : m.indices) mesh.indices.push_back(i + offset);
        triMaterial.insert(triMaterial.end(), m.indices.size() / 3, material);
    }
};

// Cuts the body's triangles along the regions' boundaries and labels them (kRegions: the first
// region containing a triangle names it, else paint). Each region's function is evaluated at
// the vertices; an edge whose ends differ in sign gets one new vertex at the linear zero
// crossing (clamped to 5–95 % of the edge, so that no sliver triangle appears where a boundary
// grazes a vertex), pulled onto the surface; every triangle is cut by every region, labelled or
// not, so that both triangles of an edge split it at the same vertex and the shell stays closed.
// The boundaries then follow the regions' smooth curves within a few millimetres, not the cells.
std::vector<int> cutAlongRegions(Mesh& body) {
    std::vector<int> label(body.indices.size() / 3, -1);  // -1: no region yet
    auto onSurface = [](const glm::dvec3& p) {
        glm::dvec3 q = p;
        for (int it = 0; it < 2; ++it) q -= fieldGradient(q) * bodyField(q);
        return q;
    };
    auto addVertex = [&](const glm::dvec3& p) {
        const glm::dvec3 q = onSurface(p);
        body.positions.emplace_back(q);
        body.normals.emplace_back(fieldGradient(q));
        return static_cast<std::uint32_t>(body.positions.size() - 1);
    };
    for (std::size_t r = 0; r < std::size(kRegions); ++r) {
        const Region& region = kRegions[r];
        std::vector<double> f(body.positions.size());
        for (std::size_t v = 0; v < f.size(); ++v) {
            f[v] = region.inside(glm::dvec3(body.positions[v]), glm::dvec3(body.normals[v]));
            if (f[v] == 0.0) f[v] = -1e-12;  // on the boundary counts as outside
        }
        std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> split;
        auto crossing = [&](std::uint32_t a, std::uint32_t b) {
            const auto key = std::minmax(a, b);
            const auto it = split.find(key);
            if (it != split.end()) return it->second;
            // The region's zero on the surface between the two ends, found by bisection of the
            // function at the edge's points pulled onto the surface (with the field's normal
            // there): the function is not linear along the chord (on the sill and the arch lips
            // it is a height or a depth on a surface that turns within a cell), and a linear
            // crossing leaves each boundary vertex off the curve by a different amount, a comb.
            const glm::dvec3 pa(body.positions[key.first]), pb(body.positions[key.second]);
            const bool aIn = f[key.first] > 0.0;
            double t0 = 0.0, t1 = 1.0;
            for (int step = 0; step < 24; ++step) {
                const double tm = 0.5 * (t0 + t1);
                const glm::dvec3 q = onSurface(glm::mix(pa, pb, tm));
                double fm = region.inside(q, fieldGradient(q));
                if (fm == 0.0) fm = -1e-12;
                ((fm > 0.0) == aIn ? t0 : t1) = tm;
            }
            const double t = std::clamp(0.5 * (t0 + t1), 0.05, 0.95);
            const std::uint32_t id = addVertex(glm::mix(pa, pb, t));
            split.emplace(key, id);
            return id;
        };
        std::vector<std::uint32_t> indices;
        std::vector<int> labels;
        indices.reserve(body.indices.size());
        auto emit = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, int l) {
            indices.insert(indices.end(), {a, b, c});
            labels.push_back(l);
        };
        for (std::size_t t = 0; t < body.indices.size(); t += 3) {
            const int l = label[t / 3];
            const std::uint32_t v[3] = {body.indices[t], body.indices[t + 1], body.indices[t + 2]};
            const bool in[3] = {f[v[0]] > 0.0, f[v[1]] > 0.0, f[v[2]] > 0.0};
            const int count = in[0] + in[1] + in[2];
            const int inLabel = l < 0 ? static_cast<int>(r) : l;
            if (count == 0 || count == 3) {
                emit(v[0], v[1], v[2], count == 3 ? inLabel : l);
                continue;
            }
            // Rotate so that vertex 0 is the one alone on its side (the winding is kept).
            int k = 0;
            for (int i = 0; i < 3; ++i)
                if (in[i] == (count == 1)) k = i;
            const std::uint32_t a = v[k], b = v[(k + 1) % 3], c = v[(k + 2) % 3];
            const std::uint32_t ab = crossing(a, b), ca = crossing(c, a);
            const int alone = count == 1 ? inLabel : l, pair = count == 1 ? l : inLabel;
            emit(a, ab, ca, alone);
            // The quad b, c, ca, ab split along its shorter diagonal.
            auto len = [&](std::uint32_t i, std::uint32_t j) {
                return glm::length(body.positions[i] - body.positions[j]);
            };
            if (len(b, ca) <= len(c, ab)) {
                emit(ab, b, ca, pair);
                emit(b, c, ca, pair);
            } else {
                emit(ab, b, c, pair);
                emit(ab, c, ca, pair);
            }
        }
        body.indices = std::move(indices);
        label = std::move(labels);
    }
    std::vector<int> material(label.size());
    for (std::size_t t = 0; t < label.size(); ++t)
        material[t] = label[t] < 0 ? MeshPart::kCoatingMaterial : kRegions[label[t]].material;
    return material;
}

// Naive surface nets (Gibson 1998, "Constrained elastic surface nets"): one vertex in every
// grid cube the surface crosses (the mean of the crossings on its edges, then pulled onto the
// surface by two Newton steps, kept inside the cube), and one quad for every grid edge with a
// sign change, joining the four cubes around it, oriented from inside to outside. About two
// triangles per surface cell (marching tetrahedra give five to ten), closed where the field's
// features are wider than a cell.
//
// The grid is rectilinear with a spacing that varies smoothly along x and z: `fine` about the
// wheel arches' front and rear lips (along x) and the body's sides, where the lips roll in
// (along z), `h` elsewhere. On a uniform grid of 6 × 4.6 cm the rolled lip (a turn of about 90°
// within a few centimetres) fell inside one cell, and the cube vertices along it alternated
// between the side and the arch: a torn, ragged lip. With about 2.3 cm across and 2.7 cm along
// it spans several cells and its edge is a smooth curve; the rest of the grid is coarser along
// the car, which keeps the vertex count.
std::vector<double> gridLine(double lo, double hi, double h, double fine, double (*refine)(double)) {
    std::vector<double> x{lo};
    while (x.back() < hi) x.push_back(x.back() + h + (fine - h) * refine(x.back()));
    return x;
}
double bump(double x, double centre, double halfWidth) {
    return smoothstep(halfWidth + 0.06, halfWidth, std::fabs(x - centre));
}
double refineAlongX(double x) {
    const double a = std::fabs(std::fabs(x) - kAxleX);  // distance from the axle along the car
    return bump(a, kArchRadius + 0.04, 0.06);
}
double refineAcross(double z) { return bump(std::fabs(z), kHalfWidth - 0.06, 0.05); }
double noRefine(double) { return 0.0; }

void polygonizeBody(const glm::dvec3& h, const glm::dvec3& fine, Assembly& out) {
    const glm::dvec3 lo{-kHalfLength - 0.08, kBottom - 0.06, -kHalfWidth - 0.06};
    const glm::dvec3 hi{kHalfLength + 0.08, kRoof + 0.06, kHalfWidth + 0.06};
    const std::vector<double> gx = gridLine(lo.x, hi.x, h.x, fine.x, refineAlongX),
                              gy = gridLine(lo.y, hi.y, h.y, fine.y, noRefine),
                              gz = gridLine(lo.z, hi.z, h.z, fine.z, refineAcross);
    const int nx = static_cast<int>(gx.size()) - 1, ny = static_cast<int>(gy.size()) - 1,
              nz = static_cast<int>(gz.size()) - 1;
    auto vid = [&](int i, int j, int k) { return (static_cast<std::size_t>(k) * (ny + 1) + j) * (nx + 1) + i; };
    auto cid = [&](int i, int j, int k) { return (static_cast<std::size_t>(k) * ny + j) * nx + i; };
    auto at = [&](int i, int j, int k) { return glm::dvec3(gx[i], gy[j], gz[k]); };
    std::vector<float> f(static_cast<std::size_t>(nx + 1) * (ny + 1) * (nz + 1));
    for (int k = 0; k <= nz; ++k)
        for (int j = 0; j <= ny; ++j)
            for (int i = 0; i <= nx; ++i) {
                double v = bodyField(at(i, j, k));
                if (std::fabs(v) < 1e-7) v = 1e-7;  // never exactly on the surface
                f[vid(i, j, k)] = static_cast<float>(v);
            }
    Mesh body;
    std::vector<std::int32_t> cubeVertex(static_cast<std::size_t>(nx) * ny * nz, -1);
    static const int kEdges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                                      {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                float v[8];
                glm::dvec3 p[8];
                bool anyIn = false, anyOut = false;
                for (int c = 0; c < 8; ++c) {
                    const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
                    v[c] = f[vid(i + di, j + dj, k + dk)];
                    p[c] = at(i + di, j + dj, k + dk);
                    (v[c] < 0 ? anyIn : anyOut) = true;
                }
                if (!anyIn || !anyOut) continue;
                glm::dvec3 sum(0.0);
                int n = 0;
                for (const auto& e : kEdges) {
                    if ((v[e[0]] < 0) == (v[e[1]] < 0)) continue;
                    const double t = v[e[0]] / (v[e[0]] - v[e[1]]);
                    sum += p[e[0]] + (p[e[1]] - p[e[0]]) * t;
                    ++n;
                }
                glm::dvec3 q = sum / double(n);
                for (int it = 0; it < 2; ++it) {
                    const glm::dvec3 g = fieldGradient(q);
                    q -= g * bodyField(q);
                    q = glm::clamp(q, p[0] + 0.05 * (p[7] - p[0]), p[7] - 0.05 * (p[7] - p[0]));
                }
                cubeVertex[cid(i, j, k)] = static_cast<std::int32_t>(body.positions.size());
                body.positions.emplace_back(q);
            }
    // Quads across sign-changing edges, for each axis: the four cubes around the edge in
    // counter-clockwise order about the axis (offsets in the two other axes).
    for (int axis = 0; axis < 3; ++axis) {
        const int u = (axis + 1) % 3, w = (axis + 2) % 3;
        const int ext[3] = {nx, ny, nz};
        for (int k = 0; k <= nz; ++k)
            for (int j = 0; j <= ny; ++j)
                for (int i = 0; i <= nx; ++i) {
                    int g[3] = {i, j, k};
                    if (g[axis] >= ext[axis]) continue;
                    if (g[u] < 1 || g[u] >= ext[u] || g[w] < 1 || g[w] >= ext[w]) continue;
                    int g1[3] = {i, j, k};
                    g1[axis] += 1;
                    const float a = f[vid(g[0], g[1], g[2])], b = f[vid(g1[0], g1[1], g1[2])];
                    if ((a < 0) == (b < 0)) continue;
                    static const int kAround[4][2] = {{-1, -1}, {0, -1}, {0, 0}, {-1, 0}};
                    std::uint32_t quad[4];
                    bool ok = true;
                    for (int c = 0; c < 4; ++c) {
                        int q[3] = {i, j, k};
                        q[u] += kAround[c][0];
                        q[w] += kAround[c][1];
                        const std::int32_t id = cubeVertex[cid(q[0], q[1], q[2])];
                        if (id < 0) ok = false;
                        quad[c] = static_cast<std::uint32_t>(id);
                    }
                    if (!ok) continue;
                    // Inside at the lower end: the quad faces +axis as listed; else reversed.
                    if (!(a < 0)) std::swap(quad[1], quad[3]);
                    // Split along the shorter diagonal.
                    const double d02 = glm::length(body.positions[quad[0]] - body.positions[quad[2]]);
                    const double d13 = glm::length(body.positions[quad[1]] - body.positions[quad[3]]);
                    if (d02 <= d13)
                        body.indices.insert(body.indices.end(), {quad[0], quad[1], quad[2], quad[0], quad[2], quad[3]});
                    else
                        body.indices.insert(body.indices.end(), {quad[0], quad[1], quad[3], quad[1], quad[2], quad[3]});
                }
    }
    body.normals.resize(body.positions.size());
    for (std::size_t v = 0; v < body.positions.size(); ++v)
        body.normals[v] = glm::vec3(fieldGradient(body.positions[v]));
    std::vector<int> labels = cutAlongRegions(body);
    const auto offset = static_cast<std::uint32_t>(out.mesh.positions.size());
    out.mesh.positions.insert(out.mesh.positions.end(), body.positions.begin(), body.positions.end());
    out.mesh.normals.insert(out.mesh.normals.end(), body.normals.begin(), body.normals.end());
    for (std::size_t t = 0; t < body.indices.size(); t += 3) {
        out.triMaterial.push_back(labels[t / 3]);
        for (int e = 0; e < 3; ++e) out.mesh.indices.push_back(body.indices[t + e] + offset);
    }
}

// A closed surface of revolution about the z axis through `centre`: the closed profile loop
// (r, z) is swept over `segments` angles; corners of the profile are duplicated so that the
// normals (area-weighted per segment) keep the crease. `zOfAngle` may modulate a profile point's
// z with the angle (the rim's spokes); it returns the offset for point index i at angle φ.
template <class ZMod>
Mesh lathe(const std::vector<glm::dvec2>& loop, int segments, const glm::dvec3& centre, bool mirrorZ, ZMod zMod) {
    Mesh m;
    const int np = static_cast<int>(loop.size());
    // Each profile edge is its own strip (duplicated vertices at the corners).
    for (int e = 0; e < np; ++e) {
        const int e1 = (e + 1) % np;
        const auto base = static_cast<std::uint32_t>(m.positions.size());
        for (int s = 0; s <= segments; ++s) {
            const double phi = 2.0 * kPi * (s % segments) / segments;
            for (int q : {e, e1}) {
                const double r = loop[q].x, z = loop[q].y + zMod(q, phi);
                glm::dvec3 p{r * std::cos(phi), r * std::sin(phi), mirrorZ ? -z : z};
                m.positions.emplace_back(centre + p);
            }
        }
        for (int s = 0; s < segments; ++s) {
            const std::uint32_t a = base + 2 * s, b = a + 1, c = a + 2, d = a + 3;
            // Profile loops run counter-clockwise in (r, z): the outward side is to the right of
            // the edge direction. Wound so that the face normal points outwards; mirrored
            // wheels flip the winding back.
            if (!mirrorZ) m.indices.insert(m.indices.end(), {a, c, b, b, c, d});
            else m.indices.insert(m.indices.end(), {a, b, c, b, d, c});
        }
    }
    generateNormals(m);
    return m;
}

}  // namespace

Mesh makeCarBody(double cellSize) {
    if (!(cellSize >= 0.005 && cellSize <= 0.1)) throw ValueError("car cell size must be in [0.005, 0.1] m");
    Assembly as;
    // Cells longer along the car (2 × cellSize) and across it (1.3 ×) than in height (0.86 ×):
    // the character lines run lengthwise at constant height (shoulder, belt, sill), the bonnet,
    // roof and boot curve gently across, so the long surfaces need fewer triangles than the
    // lines need samples in height. About the arch lips 0.77 × along the car and 0.65 × across
    // (polygonizeBody's refined bands).
    polygonizeBody(glm::dvec3(2.0 * cellSize, 0.86 * cellSize, 1.3 * cellSize),
                   glm::dvec3(0.77 * cellSize, 0.86 * cellSize, 0.65 * cellSize), as);
    // Wheels: a tyre (rounded rectangle profile, r 0.215 to 0.33) and a rim inside it with five
    // spokes standing out of a dished face, each a closed surface of revolution.
    const double R = kWheelRadius, W = kTyreHalfWidth;
    std::vector<glm::dvec2> tyre;  // counter-clockwise in (r, z)
    auto arc = [&](std::vector<glm::dvec2>& loop, glm::dvec2 c, double r, double a0, double a1, int n) {
        for (int i = 0; i <= n; ++i) {
            const double a = a0 + (a1 - a0) * i / n;
            loop.push_back(c + r * glm::dvec2(std::cos(a), std::sin(a)));
        }
    };
    // (r, z): inner bead at r 0.215, sidewalls bulging to the tread at R, rounded shoulders.
    tyre.push_back({0.215, -W + 0.01});
    arc(tyre, {R - 0.045, -W + 0.045}, 0.045, -0.5 * kPi, 0.0, 5);  // lower (z−) shoulder
    arc(tyre, {R - 0.045, W - 0.045}, 0.045, 0.0, 0.5 * kPi, 5);    // upper (z+) shoulder
    tyre.push_back({0.215, W - 0.01});
    // Rim: outer face at z 0.09 (dished to 0.05 between the spokes), barrel r 0.215, hub hole 0.035.
    const std::vector<glm::dvec2> rim{{0.035, -0.07}, {0.212, -0.07}, {0.212, 0.085}, {0.19, 0.095},
                                      {0.12, 0.095},  {0.06, 0.1},    {0.035, 0.1}};
    auto spokes = [](int q, double phi) {
        // Points 4 and 5 (the face between r 0.06 and 0.12) sink between five spokes.
        if (q != 4 && q != 5) return 0.0;
        const double s = std::pow(std::max(0.0, std::cos(2.5 * phi)), 2.0);
        return -0.045 * (1.0 - s) * (q == 4 ? 1.0 : 0.6);
    };
    for (double ax : {kAxleX, -kAxleX})
        for (double side : {1.0, -1.0}) {
            const glm::dvec3 c{ax, R, side * kWheelZ};
            as.append(lathe(tyre, 64, c, side < 0, [](int, double) { return 0.0; }), kTyre);
            as.append(lathe(rim, 60, c, side < 0, spokes), kRim);
        }
    // Triangles grouped by material: coating first, then the materials in order.
    Mesh& m = as.mesh;
    std::vector<std::uint32_t> sorted;
    sorted.reserve(m.indices.size());
    for (int mat = MeshPart::kCoatingMaterial; mat < kMaterialCount; ++mat) {
        const auto first = static_cast<std::uint32_t>(sorted.size());
        for (std::size_t t = 0; t < as.triMaterial.size(); ++t)
            if (as.triMaterial[t] == mat)
                for (int e = 0; e < 3; ++e) sorted.push_back(m.indices[3 * t + e]);
        const auto count = static_cast<std::uint32_t>(sorted.size()) - first;
        static const char* kNames[] = {"paint", "glass", "tyre", "rim", "headlight", "taillight", "trim"};
        if (count) m.parts.push_back({first, count, mat, kNames[mat + 1]});
    }
    m.indices = std::move(sorted);
    m.materials = {
        // Tinted glass: dark transmission, a smooth dielectric surface (F0 0.04).
        {"glass", {0.012f, 0.014f, 0.016f}, 0.0f, 0.04f},
        {"tyre", {0.022f, 0.022f, 0.022f}, 0.0f, 0.75f},
        {"rim", {0.8f, 0.8f, 0.82f}, 1.0f, 0.45f},
        // Lamps: a clear lens over a chrome reflector (a smooth metal), tail lamps red.
        {"headlight", {0.9f, 0.9f, 0.88f}, 1.0f, 0.18f},
        {"taillight", {0.35f, 0.01f, 0.008f}, 0.0f, 0.2f},
        {"trim", {0.03f, 0.03f, 0.032f}, 0.0f, 0.6f},
    };
    m.name = "car";
    // Uvs in metres by per-face box projection (a few millimetre tiles, so seams show only
    // as flakes cut along a line), tangents from them.
    boxProjectUvs(m);
    m.validate();
    return m;
}

}  // namespace anicoat
