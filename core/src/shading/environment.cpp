#include "anicoat/core/shading/environment.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <queue>

#include <glm/geometric.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/util/scalar.h"

namespace anicoat {

namespace fs = std::filesystem;

glm::dvec2 envDirectionToUv(const glm::dvec3& d) {
    double u = std::atan2(d.x, -d.z) / (2.0 * kPi);
    if (u < 0.0) u += 1.0;
    if (u >= 1.0) u = 0.0;
    const double v = std::acos(std::clamp(d.y, -1.0, 1.0)) / kPi;
    return {u, v};
}

glm::dvec3 envUvToDirection(const glm::dvec2& uv) {
    const double phi = 2.0 * kPi * uv.x, theta = kPi * uv.y;
    return {std::sin(theta) * std::sin(phi), std::cos(theta), -std::sin(theta) * std::cos(phi)};
}

// R_y(a) (x, y, z) = (cos a x + sin a z, y, −sin a x + cos a z): +z turns towards +x.
glm::dvec3 envToWorld(const glm::dvec3& l, double a) {
    const double c = std::cos(a), s = std::sin(a);
    return {c * l.x + s * l.z, l.y, -s * l.x + c * l.z};
}

glm::dvec3 envToLocal(const glm::dvec3& w, double a) { return envToWorld(w, -a); }

glm::dvec3 EnvironmentMap::texel(int level, int x, int y) const {
    const Image& im = levels[static_cast<std::size_t>(level)];
    const int w = im.width(), h = im.height();
    x = ((x % w) + w) % w;        // GL_REPEAT along u
    y = std::clamp(y, 0, h - 1);  // GL_CLAMP_TO_EDGE along v
    return {im.at(x, y, 0), im.at(x, y, 1), im.at(x, y, 2)};
}

glm::dvec3 EnvironmentMap::radiance(const glm::dvec3& local, double level) const {
    const glm::dvec2 uv = envDirectionToUv(local);
    auto bilinear = [&](int l) {
        const Image& im = levels[static_cast<std::size_t>(l)];
        const double x = uv.x * im.width() - 0.5, y = uv.y * im.height() - 0.5;
        const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
        const double fx = x - x0, fy = y - y0;
        return (texel(l, x0, y0) * (1 - fx) + texel(l, x0 + 1, y0) * fx) * (1 - fy) +
               (texel(l, x0, y0 + 1) * (1 - fx) + texel(l, x0 + 1, y0 + 1) * fx) * fy;
    };
    const double l = std::clamp(level, 0.0, static_cast<double>(levelCount() - 1));
    const int l0 = static_cast<int>(std::floor(l));
    const double f = l - l0;
    glm::dvec3 c = bilinear(l0);
    if (f > 0.0 && l0 + 1 < levelCount()) c = c * (1.0 - f) + bilinear(l0 + 1) * f;
    return c;
}

namespace {

// Area average onto OpenGL's next level size ⌊size / 2⌋ (the 2 × 2 box where sizes halve
// exactly; fractional texel coverage for odd sizes).
Image downsample(const Image& src) {
    const int sw = src.width(), sh = src.height();
    const int w = std::max(1, sw / 2), h = std::max(1, sh / 2);
    Image out(w, h, 3);
    const double fx = static_cast<double>(sw) / w, fy = static_cast<double>(sh) / h;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double ax = x * fx, bx = (x + 1) * fx, ay = y * fy, by = (y + 1) * fy;
            double sum[3] = {0, 0, 0}, wsum = 0.0;
            for (int yy = static_cast<int>(ay); yy < std::min(sh, static_cast<int>(std::ceil(by))); ++yy) {
                const double wy = std::min<double>(by, yy + 1) - std::max<double>(ay, yy);
                for (int xx = static_cast<int>(ax); xx < std::min(sw, static_cast<int>(std::ceil(bx))); ++xx) {
                    const double wgt = wy * (std::min<double>(bx, xx + 1) - std::max<double>(ax, xx));
                    if (wgt <= 0.0) continue;
                    for (int c = 0; c < 3; ++c) sum[c] += wgt * src.at(xx, yy, c);
                    wsum += wgt;
                }
            }
            for (int c = 0; c < 3; ++c) out.at(x, y, c) = static_cast<float>(sum[c] / wsum);
        }
    return out;
}

// A rectangular softbox seen from the origin: centre direction, its width and height axes and
// half-sizes in the tangent plane at unit distance (tan of the half angles).
struct Softbox {
    glm::dvec3 centre, across, up;
    double halfWidth, halfHeight;
    glm::dvec3 radiance;
};

double softboxMask(const Softbox& b, const glm::dvec3& d) {
    const double c = glm::dot(d, b.centre);
    if (c <= 0.05) return 0.0;
    const glm::dvec3 p = d / c - b.centre;
    const double x = std::fabs(glm::dot(p, b.across)), y = std::fabs(glm::dot(p, b.up));
    // Soft edges, as a diffuser's falloff.
    return (1.0 - smoothstep(b.halfWidth - 0.04, b.halfWidth + 0.02, x)) *
           (1.0 - smoothstep(b.halfHeight - 0.04, b.halfHeight + 0.02, y));
}

Softbox makeSoftbox(glm::dvec3 centre, double halfWidth, double halfHeight, glm::dvec3 radiance) {
    centre = glm::normalize(centre);
    const glm::dvec3 ref = std::fabs(centre.y) > 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(0, 1, 0);
    const glm::dvec3 across = glm::normalize(glm::cross(ref, centre));
    return {centre, across, glm::cross(centre, across), halfWidth, halfHeight, radiance};
}

const char* const kBlenderNames[] = {"city", "courtyard", "forest", "interior", "night", "sunrise", "sunset"};

}  // namespace

