// The flake coating model (docs/synthetic-coatings.md) and the synthesis of the capture slices.
#include "anicoat/core/synth/synth.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <unordered_map>
#include <utility>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/framework/characteristic.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/util/parallel.h"
#include "anicoat/core/synth/synth_optics.h"

namespace anicoat {

namespace {

// ---- deterministic random numbers (independent of the standard library's distributions) ----

// SplitMix64 (Steele, Lea & Flood 2014): small, fast, and the same bytes on every platform.
class Rng {
public:
    explicit Rng(std::uint64_t seed) : m_state(seed) {}
    std::uint64_t next() {
        std::uint64_t z = (m_state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    double uniform() { return double(next() >> 11) * 0x1.0p-53; }              // [0, 1)
    double uniformOpen() { return (double(next() >> 11) + 0.5) * 0x1.0p-53; }  // (0, 1)
    double normal();

private:
    std::uint64_t m_state;
};

// Inverse of the standard normal CDF (Acklam 2003 rational approximation, |rel. error| < 1.2e-9).
double inverseNormalCdf(double p) {
    static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                                   1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
    static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                   6.680131188771972e+01, -1.328068155288572e+01};
    static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                   -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
    static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                   3.754408661907416e+00};
    p = std::clamp(p, 1e-300, 1.0 - 1e-16);
    if (p < 0.02425) {
        const double q = std::sqrt(-2.0 * std::log(p));
        return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
               ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
    }
    if (p > 1.0 - 0.02425) {
        const double q = std::sqrt(-2.0 * std::log(1.0 - p));
        return -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
               ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
    }
    const double q = p - 0.5, r = q * q;
    return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
           (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

double Rng::normal() { return inverseNormalCdf(uniformOpen()); }

// Inverse CDF of the von Mises distribution on (−π, π] with concentration κ, tabulated.
class VonMisesInverse {
public:
    explicit VonMisesInverse(double kappa) : m_cdf(kBins + 1, 0.0) {
        for (int i = 0; i < kBins; ++i) {
            const double x = -kPi + (i + 0.5) * (2.0 * kPi / kBins);
            m_cdf[i + 1] = m_cdf[i] + std::exp(kappa * (std::cos(x) - 1.0));
        }
        for (double& v : m_cdf) v /= m_cdf.back();
    }
    double operator()(double u) const {
        const auto it = std::upper_bound(m_cdf.begin(), m_cdf.end(), u);
        const int i = std::clamp(int(it - m_cdf.begin()) - 1, 0, kBins - 1);
        const double span = m_cdf[i + 1] - m_cdf[i];
        const double t = span > 0.0 ? (u - m_cdf[i]) / span : 0.5;
        return -kPi + (i + t) * (2.0 * kPi / kBins);
    }

private:
    static constexpr int kBins = 4096;
    std::vector<double> m_cdf;
};

double frac(double x) { return x - std::floor(x); }

// ---- low-frequency fields (periodic over the tile so that tiles repeat seamlessly) ----

struct Wave {
    double kx, ky, phase, amplitude;  // cycles per tile along x and y
};

struct LowFrequencyField {
    std::vector<Wave> clouds;
    Wave flow{0, 0, 0, 0};
    double cloudiness = 0.0, flowLines = 0.0;

    double cloud(double u, double v) const {  // u, v in tile units [0, 1)
        double s = 0.0, a = 0.0;
        for (const Wave& w : clouds) {
            s += w.amplitude * std::cos(2.0 * kPi * (w.kx * u + w.ky * v) + w.phase);
            a += w.amplitude;
        }
        return a > 0.0 ? s / a : 0.0;
    }
    double flowWave(double u, double v) const { return std::sin(2.0 * kPi * (flow.kx * u + flow.ky * v) + flow.phase); }
    // Relative flake density, mean ≈ 1, within [1 − cloudiness − flowLines, 1 + cloudiness + flowLines].
    double density(double u, double v) const { return 1.0 + cloudiness * cloud(u, v) + flowLines * flowWave(u, v); }
};

LowFrequencyField makeField(const SynthParams& p, double tileWmm, double tileHmm, Rng& rng) {
    LowFrequencyField f;
    f.cloudiness = p.cloudiness;
    f.flowLines = p.flowLines;
    // Six waves with wavelength around cloudScaleMm in random directions: a smooth, cloud-like
    // field. Integer wave numbers keep it periodic over the tile.
    for (int i = 0; i < 6; ++i) {
        const double dir = 2.0 * kPi * rng.uniform();
        const double len = p.cloudScaleMm * (0.7 + 0.6 * rng.uniform());
        Wave w;
        w.kx = std::round(tileWmm / len * std::cos(dir));
        w.ky = std::round(tileHmm / len * std::sin(dir));
        if (w.kx == 0.0 && w.ky == 0.0) w.kx = 1.0;
        w.phase = 2.0 * kPi * rng.uniform();
        w.amplitude = 0.5 + rng.uniform();
        f.clouds.push_back(w);
    }
    // Flow lines run along flowAzimuth: the wave vector is perpendicular to it.
    const double a = degToRad(p.flowAzimuthDeg);
    f.flow.kx = std::round(-std::sin(a) * tileWmm / p.flowPeriodMm);
    f.flow.ky = std::round(std::cos(a) * tileHmm / p.flowPeriodMm);
    if (f.flow.kx == 0.0 && f.flow.ky == 0.0) f.flow.ky = 1.0;
    f.flow.phase = 2.0 * kPi * rng.uniform();
    f.flow.amplitude = 1.0;
    return f;
}

// ---- flakes ----

struct Flake {
    double x, y;    // centre, µm
    double radius;  // µm
    int cls;        // index into params.flakes
    bool aligned;
    int tableRow;  // reflectance table row
    glm::dvec3 normal{0.0, 0.0, 1.0};
};

constexpr int kCos = 65;  // reflectance table columns over cos θ in [0, 1]
constexpr int kThicknessBins = 16;
// Copies of an isotropic flake at equal azimuth steps; 24 matches the 15° steps of the paper's
// grid (and its divisors 30°, 45°, 60°, 90°).
constexpr int kOrbit = 24;
constexpr int kPlacementTries = 200;

// Thickness of bin b of a class with mean μ and spread σ: bins cover μ ± 2.5σ.
double binThickness(const FlakeClass& c, int b, int bins) {
    if (bins == 1) return c.filmThicknessNm;
    const double lo = c.filmThicknessNm - 2.5 * c.filmThicknessSpreadNm;
    const double step = 5.0 * c.filmThicknessSpreadNm / bins;
    return std::max(1.0, lo + (b + 0.5) * step);
}

int binsOf(const FlakeClass& c) {
    return c.kind != FlakeKind::Metallic && c.filmThicknessSpreadNm > 0.0 ? kThicknessBins : 1;
}

// Substrate of interference and pearl flakes: natural mica (muscovite), n ≈ 1.58.
constexpr double kMicaIndex = 1.58;
// Pearl flakes keep at most this much of their body colour: the film reflects up to about 25 %
// and the rest of the light either scatters in the mica or passes; 0.7 keeps the flake's total
// below 1.
constexpr double kPearlBodyShare = 0.7;

glm::dvec3 classReflectance(const FlakeClass& c, double thicknessNm, double cosTheta, double binderIndex) {
    switch (c.kind) {
        case FlakeKind::Metallic: return c.tint * synth::aluminiumReflectance(cosTheta, binderIndex);
        case FlakeKind::Interference:
        case FlakeKind::Pearl:
            return synth::spectrumToRgb([&](double lambda) {
                return synth::thinFilmReflectance(cosTheta, binderIndex, c.filmIndex, thicknessNm, kMicaIndex, lambda);
            });
    }
    return glm::dvec3(0.0);
}

// ---- the constructor's steps, in the order it takes them ----

// Sub-pixels per pixel and axis after checking the tile's size and pitch. A pixel coarser than
// the model's native 42 µm integrates over the flakes and binder patches inside it: the tile is
// built at a sub-pitch of at most 42 µm and each pixel is the box average of its sub × sub
// sub-pixels (renderImage, evalPixel, meanRgb).
int checkedSubPixels(int widthPx, int heightPx, double pixelPitchUm) {
    constexpr double kNative = FlakeCoatingModel::kNativePitchUm, kMaxPitch = FlakeCoatingModel::kMaxPitchUm;
    if (widthPx <= 0 || heightPx <= 0 || widthPx > 4096 || heightPx > 4096)
        throw ValueError("synthetic tile size " + std::to_string(widthPx) + "x" + std::to_string(heightPx) +
                         " must be between 1 and 4096 pixels");
    if (!(pixelPitchUm > 0.0) || pixelPitchUm > kMaxPitch)
        throw ValueError("synthetic tile pixel pitch " + std::to_string(pixelPitchUm) + " um must be in (0, " +
                         std::to_string(int(kMaxPitch)) + "]");
    const int sub = pixelPitchUm > kNative ? int(std::ceil(pixelPitchUm / kNative - 1e-9)) : 1;
    const int fw = widthPx * sub, fh = heightPx * sub;
    if (double(fw) * double(fh) > FlakeCoatingModel::kMaxSubPixels)
        throw ValueError("synthetic tile " + std::to_string(widthPx) + "x" + std::to_string(heightPx) + " at " +
                         std::to_string(pixelPitchUm) + " um needs " + std::to_string(fw) + "x" + std::to_string(fh) +
                         " sub-pixels of at most 42 um; at most " +
                         std::to_string(int(FlakeCoatingModel::kMaxSubPixels)) + " are allowed");
    return sub;
}

// Reflectance tables: one row of kCos columns per (class, thickness bin). Returns each class's
// first row.
std::vector<int> buildReflectanceTables(const SynthParams& p, std::vector<glm::vec3>& table, std::size_t& rows) {
    std::vector<int> rowOffset(p.flakes.size(), 0);
    for (std::size_t c = 0; c < p.flakes.size(); ++c) {
        rowOffset[c] = int(rows);
        rows += std::size_t(binsOf(p.flakes[c]));
    }
    table.resize(rows * kCos);
    for (std::size_t c = 0; c < p.flakes.size(); ++c)
        for (int b = 0; b < binsOf(p.flakes[c]); ++b)
            for (int k = 0; k < kCos; ++k) {
                const double cosTheta = double(k) / (kCos - 1);
                const glm::dvec3 r = classReflectance(p.flakes[c], binThickness(p.flakes[c], b, binsOf(p.flakes[c])),
                                                      cosTheta, p.binderIndex);
                table[(rowOffset[c] + b) * kCos + k] = glm::vec3(glm::clamp(r, 0.0, 1.0));
            }
    return rowOffset;
}

// A flake group. An isotropic flake comes as an orbit of kOrbit copies with the same size,
// class and tilt at azimuths 2π j / kOrbit apart, each at its own random position: the
// orientation distribution of the tile is then exactly kOrbit-fold symmetric (a stratified
// sample of the isotropic one), so that its mean BRDF is azimuthally flat at the 15° steps of
// the capture grid already for a few hundred flakes, while every pixel sees random flakes.
// An aligned flake is a single flake.
struct Group {
    double radius;
    int cls, tableRow;
    bool aligned;
    double tilt = 0.0, phi = 0.0;
};

// Groups of random size, class, thickness bin and population until the flakes' discs, face-on,
// cover the tile's area `coverage` times: Σ π r² = C × A.
std::vector<Group> drawGroups(const SynthParams& p, const std::vector<int>& rowOffset, double tileW, double tileH,
                              Rng& rng) {
    double weightSum = 0.0;
    for (const auto& c : p.flakes) weightSum += c.weight;
    const double sigmaLog = p.flakeSizeSpread;
    const double targetArea = p.coverage * tileW * tileH;
    std::vector<Group> groups;
    double area = 0.0;
    while (area < targetArea) {
        Group gr;
        gr.radius = 0.5 * p.flakeSizeUm * std::exp(sigmaLog * std::clamp(rng.normal(), -3.0, 3.0));
        double u = rng.uniform() * weightSum;
        gr.cls = 0;
        while (gr.cls + 1 < int(p.flakes.size()) && u >= p.flakes[gr.cls].weight) u -= p.flakes[gr.cls++].weight;
        const int bins = binsOf(p.flakes[gr.cls]);
        int bin = 0;
        if (bins > 1) {
            const double z = std::clamp(rng.normal(), -2.5, 2.4999);
            bin = std::clamp(int((z + 2.5) / 5.0 * bins), 0, bins - 1);
        }
        gr.tableRow = rowOffset[gr.cls] + bin;
        // alignedFraction counts flakes; an isotropic group holds kOrbit of them.
        const double a = p.alignedFraction;
        gr.aligned = rng.uniform() < a * kOrbit / (1.0 - a + a * kOrbit);
        area += kPi * gr.radius * gr.radius * (gr.aligned ? 1.0 : double(kOrbit));
        groups.push_back(gr);
    }
    return groups;
}

// Indices of the groups that `take` selects by radius, ascending or descending, ties in index
// order: what a stable sort of the indices by radius gives. The keys are sorted next to their
// indices, where a comparator reading groups[i].radius would reach into memory at random.
template <class Take>
std::vector<std::size_t> sizeOrder(const std::vector<Group>& groups, bool descending, Take take) {
    std::vector<std::pair<double, std::size_t>> keys;
    for (std::size_t i = 0; i < groups.size(); ++i)
        if (take(groups[i])) keys.push_back({descending ? -groups[i].radius : groups[i].radius, i});
    std::sort(keys.begin(), keys.end());
    std::vector<std::size_t> order(keys.size());
    for (std::size_t n = 0; n < keys.size(); ++n) order[n] = keys[n].second;
    return order;
}

// The two steps of the R2 low-discrepancy sequence (Roberts 2018): 1/g and 1/g² of the plastic
// number g.
constexpr double kPlasticNumber = 1.32471795724474602596;
constexpr double kR2Step1 = 1.0 / kPlasticNumber, kR2Step2 = 1.0 / (kPlasticNumber * kPlasticNumber);

// Orientations, stratified: within each population, groups sorted by size take successive
// points of the R2 sequence with a random shift, so that the tilt and azimuth histograms of
// every size range are nearly exact.
void orientGroups(const SynthParams& p, std::vector<Group>& groups, Rng& rng) {
    const VonMisesInverse vonMises(p.alignmentConcentration);
    const double phi0 = degToRad(p.alignmentAzimuthDeg);
    for (int population = 0; population < 2; ++population) {
        const std::vector<std::size_t> order =
            sizeOrder(groups, false, [&](const Group& gr) { return gr.aligned == (population == 1); });
        const double s1 = rng.uniform(), s2 = rng.uniform();
        for (std::size_t n = 0; n < order.size(); ++n) {
            Group& gr = groups[order[n]];
            const double u1 = frac(s1 + kR2Step1 * double(n + 1)), u2 = frac(s2 + kR2Step2 * double(n + 1));
            if (population == 0) {
                // Rayleigh tilt: the slopes of the flakes are a 2D Gaussian.
                gr.tilt = degToRad(p.tiltSigmaDeg) * std::sqrt(-2.0 * std::log(1.0 - u2 * (1.0 - 1e-12)));
                gr.phi = 2.0 * kPi * u1 / kOrbit;
            } else {
                // Signed tilt in the plane of the alignment azimuth; a negative tilt leans the
                // other way (magnetic flakes follow the field lines, Pereira et al. 2017).
                gr.tilt = degToRad(p.alignedTiltMeanDeg) + degToRad(p.alignedTiltSigmaDeg) * inverseNormalCdf(u2);
                gr.phi = phi0 + vonMises(u1);
                if (p.symmetry == AlignmentSymmetry::TwoSided && n % 2 == 1) gr.phi += kPi;
                if (gr.tilt < 0.0) {
                    gr.tilt = -gr.tilt;
                    gr.phi += kPi;
                }
            }
            gr.tilt = std::min(gr.tilt, degToRad(75.0));
        }
    }
}

// One flake per aligned group, kOrbit per isotropic one (their azimuths 2π j / kOrbit apart),
// the largest first as the placement takes them. The copies of a group share its radius and
// follow one another, so a stable order of the groups by size gives the flakes the order a
// stable sort of the flakes would, at a fraction of the cost (a flake is 64 bytes, a group
// stands for up to kOrbit of them).
std::vector<Flake> expandOrbits(const std::vector<Group>& groups) {
    const std::vector<std::size_t> order = sizeOrder(groups, true, [](const Group&) { return true; });
    std::size_t count = 0;
    for (const Group& gr : groups) count += gr.aligned ? 1 : kOrbit;
    std::vector<Flake> flakes;
    flakes.reserve(count);
    for (const std::size_t g : order) {
        const Group& gr = groups[g];
        const int copies = gr.aligned ? 1 : kOrbit;
        for (int j = 0; j < copies; ++j) {
            Flake f;
            f.radius = gr.radius;
            f.cls = gr.cls;
            f.tableRow = gr.tableRow;
            f.aligned = gr.aligned;
            f.normal = sphericalDirection(gr.tilt, gr.phi + 2.0 * kPi * j / copies);
            flakes.push_back(f);
        }
    }
    return flakes;
}

// The placed discs on the periodic tile, hashed in cells about four mean radii wide. Each disc
// is listed in every cell from which a query of a radius no larger than its own can reach it,
// so that a query reads one cell and nothing else: the placement asks about random positions
// over a tile of up to a million discs, and its time goes to memory latency. The placement
// takes the flakes largest first, so every query's radius is at most that of any placed disc.
// A query tests the same predicate on every disc that can overlap it, so the answer, and the
// placement, are those of a scan over the neighbouring cells. At most 1024 cells per side,
// which only matters without flakes (coverage 0).
class DiscHash {
public:
    DiscHash(double tileW, double tileH, double rMean) : m_tileW(tileW), m_tileH(tileH) {
        const double hashCell = std::max(4.0 * rMean, 1e-3);
        m_hx = std::clamp(int(tileW / hashCell), 1, 1024);
        m_hy = std::clamp(int(tileH / hashCell), 1, 1024);
        m_cw = tileW / m_hx;
        m_ch = tileH / m_hy;
        m_cells.resize(std::size_t(m_hx) * m_hy);
    }

    // Whether a disc of radius r at (x, y) overlaps a placed one; r is at most the radius of
    // every disc inserted so far.
    bool overlaps(double x, double y, double r) const {
        ANICOAT_CHECK(r <= m_smallest, "DiscHash queries come in order of decreasing radius");
        const std::size_t index = cellOf(x, y);
        const Cell& c = m_cells[index];
        const std::uint32_t n = std::min(c.count, kInline);
        for (std::uint32_t k = 0; k < n; ++k)
            if (overlapsDisc(c.disc[k], x, y, r)) return true;
        if (c.count > kInline)
            for (const Disc& q : m_spill.at(index))
                if (overlapsDisc(q, x, y, r)) return true;
        return false;
    }

    // Starts loading the cell that overlaps(x, y, r) reads, ahead of the query.
    void prefetch(double x, double y) const { __builtin_prefetch(&m_cells[cellOf(x, y)]); }

    void insert(double x, double y, double r) {
        m_smallest = std::min(m_smallest, r);
        const Disc d{float(x), float(y), float(r)};
        // A later query of radius r' ≤ r overlaps the disc only within r + r' ≤ 2r of its
        // centre; a hundredth of a cell more, since the stored centres are floats and cell
        // indices of wrapped positions may round across a boundary.
        const double reach = 2.0 * r + 0.01 * std::min(m_cw, m_ch);
        int fx0, nx, fy0, ny;
        cellSpan(x, reach, m_cw, m_hx, fx0, nx);
        cellSpan(y, reach, m_ch, m_hy, fy0, ny);
        for (int j = 0; j < ny; ++j) {
            const int cy = ((fy0 + j) % m_hy + m_hy) % m_hy;
            for (int i = 0; i < nx; ++i) {
                const int cx = ((fx0 + i) % m_hx + m_hx) % m_hx;
                const std::size_t index = std::size_t(cy) * m_hx + cx;
                Cell& c = m_cells[index];
                if (c.count < kInline) c.disc[c.count] = d;
                else m_spill[index].push_back(d);
                ++c.count;
            }
        }
    }

private:
    struct Disc {
        float x, y, r;
    };
    // A cell keeps its first discs inline, three cache lines in all; a disc is listed in about
    // four cells, and cells of the presets' layers hold 9 on average and more than 15 in about
    // one in 10⁴. The rest, and the discs of flakes that lie over others, go to m_spill.
    static constexpr std::uint32_t kInline = 15;
    struct alignas(64) Cell {
        Disc disc[kInline];
        std::uint32_t count = 0;
    };
    std::size_t cellOf(double x, double y) const {
        const int cx = std::min(m_hx - 1, int(x / m_cw)), cy = std::min(m_hy - 1, int(y / m_ch));
        return std::size_t(cy) * m_hx + cx;
    }
    // Candidates lie within r + r' ≤ 2r; a tile is many flakes wide, so one period at most
    // separates a disc from the nearest image of another.
    static double wrapDelta(double d, double period) {
        if (d > 0.5 * period) return d - period;
        if (d < -0.5 * period) return d + period;
        return d;
    }
    // The cells [c − reach, c + reach] along one axis, wrapped; the whole axis once where the
    // reach spans it.
    static void cellSpan(double pos, double reachLen, double cellLen, int count, int& first, int& n) {
        first = int(std::floor((pos - reachLen) / cellLen));
        n = int(std::floor((pos + reachLen) / cellLen)) - first + 1;
        if (n >= count) {
            first = 0;
            n = count;
        }
    }
    bool overlapsDisc(const Disc& q, double x, double y, double r) const {
        const double ddx = wrapDelta(x - q.x, m_tileW), ddy = wrapDelta(y - q.y, m_tileH);
        const double rr = r + q.r;
        return ddx * ddx + ddy * ddy < rr * rr;
    }

    double m_tileW, m_tileH;
    double m_smallest = std::numeric_limits<double>::infinity();
    int m_hx = 1, m_hy = 1;
    double m_cw = 0.0, m_ch = 0.0;
    std::vector<Cell> m_cells;
    std::unordered_map<std::size_t, std::vector<Disc>> m_spill;
};

// The density field tabulated at 128 × 128 points over the tile (it varies over millimetres,
// a table cell is at most 1/128 of the tile); empty when the density is uniform.
class DensityTable {
public:
    DensityTable(const SynthParams& p, const LowFrequencyField& field, double tileW, double tileH)
        : m_tileW(tileW), m_tileH(tileH) {
        if (p.cloudiness == 0.0 && p.flowLines == 0.0) return;
        m_table.resize(kField * kField);
        for (int j = 0; j < kField; ++j)
            for (int i = 0; i < kField; ++i)
                m_table[std::size_t(j) * kField + i] = field.density((i + 0.5) / kField, (j + 0.5) / kField);
    }
    bool uniform() const { return m_table.empty(); }
    double at(double x, double y) const {
        const int i = std::min(kField - 1, int(x / m_tileW * kField)),
                  j = std::min(kField - 1, int(y / m_tileH * kField));
        return m_table[std::size_t(j) * kField + i];
    }

private:
    static constexpr int kField = 128;
    double m_tileW, m_tileH;
    std::vector<double> m_table;
};

// Placement: random sequential adsorption of non-overlapping discs (Feder 1980), the largest
// first (expandOrbits' order), on the periodic tile. Positions are drawn with the density of
// the low-frequency field (rejection sampling), so clouds and flow lines change where flakes
// lie, not how they are oriented. A flake that finds no free place in kPlacementTries lies
// over others.
void placeFlakes(const SynthParams& p, const LowFrequencyField& field, double tileW, double tileH,
                 std::vector<Flake>& flakes, Rng& rng) {
    double rSum = 0.0;
    for (const Flake& f : flakes) rSum += f.radius;
    const double rMean = flakes.empty() ? 0.0 : rSum / double(flakes.size());
    DiscHash placed(tileW, tileH, rMean);
    const DensityTable density(p, field, tileW, tileH);
    const double densityMax = 1.0 + p.cloudiness + p.flowLines;
    // The tries of a flake are drawn kAhead at a time on a copy of the generator, and their
    // cells prefetched, so that the hash's cache misses overlap instead of following one
    // another; the generator then takes the state after the try that succeeded (or the last
    // one), which leaves the draws exactly those of one try after the other.
    struct Try {
        double x, y;
        Rng after;
    };
    constexpr int kAhead = 8;
    std::vector<Try> tries;
    tries.reserve(kAhead);
    for (std::size_t i = 0; i < flakes.size(); ++i) {
        Flake& f = flakes[i];
        bool free = false;
        for (int t = 0; t < kPlacementTries && !free;) {
            Rng ahead = rng;
            tries.clear();
            for (int b = std::min(kAhead, kPlacementTries - t); b > 0; --b) {
                double x = ahead.uniform() * tileW, y = ahead.uniform() * tileH;
                if (!density.uniform()) {
                    while (ahead.uniform() * densityMax > density.at(x, y)) {
                        x = ahead.uniform() * tileW;
                        y = ahead.uniform() * tileH;
                    }
                }
                placed.prefetch(x, y);
                tries.push_back({x, y, ahead});
            }
            for (const Try& tr : tries) {
                ++t;
                f.x = tr.x;
                f.y = tr.y;
                rng = tr.after;
                if (!placed.overlaps(tr.x, tr.y, f.radius)) {
                    free = true;
                    break;
                }
            }
        }
        if (f.aligned && p.flowLines > 0.0) {
            // Flow lines bend the alignment locally (up to ±0.5 rad at flowLines = 1).
            const double tilt = std::acos(std::clamp(f.normal.z, -1.0, 1.0));
            const double phi =
                std::atan2(f.normal.y, f.normal.x) + 0.5 * p.flowLines * field.flowWave(f.x / tileW, f.y / tileH);
            f.normal = sphericalDirection(tilt, phi);
        }
        placed.insert(f.x, f.y, f.radius);
    }
}

// The flakes rasterized into an S × S sub-grid per pixel.
struct FlakeRaster {
    int S = 2, gw = 0, gh = 0;
    std::vector<std::uint32_t> owner;    // per sub-cell: 0 = base, else flake index + 1
    std::vector<std::uint32_t> painted;  // cells of each flake, hidden ones included
};

// Tilted discs project to ellipses; in placement order, so where discs still overlap, the
// later one lies above.
FlakeRaster rasterizeFlakes(const SynthParams& p, const std::vector<Flake>& flakes, int fw, int fh, double fpitch) {
    FlakeRaster r;
    r.S = std::clamp(int(std::ceil(2.5 * fpitch / p.flakeSizeUm)), 2, 8);
    r.gw = fw * r.S;
    r.gh = fh * r.S;
    const int gw = r.gw, gh = r.gh;
    const double cell = fpitch / r.S;
    r.owner.assign(std::size_t(gw) * gh, 0u);
    r.painted.assign(flakes.size() + 1, 0u);
    for (std::size_t i = 0; i < flakes.size(); ++i) {
        const Flake& f = flakes[i];
        const double cz = f.normal.z;
        const double rxy = std::hypot(f.normal.x, f.normal.y);
        const double ux = rxy > 0 ? f.normal.x / rxy : 1.0, uy = rxy > 0 ? f.normal.y / rxy : 0.0;
        const int x0 = int(std::floor((f.x - f.radius) / cell)), x1 = int(std::floor((f.x + f.radius) / cell));
        const int y0 = int(std::floor((f.y - f.radius) / cell)), y1 = int(std::floor((f.y + f.radius) / cell));
        bool any = false;
        const double r2 = f.radius * f.radius;
        for (int gy = y0; gy <= y1; ++gy)
            for (int gx = x0; gx <= x1; ++gx) {
                const double dx = (gx + 0.5) * cell - f.x, dy = (gy + 0.5) * cell - f.y;
                const double along = (dx * ux + dy * uy) / cz, across = -dx * uy + dy * ux;
                if (along * along + across * across > r2) continue;
                const int wx = ((gx % gw) + gw) % gw, wy = ((gy % gh) + gh) % gh;
                r.owner[std::size_t(wy) * gw + wx] = std::uint32_t(i + 1);
                ++r.painted[i + 1];
                any = true;
            }
        if (!any) {  // smaller than a sub-cell: it still covers the cell of its centre
            const int wx = std::clamp(int(f.x / cell), 0, gw - 1), wy = std::clamp(int(f.y / cell), 0, gh - 1);
            r.owner[std::size_t(wy) * gw + wx] = std::uint32_t(i + 1);
            ++r.painted[i + 1];
        }
    }
    return r;
}

// Flakes with at least one visible sub-cell.
std::size_t countVisibleFlakes(const FlakeRaster& raster, std::size_t nFlakes) {
    // A byte per flake rather than a cell count: the owners come in random order, and 1 MB of
    // flags stays in cache where 4 MB of counts does not.
    std::vector<std::uint8_t> visible(nFlakes + 1, 0);
    for (std::uint32_t o : raster.owner) visible[o] = 1;
    return std::size_t(std::count(visible.begin() + 1, visible.end(), std::uint8_t(1)));
}

// The visible flakes of one sub-pixel: their ids (index + 1) and sub-cell counts, in the order
// first met.
void flakesInPixel(const FlakeRaster& raster, int px, int py, std::vector<std::uint32_t>& ids,
                   std::vector<int>& counts) {
    ids.clear();
    counts.clear();
    // Sub-cells along a row mostly belong to the flake of the one before.
    std::uint32_t last = 0;
    std::size_t lastAt = 0;
    for (int sy = 0; sy < raster.S; ++sy)
        for (int sx = 0; sx < raster.S; ++sx) {
            const std::uint32_t o = raster.owner[std::size_t(py * raster.S + sy) * raster.gw + (px * raster.S + sx)];
            if (o == 0) continue;
            if (o != last) {
                last = o;
                lastAt = std::size_t(std::find(ids.begin(), ids.end(), o) - ids.begin());
                if (lastAt == ids.size()) {
                    ids.push_back(o);
                    counts.push_back(0);
                }
            }
            ++counts[lastAt];
        }
}

// Per sub-pixel the visible flakes, contiguous (FlakeCoatingModel's m_pixelStart .. m_body).
struct PixelFlakeLists {
    std::vector<std::uint32_t> start;
    std::vector<float> normal, weight, kappa, lobeNorm, cosCut;
    std::vector<std::uint16_t> table;
    std::vector<float> uncovered;
    std::vector<glm::vec3> body;
};

// Each flake's share of a pixel is its fraction of painted sub-cells there times its exact
// projected area π r² cos τ, so that raster steps do not change how much a flake reflects in
// total (and the orbits stay exactly symmetric), while the parts hidden under a later flake do
// not reflect.
PixelFlakeLists listPixelFlakes(const SynthParams& p, const std::vector<Flake>& flakes, const FlakeRaster& raster,
                                int fw, int fh, double fpitch) {
    const std::size_t nPixels = std::size_t(fw) * fh;
    const double pixelArea = fpitch * fpitch;
    PixelFlakeLists out;
    out.start.assign(nPixels + 1, 0u);
    out.uncovered.assign(nPixels, 0.f);
    out.body.assign(nPixels, glm::vec3(0.f));
    // The lobe of each class, as the entries store it.
    struct Lobe {
        float kappa, lobeNorm, cosCut;
    };
    std::vector<Lobe> lobes;
    for (const FlakeClass& fc : p.flakes) {
        const double sigma = degToRad(fc.roughnessDeg);
        const double kappa = 1.0 / (sigma * sigma);
        // Spherical Gaussian normalized over the sphere: κ / (2π (1 − e^{−2κ})); the cut-off at
        // e^{−9.2} ≈ 1e-4 of the peak.
        lobes.push_back(
            {float(kappa), float(kappa / (2.0 * kPi * (1.0 - std::exp(-2.0 * kappa)))), float(1.0 - 9.2 / kappa)});
    }
    std::vector<std::uint32_t> ids;
    std::vector<int> counts;
    std::vector<double> shares;
    for (int py = 0; py < fh; ++py)
        for (int px = 0; px < fw; ++px) {
            const std::size_t pix = std::size_t(py) * fw + px;
            flakesInPixel(raster, px, py, ids, counts);
            shares.assign(ids.size(), 0.0);
            double covered = 0.0;
            for (std::size_t k = 0; k < ids.size(); ++k) {
                const Flake& f = flakes[ids[k] - 1];
                shares[k] =
                    double(counts[k]) / raster.painted[ids[k]] * kPi * f.radius * f.radius * f.normal.z / pixelArea;
                covered += shares[k];
            }
            // Flakes cannot cover more than the whole pixel.
            const double scale = covered > 1.0 ? 1.0 / covered : 1.0;
            out.uncovered[pix] = float(std::max(0.0, 1.0 - covered * scale));
            for (std::size_t k = 0; k < ids.size(); ++k) {
                const Flake& f = flakes[ids[k] - 1];
                const FlakeClass& fc = p.flakes[f.cls];
                const double share = shares[k] * scale;
                const Lobe& lobe = lobes[std::size_t(f.cls)];
                out.normal.push_back(float(f.normal.x));
                out.normal.push_back(float(f.normal.y));
                out.normal.push_back(float(f.normal.z));
                // Area fraction over cos(tilt): the flakes' normal distribution is normalized
                // to their projected area (Walter et al. 2007, Eq. 4).
                out.weight.push_back(float(share / f.normal.z));
                out.kappa.push_back(lobe.kappa);
                out.lobeNorm.push_back(lobe.lobeNorm);
                out.cosCut.push_back(lobe.cosCut);
                out.table.push_back(std::uint16_t(f.tableRow));
                if (fc.kind == FlakeKind::Pearl) out.body[pix] += glm::vec3(share * kPearlBodyShare * fc.tint);
            }
            out.start[pix + 1] = std::uint32_t(out.weight.size());
        }
    return out;
}

// The binder surface over each pixel: a mean normal with a Rayleigh tilt (2D Gaussian slopes,
// σ = surfaceSlopeDeg) and uniform azimuth. Like the isotropic flakes, the pixels take orbits of
// kOrbit copies at 15° azimuth steps (R2-stratified tilts), dealt out to random pixels, so the
// tile's mean gloss stays exactly 24-fold symmetric while neighbouring pixels are independent.
// A generator of its own keeps the flakes those of the same seed without this term.
std::vector<glm::vec3> surfaceNormals(const SynthParams& p, std::uint64_t seed, std::size_t nPixels) {
    Rng surfaceRng(seed * 0x9E3779B97F4A7C15ull + 0xD1B54A32D192ED03ull);
    const double slopeSigma = degToRad(p.surfaceSlopeDeg);
    auto rayleighTilt = [&](double u) { return slopeSigma * std::sqrt(-2.0 * std::log(1.0 - u * (1.0 - 1e-12))); };
    std::vector<glm::vec3> normals;
    normals.reserve(nPixels);
    const double t1 = surfaceRng.uniform(), t2 = surfaceRng.uniform();
    for (std::size_t j = 0; j < nPixels / kOrbit; ++j) {
        const double tilt = rayleighTilt(frac(t2 + kR2Step2 * double(j + 1)));
        const double phi = 2.0 * kPi * frac(t1 + kR2Step1 * double(j + 1)) / kOrbit;
        for (int c = 0; c < kOrbit; ++c)
            normals.push_back(glm::vec3(sphericalDirection(tilt, phi + 2.0 * kPi * c / kOrbit)));
    }
    const std::size_t rest = nPixels % kOrbit;  // one partial orbit, evenly spread in azimuth
    const double restTilt = rayleighTilt(surfaceRng.uniform()), restPhi = 2.0 * kPi * surfaceRng.uniform();
    for (std::size_t c = 0; c < rest; ++c)
        normals.push_back(glm::vec3(sphericalDirection(restTilt, restPhi + 2.0 * kPi * double(c) / double(rest))));
    for (std::size_t i = nPixels; i > 1; --i) {  // Fisher–Yates shuffle over the pixels
        const std::size_t k = std::min(i - 1, std::size_t(surfaceRng.uniform() * double(i)));
        std::swap(normals[i - 1], normals[k]);
    }
    return normals;
}
}  // namespace

// Direction-dependent terms of one (ωi, ωo), shared by all pixels.
struct FlakeCoatingModel::Prepared {
    bool valid = false;
    glm::dvec3 hOut{0.0, 0.0, 1.0};                         // half vector outside the binder
    glm::dvec3 wiOut{0.0, 0.0, 1.0}, woOut{0.0, 0.0, 1.0};  // the directions outside, unit
    double topScale = 0.0;               // F(ωi·h) G1(ωi) G1(ωo) / (4 cos θi cos θo) of the top interface
    double alpha2 = 0.0;                 // GGX α² of the surface within a pixel
    glm::dvec3 innerScale{0.0};          // T(θi) T(θo) / n² × binder attenuation
    glm::vec3 wi{0.f}, wo{0.f}, h{0.f};  // refracted directions and their half vector
    float cosI = 1.f, cosO = 1.f;
    float inv4cc = 0.25f;                // 1 / (4 cos θi' cos θo')
    std::vector<glm::vec3> reflectance;  // per table row at cos θd'
};

FlakeCoatingModel::FlakeCoatingModel(const SynthParams& p, int widthPx, int heightPx, double pixelPitchUm,
                                     std::uint64_t seed)
    : m_params(p), m_width(widthPx), m_height(heightPx), m_pixelPitchUm(pixelPitchUm) {
    p.validate();
    m_sub = checkedSubPixels(widthPx, heightPx, pixelPitchUm);
    const int fw = widthPx * m_sub, fh = heightPx * m_sub;
    const double fpitch = pixelPitchUm / m_sub;
    const std::vector<int> rowOffset = buildReflectanceTables(p, m_reflectance, m_tableRows);

    // One generator for the field, the groups, their orientations and the placement, in that order.
    Rng rng(seed * 0x2545F4914F6CDD1Dull + 0x5851F42D4C957F2Dull);
    const double tileW = fw * fpitch, tileH = fh * fpitch;
    const LowFrequencyField field = makeField(p, tileW * 1e-3, tileH * 1e-3, rng);
    std::vector<Group> groups = drawGroups(p, rowOffset, tileW, tileH, rng);
    orientGroups(p, groups, rng);
    std::vector<Flake> flakes = expandOrbits(groups);
    placeFlakes(p, field, tileW, tileH, flakes, rng);

    const FlakeRaster raster = rasterizeFlakes(p, flakes, fw, fh, fpitch);
    m_flakeCount = countVisibleFlakes(raster, flakes.size());
    PixelFlakeLists lists = listPixelFlakes(p, flakes, raster, fw, fh, fpitch);
    m_pixelStart = std::move(lists.start);
    m_normal = std::move(lists.normal);
    m_weight = std::move(lists.weight);
    m_kappa = std::move(lists.kappa);
    m_lobeNorm = std::move(lists.lobeNorm);
    m_cosCut = std::move(lists.cosCut);
    m_table = std::move(lists.table);
    m_uncovered = std::move(lists.uncovered);
    m_body = std::move(lists.body);
    m_surfaceNormal = surfaceNormals(p, seed, std::size_t(fw) * fh);
}

namespace {

void prepareTerms(const SynthParams& p, const std::vector<glm::vec3>& table, std::size_t rows, const glm::dvec3& wiIn,
                  const glm::dvec3& woIn, FlakeCoatingModel::Prepared& out);

}  // namespace

glm::dvec3 FlakeCoatingModel::evalPrepared(std::size_t pixel, const Prepared& prep) const {
    if (m_sub == 1) return evalSubPixel(pixel, prep);
    // The box average over the pixel's sub-pixels.
    const std::size_t fw = std::size_t(m_width) * m_sub;
    const std::size_t x0 = (pixel % std::size_t(m_width)) * m_sub, y0 = (pixel / std::size_t(m_width)) * m_sub;
    glm::dvec3 sum(0.0);
    for (int j = 0; j < m_sub; ++j)
        for (int i = 0; i < m_sub; ++i) sum += evalSubPixel((y0 + j) * fw + x0 + i, prep);
    return sum / double(m_sub * m_sub);
}

glm::dvec3 FlakeCoatingModel::evalSubPixel(std::size_t pixel, const Prepared& prep) const {
    if (!prep.valid) return glm::dvec3(0.0);
    glm::vec3 sum(0.f);
    const std::uint32_t end = m_pixelStart[pixel + 1];
    for (std::uint32_t k = m_pixelStart[pixel]; k < end; ++k) {
        const glm::vec3 m(m_normal[3 * k], m_normal[3 * k + 1], m_normal[3 * k + 2]);
        const float hm = glm::dot(prep.h, m);
        if (hm < m_cosCut[k]) continue;
        const float wim = glm::dot(prep.wi, m), wom = glm::dot(prep.wo, m);
        if (wim <= 0.f || wom <= 0.f) continue;
        // Shadowing by neighbouring flakes: a flake in a dense layer intercepts at most the light
        // falling on its own footprint; symmetric in ωi, ωo, so reciprocity holds.
        const float gShadow = std::min(1.f, prep.cosI * m.z / wim) * std::min(1.f, prep.cosO * m.z / wom);
        const float lobe = m_lobeNorm[k] * std::exp(m_kappa[k] * (hm - 1.f));
        sum += prep.reflectance[m_table[k]] * (m_weight[k] * lobe * gShadow);
    }
    // Inner BRDF: flakes (microfacet form, Walter et al. 2007 Eq. 20) + uncovered base + pearl body.
    const glm::dvec3 inner = glm::dvec3(sum) * double(prep.inv4cc) +
                             (double(m_uncovered[pixel]) * m_params.baseColor + glm::dvec3(m_body[pixel])) / kPi;
    // Top interface: the pixel's GGX lobe around its own mean surface normal n_p, D(h·n_p) / (n_p·z)
    // so that the projected area on the macroscopic surface stays normalized. Like a flake, the
    // tilted patch intercepts at most the light falling on its footprint (the same symmetric
    // shadowing bound as G_k of the flakes), which keeps each pixel's albedo at most 1 at grazing
    // incidence, where a patch facing the light would otherwise collect more than its share.
    const glm::dvec3 np(m_surfaceNormal[pixel]);
    const double hn = glm::dot(prep.hOut, np);
    const double win = glm::dot(prep.wiOut, np), won = glm::dot(prep.woOut, np);
    double top = 0.0;
    if (hn > 0.0 && win > 0.0 && won > 0.0) {
        const double d = hn * hn * (prep.alpha2 - 1.0) + 1.0;  // GGX, Walter et al. 2007 Eq. 33
        const double shadow = std::min(1.0, prep.wiOut.z * np.z / win) * std::min(1.0, prep.woOut.z * np.z / won);
        top = prep.topScale * prep.alpha2 / (kPi * d * d * np.z) * shadow;
    }
    return glm::dvec3(top) + prep.innerScale * inner;
}

glm::dvec3 FlakeCoatingModel::evalPixel(int x, int y, const glm::dvec3& wi, const glm::dvec3& wo) const {
    if (x < 0 || y < 0 || x >= m_width || y >= m_height)
        throw ValueError("evalPixel: pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") is outside the " +
                         std::to_string(m_width) + "x" + std::to_string(m_height) + " tile");
    Prepared prep;
    prepareTerms(m_params, m_reflectance, m_tableRows, wi, wo, prep);
    return evalPrepared(std::size_t(y) * m_width + x, prep);
}

Image FlakeCoatingModel::renderImage(const glm::dvec3& wi, const glm::dvec3& wo) const {
    Prepared prep;
    prepareTerms(m_params, m_reflectance, m_tableRows, wi, wo, prep);
    Image img(m_width, m_height, 3);
    float* out = img.data();
    const std::size_t n = std::size_t(m_width) * m_height;
    for (std::size_t i = 0; i < n; ++i) {
        const glm::dvec3 f = evalPrepared(i, prep);
        out[3 * i] = float(f.r);
        out[3 * i + 1] = float(f.g);
        out[3 * i + 2] = float(f.b);
    }
    return img;
}

Image FlakeCoatingModel::renderImage(const HalfDiff& hd) const {
    const DirectionPair d = fromHalfDiff(hd);
    return renderImage(d.wi, d.wo);
}

glm::dvec3 FlakeCoatingModel::meanRgb(const glm::dvec3& wi, const glm::dvec3& wo) const {
    Prepared prep;
    prepareTerms(m_params, m_reflectance, m_tableRows, wi, wo, prep);
    // Sums the float-rounded values in pixel order, exactly as Image::channelMeans would on the
    // rendered image, so that slices computed either way agree bit for bit.
    glm::dvec3 sum(0.0);
    const std::size_t n = std::size_t(m_width) * m_height;
    for (std::size_t i = 0; i < n; ++i) {
        const glm::dvec3 f = evalPrepared(i, prep);
        sum += glm::dvec3(double(float(f.r)), double(float(f.g)), double(float(f.b)));
    }
    return sum / double(n);
}

namespace {

void prepareTerms(const SynthParams& p, const std::vector<glm::vec3>& table, std::size_t rows, const glm::dvec3& wiIn,
                  const glm::dvec3& woIn, FlakeCoatingModel::Prepared& out) {
    out.valid = false;
    const double li = glm::length(wiIn), lo = glm::length(woIn);
    if (!(li > 0.0) || !(lo > 0.0)) return;
    const glm::dvec3 wi = wiIn / li, wo = woIn / lo;
    if (wi.z <= 0.0 || wo.z <= 0.0) return;
    out.valid = true;
    const double n = p.binderIndex;

    // Top interface: GGX microfacet reflection with dielectric Fresnel (Walter et al. 2007, Eq. 20);
    // the distribution term D depends on the pixel's surface normal (evalPrepared).
    const glm::dvec3 sum = wi + wo;
    const double sl = glm::length(sum);
    out.topScale = 0.0;
    out.alpha2 = p.glossRoughness * p.glossRoughness;
    out.wiOut = wi;
    out.woOut = wo;
    if (sl > 1e-12 && p.topReflection) {
        out.hOut = sum / sl;
        out.topScale = synth::fresnelDielectric(glm::dot(wi, out.hOut), n) * synth::ggxG1(wi.z, p.glossRoughness) *
                       synth::ggxG1(wo.z, p.glossRoughness) / (4.0 * wi.z * wo.z);
    }

    // Into and out of the binder (Snell), attenuated by Fresnel transmission; radiance is
    // compressed by n² inside and expanded again outside, the solid angles the other way, which
    // leaves T_i T_o / n² in front of the inner BRDF (Weidlich & Wilkie 2007, Sec. 4).
    const glm::dvec3 wii = synth::refractIntoBinder(wi, n), woi = synth::refractIntoBinder(wo, n);
    const double ti = 1.0 - synth::fresnelDielectric(wi.z, n), to = 1.0 - synth::fresnelDielectric(wo.z, n);
    // Beer–Lambert attenuation along the two paths through the binder.
    const glm::dvec3 att = glm::exp(-p.binderAbsorption * (1.0 / wii.z + 1.0 / woi.z));
    // The coat-free form (SynthParams::topReflection false) leaves T_i T_o to the renderer's coat.
    out.innerScale = att * ((p.topReflection ? ti * to : 1.0) / (n * n));

    const glm::dvec3 hi = glm::normalize(wii + woi);
    out.wi = glm::vec3(wii);
    out.wo = glm::vec3(woi);
    out.h = glm::vec3(hi);
    out.cosI = float(wii.z);
    out.cosO = float(woi.z);
    out.inv4cc = float(1.0 / (4.0 * wii.z * woi.z));

    // Flake reflectance at the inner difference angle θd' (cos θd' = ωi'·h'), interpolated.
    const double cd = std::clamp(glm::dot(wii, hi), 0.0, 1.0) * (kCos - 1);
    const int c0 = std::min(int(cd), kCos - 2);
    const float t = float(cd - c0);
    out.reflectance.resize(rows);
    for (std::size_t r = 0; r < rows; ++r)
        out.reflectance[r] = table[r * kCos + c0] * (1.f - t) + table[r * kCos + c0 + 1] * t;
}

}  // namespace

// ---- synthesis of the capture slices ----

void SynthOptions::validate() const {
    if (sizePx < 1 || sizePx > 4096)
        throw ValueError("synth option 'size' = " + std::to_string(sizePx) + " must be between 1 and 4096 pixels");
    if (!(pixelPitchUm > 0.0) || pixelPitchUm > 1000.0)
        throw ValueError("synth option 'pixelPitchUm' = " + std::to_string(pixelPitchUm) + " must be in (0, 1000]");
    grid.validate();
}

Coating synthesizeCoating(const SynthParams& p, const std::string& name, const SynthOptions& o) {
    p.validate();
    o.validate();
    const AngularGrid& g = o.grid;
    const FlakeCoatingModel model(p, o.sizePx, o.sizePx, o.pixelPitchUm, o.seed);

    Coating c;
    c.name = name;
    c.grid = g;
    c.tileWidthPx = o.sizePx;
    c.tileHeightPx = o.sizePx;
    c.pixelPitchUm = o.pixelPitchUm;
    c.topSurfaceReflection = p.topReflection;

    // Anisotropic slice: θd = 0 (retro-reflection), luminance of the spatial mean.
    AnisotropicSlice aniso;
    aniso.values.assign(g.nTheta_h() * g.nPhi_h(), 0.0);
    parallelFor(aniso.values.size(), [&](std::size_t i) {
        const std::size_t ih = i / g.nPhi_h(), ip = i % g.nPhi_h();
        const DirectionPair d = fromHalfDiff({g.theta_h[ih], g.phi_h[ip], 0.0, 0.0});
        const glm::dvec3 m = model.meanRgb(d.wi, d.wo);
        aniso.values[i] = luminance709(m.r, m.g, m.b);
    });
    const std::size_t starIndex = characteristicAzimuthIndex(g, aniso.values, o.azimuthRule);
    const double phiStar = g.phi_h[starIndex];

    // Characteristic slice at φ*.
    CharacteristicSlice ch;
    ch.phi_h = phiStar;
    ch.images.resize(g.nTheta_h() * g.nTheta_d());
    parallelFor(ch.images.size(), [&](std::size_t i) {
        const std::size_t ih = i / g.nTheta_d(), id = i % g.nTheta_d();
        ch.images[i] = model.renderImage(HalfDiff{g.theta_h[ih], phiStar, g.theta_d[id], g.phi_d});
    });

    if (o.full) {
        FullSet fs;
        fs.images.resize(g.nTheta_h() * g.nTheta_d() * g.nPhi_h());
        parallelFor(fs.images.size(), [&](std::size_t i) {
            const std::size_t ip = i % g.nPhi_h(), id = (i / g.nPhi_h()) % g.nTheta_d(),
                              ih = i / (g.nPhi_h() * g.nTheta_d());
            // The same evaluation as the characteristic slice: at φ* the images are identical.
            if (ip == starIndex) fs.images[i] = ch.images[g.charIndex(ih, id)];
            else fs.images[i] = model.renderImage(HalfDiff{g.theta_h[ih], g.phi_h[ip], g.theta_d[id], g.phi_d});
        });
        c.full = std::move(fs);
    }
    c.characteristic = std::move(ch);
    c.anisotropic = std::move(aniso);

    c.provenance = {{"generator", "anicoat synthetic flake coating"},
                    {"name", name},
                    {"seed", o.seed},
                    {"sizePx", o.sizePx},
                    {"pixelPitchUm", o.pixelPitchUm},
                    {"characteristicPhiHDeg", radToDeg(phiStar)},
                    {"phiStarRule", azimuthRuleName(o.azimuthRule)},
                    {"visibleFlakes", model.flakeCount()},
                    {"params", p.toJson()}};
    c.validate();
    return c;
}

}  // namespace anicoat