std::shared_ptr<const EnvironmentMap> makeEnvironment(const Image& radiance, const std::string& source) {
    const int w = radiance.width(), h = radiance.height();
    if (w != 2 * h)
        throw FormatError(source + ": environment map is " + std::to_string(w) + "x" + std::to_string(h) +
                          ", an equirectangular map must be 2:1 (width = 2 x height)");
    if (h < 4) throw FormatError(source + ": environment map is smaller than 8x4 texels");
    if (radiance.channels() < 1) throw FormatError(source + ": environment map has no channels");
    auto env = std::make_shared<EnvironmentMap>();
    env->name = source;
    const int ch = radiance.channels();
    double mean = 0.0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) {
                const float v = radiance.at(x, y, ch >= 3 ? c : 0);
                if (std::isnan(v) || std::isinf(v))
                    throw FormatError(source + ": environment texel (" + std::to_string(x) + ", " + std::to_string(y) +
                                      ") is " + (std::isnan(v) ? "NaN" : "infinite") + "; radiance must be finite");
                mean += v;
            }
    mean /= 3.0 * w * h;
    // Lossy EXR compression (DWA, as in Debian's blender-data HDRIs) leaves small negative
    // values around dark texels (down to −0.004 on maps of mean 0.1–1): up to 5 % of the map's
    // mean they are noise and read as 0; anything more negative is an error.
    const double tolerated = -0.05 * std::max(mean, 0.0);
    Image base(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) {
                const float v = radiance.at(x, y, ch >= 3 ? c : 0);
                if (v < tolerated)
                    throw FormatError(source + ": environment texel (" + std::to_string(x) + ", " + std::to_string(y) +
                                      ") is negative (" + std::to_string(v) + "); radiance must be >= 0");
                base.at(x, y, c) = std::max(v, 0.0f);
            }
    env->levels.push_back(std::move(base));
    while (env->levels.back().height() > 1) env->levels.push_back(downsample(env->levels.back()));
    return env;
}

std::shared_ptr<const EnvironmentMap> studioEnvironment() {
    static const std::shared_ptr<const EnvironmentMap> cached = [] {
        const int w = 1024, h = 512;
        // The camera of defaultSettings looks from +z: the key strip stands front left, the fill
        // front right, the large overhead box above and a thin rim strip behind.
        const Softbox boxes[] = {
            makeSoftbox({0.0, 1.0, 0.12}, 0.75, 0.32, glm::dvec3(6.0, 6.0, 6.2)),
            makeSoftbox({-0.85, 0.3, 0.65}, 0.16, 0.62, glm::dvec3(5.0, 4.9, 4.7)),
            makeSoftbox({0.9, 0.22, 0.45}, 0.2, 0.5, glm::dvec3(2.6, 2.6, 2.7)),
            makeSoftbox({0.15, 0.28, -1.0}, 0.7, 0.07, glm::dvec3(3.0, 3.0, 3.0)),
        };
        Image img(w, h, 3);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const glm::dvec3 d = envUvToDirection({(x + 0.5) / w, (y + 0.5) / h});
                // Studio walls: a soft cool-grey gradient, darker towards the horizon; a dim
                // warm-grey floor; a gentle blend across the horizon.
                const double up = std::max(d.y, 0.0);
                const glm::dvec3 wall = glm::dvec3(0.30, 0.31, 0.33) + glm::dvec3(0.22, 0.23, 0.25) * std::sqrt(up);
                const glm::dvec3 floor(0.055, 0.05, 0.045);
                glm::dvec3 c = glm::mix(floor, wall, smoothstep(-0.06, 0.04, d.y));
                for (const Softbox& b : boxes) c = glm::mix(c, b.radiance, softboxMask(b, d));
                for (int k = 0; k < 3; ++k) img.at(x, y, k) = static_cast<float>(c[k]);
            }
        auto env = makeEnvironment(img, "studio");
        std::const_pointer_cast<EnvironmentMap>(env)->name = "studio";
        return env;
    }();
    return cached;
}

std::vector<fs::path> hdriDirectories() {
    std::vector<fs::path> dirs;
    if (const char* e = std::getenv("ANICOAT_HDRI_DIR"); e && *e) dirs.emplace_back(e);
    dirs.emplace_back("/usr/share/blender/datafiles/studiolights/world");
    return dirs;
}

std::vector<std::string> environmentNames() {
    std::vector<std::string> n{"studio"};
    for (const char* b : kBlenderNames) n.emplace_back(b);
    n.emplace_back("blender-studio");
    return n;
}

std::shared_ptr<const EnvironmentMap> loadEnvironment(const std::string& spec) {
    if (spec == "studio") return studioEnvironment();
    std::string stem;
    if (spec == "blender-studio") stem = "studio";
    for (const char* b : kBlenderNames)
        if (spec == b) stem = b;
    if (!stem.empty()) {
        std::string searched;
        for (const fs::path& d : hdriDirectories()) {
            std::error_code ec;
            if (fs::is_regular_file(d / (stem + ".exr"), ec)) {
                auto env = makeEnvironment(readImage(d / (stem + ".exr")), (d / (stem + ".exr")).string());
                std::const_pointer_cast<EnvironmentMap>(env)->name = spec;
                return env;
            }
            searched += (searched.empty() ? "" : ", ") + d.string();
        }
        throw IoError("environment " + spec + ": " + stem + ".exr not found (searched " + searched +
                      "; Debian package blender-data)");
    }
    std::error_code ec;
    if (!fs::is_regular_file(spec, ec)) {
        std::string names;
        for (const auto& n : environmentNames()) names += (names.empty() ? "" : ", ") + n;
        throw IoError(spec + ": no such environment file (names: " + names + ")");
    }
    return makeEnvironment(readImage(spec), spec);
}

namespace {

// The map level the median cut works on (at most 512 texels wide) and per texel its solid
// angle (exact for the row's band) and energy (luminance × solid angle), which the cut balances.
struct CutTexels {
    const Image* im = nullptr;
    int w = 0, h = 0;
    double dPhi = 0.0;
    std::vector<double> rowOmega, rowSin, energy;

    double at(int x, int y) const { return energy[static_cast<std::size_t>(y) * w + x]; }
    double regionEnergy(int x0, int y0, int x1, int y1) const {
        double e = 0.0;
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) e += at(x, y);
        return e;
    }
};

CutTexels cutTexels(const EnvironmentMap& env) {
    int level = 0;
    while (level + 1 < env.levelCount() && env.levels[static_cast<std::size_t>(level)].width() > 512) ++level;
    CutTexels t;
    t.im = &env.levels[static_cast<std::size_t>(level)];
    const Image& im = *t.im;
    const int w = im.width(), h = im.height();
    t.w = w;
    t.h = h;
    t.dPhi = 2.0 * kPi / w;
    t.rowOmega.resize(static_cast<std::size_t>(h));
    t.rowSin.resize(static_cast<std::size_t>(h));
    for (int y = 0; y < h; ++y) {
        t.rowOmega[y] = t.dPhi * (std::cos(kPi * y / h) - std::cos(kPi * (y + 1) / h));
        t.rowSin[y] = std::sin(kPi * (y + 0.5) / h);
    }
    t.energy.resize(static_cast<std::size_t>(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            t.energy[static_cast<std::size_t>(y) * w + x] =
                luminance709(im.at(x, y, 0), im.at(x, y, 1), im.at(x, y, 2)) * t.rowOmega[y];
    return t;
}

struct CutRegion {
    int x0, y0, x1, y1;
    double e;
    int order;
    int group = -1;
};

// Where a region of more than one texel is cut: along its longer side (in angle), where the
// cumulative energy along that side first reaches half (at least one texel on each side).
// Returns the two halves, energy and creation order not yet set.
std::pair<CutRegion, CutRegion> splitRegion(const CutTexels& t, const CutRegion& r) {
    const int rw = r.x1 - r.x0, rh = r.y1 - r.y0;
    const double midSin = t.rowSin[static_cast<std::size_t>((r.y0 + r.y1) / 2)];
    const bool alongX = rh == 1 || (rw > 1 && rw * t.dPhi * midSin >= rh * (kPi / t.h));
    const int n = alongX ? rw : rh;
    std::vector<double> line(static_cast<std::size_t>(n), 0.0);
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x) line[static_cast<std::size_t>(alongX ? x - r.x0 : y - r.y0)] += t.at(x, y);
    double total = 0.0;
    for (double v : line) total += v;
    int cut = n / 2;
    if (total > 0.0) {
        double acc = 0.0;
        cut = 1;
        for (int i = 0; i < n - 1; ++i) {
            acc += line[static_cast<std::size_t>(i)];
            cut = i + 1;
            if (acc >= 0.5 * total) break;
        }
    }
    cut = std::clamp(cut, 1, n - 1);
    CutRegion a = r, b = r;
    if (alongX) a.x1 = b.x0 = r.x0 + cut;
    else a.y1 = b.y0 = r.y0 + cut;
    return {a, b};
}

// A region's light: its radiance × solid angle summed, from its energy centroid (a black
// region from its geometric centre).
DirectionalLight regionLight(const CutTexels& t, const CutRegion& r, double rotationRad, double intensity) {
    const Image& im = *t.im;
    glm::dvec3 sum(0.0), centroid(0.0), plain(0.0);
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x) {
            const glm::dvec3 d = envUvToDirection({(x + 0.5) / t.w, (y + 0.5) / t.h});
            const double om = t.rowOmega[static_cast<std::size_t>(y)];
            sum += glm::dvec3(im.at(x, y, 0), im.at(x, y, 1), im.at(x, y, 2)) * om;
            centroid += d * t.at(x, y);
            plain += d * om;
        }
    const glm::dvec3 c = glm::length(centroid) > 1e-300 ? centroid : plain;
    const glm::dvec3 dir = glm::length(c) > 1e-300 ? glm::normalize(c) : glm::dvec3(0, 1, 0);
    return {envToWorld(dir, rotationRad), sum * intensity};
}

// The median cut into `count` lights; with `groups`, each light's index among the regions of the
// cut into `coarse` lights that it refines.
std::vector<DirectionalLight> medianCut(const EnvironmentMap& env, int count, double rotationRad, double intensity,
                                        int coarse, std::vector<int>* groups) {
    if (count < 1) throw ValueError("environment lights: the count must be >= 1");
    if (!(intensity >= 0.0) || !std::isfinite(intensity)) throw ValueError("environment intensity must be >= 0");
    const CutTexels t = cutTexels(env);
    using Region = CutRegion;
    // Highest energy first; ties (a black or constant map) by creation order, so the result
    // never depends on the heap's internals.
    auto cmp = [](const Region& a, const Region& b) { return a.e != b.e ? a.e < b.e : a.order > b.order; };
    std::priority_queue<Region, std::vector<Region>, decltype(cmp)> open(cmp);
    std::vector<Region> done;
    int order = 0;
    open.push({0, 0, t.w, t.h, t.regionEnergy(0, 0, t.w, t.h), order++});
    bool grouped = false;
    auto assignGroups = [&] {
        // The regions of the coarse cut, numbered in creation order as environmentLights does.
        std::vector<Region> all(done.begin(), done.end());
        const std::size_t nDone = all.size();
        while (!open.empty()) {
            all.push_back(open.top());
            open.pop();
        }
        std::vector<std::size_t> idx(all.size());
        for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
        std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return all[a].order < all[b].order; });
        for (std::size_t k = 0; k < idx.size(); ++k) all[idx[k]].group = static_cast<int>(k);
        done.assign(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(nDone));
        for (std::size_t i = nDone; i < all.size(); ++i) open.push(all[i]);
        grouped = true;
    };
    while (true) {
        if (groups && !grouped && static_cast<int>(open.size() + done.size()) >= coarse) assignGroups();
        if (open.empty() || static_cast<int>(open.size() + done.size()) >= count) break;
        const Region r = open.top();
        open.pop();
        if (r.x1 - r.x0 == 1 && r.y1 - r.y0 == 1) {
            done.push_back(r);
            continue;
        }
        auto [a, b] = splitRegion(t, r);
        a.e = t.regionEnergy(a.x0, a.y0, a.x1, a.y1);
        b.e = r.e - a.e;
        a.order = order++;
        b.order = order++;
        open.push(a);
        open.push(b);
    }
    if (groups && !grouped) assignGroups();
    while (!open.empty()) {
        done.push_back(open.top());
        open.pop();
    }
    std::sort(done.begin(), done.end(), [](const Region& a, const Region& b) { return a.order < b.order; });
    if (groups) {
        groups->clear();
        for (const Region& r : done) groups->push_back(r.group);
    }
    std::vector<DirectionalLight> lights;
    lights.reserve(done.size());
    for (const Region& r : done) lights.push_back(regionLight(t, r, rotationRad, intensity));
    return lights;
}

// Real SH basis to order 2 (Ramamoorthi & Hanrahan 2001, Eq. 3).
std::array<double, 9> shBasis(const glm::dvec3& d) {
    return {0.282095,
            0.488603 * d.y,
            0.488603 * d.z,
            0.488603 * d.x,
            1.092548 * d.x * d.y,
            1.092548 * d.y * d.z,
            0.315392 * (3.0 * d.z * d.z - 1.0),
            1.092548 * d.x * d.z,
            0.546274 * (d.x * d.x - d.y * d.y)};
}

}  // namespace

std::vector<DirectionalLight> environmentLights(const EnvironmentMap& env, int count, double rotationRad,
                                                double intensity) {
    return medianCut(env, count, rotationRad, intensity, 0, nullptr);
}

std::vector<std::vector<DirectionalLight>> environmentLightBatches(const EnvironmentMap& env, int coarse, int fine,
                                                                   double rotationRad, double intensity) {
    if (coarse < 1 || fine < coarse) throw ValueError("environment light batches: need 1 <= coarse <= fine");
    std::vector<int> group;
    const std::vector<DirectionalLight> lights = medianCut(env, fine, rotationRad, intensity, coarse, &group);
    int groupCount = 0;
    for (int g : group) groupCount = std::max(groupCount, g + 1);
    std::vector<std::vector<int>> members(static_cast<std::size_t>(groupCount));
    for (std::size_t i = 0; i < lights.size(); ++i)
        members[static_cast<std::size_t>(group[i])].push_back(static_cast<int>(i));
    const int batches = (static_cast<int>(lights.size()) + groupCount - 1) / groupCount;
    // Which lights batch j takes from a region of n lights: light j mod n when n <= batches,
    // else lights j, j + batches, ...; then each light's weight batches / (its uses), so that
    // the batches' mean counts every light exactly once.
    std::vector<std::vector<int>> pick(static_cast<std::size_t>(batches));
    std::vector<int> uses(lights.size(), 0);
    for (const auto& m : members) {
        const int n = static_cast<int>(m.size());
        for (int j = 0; j < batches; ++j) {
            if (n <= batches) pick[static_cast<std::size_t>(j)].push_back(m[static_cast<std::size_t>(j % n)]);
            else
                for (int k = j; k < n; k += batches)
                    pick[static_cast<std::size_t>(j)].push_back(m[static_cast<std::size_t>(k)]);
        }
    }
    for (const auto& p : pick)
        for (int i : p) ++uses[static_cast<std::size_t>(i)];
    std::vector<std::vector<DirectionalLight>> out(static_cast<std::size_t>(batches));
    for (int j = 0; j < batches; ++j)
        for (int i : pick[static_cast<std::size_t>(j)]) {
            DirectionalLight l = lights[static_cast<std::size_t>(i)];
            l.irradiance *= static_cast<double>(batches) / uses[static_cast<std::size_t>(i)];
            out[static_cast<std::size_t>(j)].push_back(l);
        }
    return out;
}

ShCoefficients environmentSh(const EnvironmentMap& env, double rotationRad, double intensity) {
    int level = 0;
    while (level + 1 < env.levelCount() && env.levels[static_cast<std::size_t>(level)].width() > 256) ++level;
    const Image& im = env.levels[static_cast<std::size_t>(level)];
    const int w = im.width(), h = im.height();
    ShCoefficients sh{};
    for (int y = 0; y < h; ++y) {
        const double om = 2.0 * kPi / w * (std::cos(kPi * y / h) - std::cos(kPi * (y + 1) / h));
        for (int x = 0; x < w; ++x) {
            const glm::dvec3 d = envToWorld(envUvToDirection({(x + 0.5) / w, (y + 0.5) / h}), rotationRad);
            const glm::dvec3 L(im.at(x, y, 0), im.at(x, y, 1), im.at(x, y, 2));
            const auto b = shBasis(d);
            for (int k = 0; k < 9; ++k)
                sh[static_cast<std::size_t>(k)] += L * (b[static_cast<std::size_t>(k)] * om * intensity);
        }
    }
    return sh;
}

ShCoefficients lightsSh(const std::vector<DirectionalLight>& lights) {
    ShCoefficients sh{};
    for (const DirectionalLight& l : lights) {
        const auto b = shBasis(glm::normalize(l.direction));
        for (int k = 0; k < 9; ++k) sh[static_cast<std::size_t>(k)] += l.irradiance * b[static_cast<std::size_t>(k)];
    }
    return sh;
}

ShCoefficients environmentRemainder(const EnvironmentMap& env, const std::vector<DirectionalLight>& lights,
                                    double rotationRad, double intensity) {
    ShCoefficients r = environmentSh(env, rotationRad, intensity);
    const ShCoefficients l = lightsSh(lights);
    for (int k = 0; k < 9; ++k) r[static_cast<std::size_t>(k)] -= l[static_cast<std::size_t>(k)];
    return r;
}

glm::dvec3 shIrradiance(const ShCoefficients& sh, const glm::dvec3& n) {
    const auto b = shBasis(n);
    static constexpr double kA[9] = {kPi,       2.0 * kPi / 3.0, 2.0 * kPi / 3.0, 2.0 * kPi / 3.0, kPi / 4.0,
                                     kPi / 4.0, kPi / 4.0,       kPi / 4.0,       kPi / 4.0};
    glm::dvec3 e(0.0);
    for (int k = 0; k < 9; ++k) e += sh[static_cast<std::size_t>(k)] * (kA[k] * b[static_cast<std::size_t>(k)]);
    return e;
}

double fresnelDielectric(double cosI, double eta) {
    cosI = std::clamp(cosI, 0.0, 1.0);
    const double sinT2 = (1.0 - cosI * cosI) / (eta * eta);
    if (sinT2 >= 1.0) return 1.0;
    const double cosT = std::sqrt(1.0 - sinT2);
    const double rs = (cosI - eta * cosT) / (cosI + eta * cosT);
    const double rp = (eta * cosI - cosT) / (eta * cosI + cosT);
    return 0.5 * (rs * rs + rp * rp);
}

double fresnelHemisphericalMean(double ior) {
    // Midpoint rule in μ² (the cosine weight made uniform): 64 steps, within 1e-4.
    constexpr int kSteps = 64;
    double s = 0.0;
    for (int i = 0; i < kSteps; ++i) s += fresnelDielectric(std::sqrt((i + 0.5) / kSteps), ior);
    return s / kSteps;
}

double coatSpecular(const glm::dvec3& wi, const glm::dvec3& wo, double ior, double alpha) {
    // A mirror (α → 0) reflects a point light into a single direction: nothing on a pixel.
    if (wi.z <= 0.0 || wo.z <= 0.0 || alpha < 1e-3) return 0.0;
    const glm::dvec3 h = glm::normalize(wi + wo);
    const double a2 = alpha * alpha;
    const double d = h.z * h.z * (a2 - 1.0) + 1.0;  // GGX, Walter et al. 2007, Eq. 33
    auto g1 = [&](double c) {                       // Smith, Walter et al. 2007, Eq. 34
        const double tan2 = std::max(0.0, 1.0 - c * c) / (c * c);
        return 2.0 / (1.0 + std::sqrt(1.0 + a2 * tan2));
    };
    return fresnelDielectric(glm::dot(wi, h), ior) * a2 / (kPi * d * d) * g1(wi.z) * g1(wo.z) / (4.0 * wi.z * wo.z);
}

double coatEnvironmentLevel(const EnvironmentMap& env, double roughness) {
    if (!(roughness > 0.0)) return 0.0;
    const double texelAngle = 2.0 * kPi / env.width();
    const double l = std::log2(std::max(2.0 * roughness / texelAngle, 1.0));
    return std::min(l, static_cast<double>(env.levelCount() - 1));
}

}  // namespace anicoat
