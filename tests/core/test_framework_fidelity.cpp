// Reconstruction fidelity beyond the paper: the shift table as a file, the φ* override and the
// phase-1 φ* rule, the internal-half-vector composition (on an analytic GGX + Lambert BRDF and on
// the aligned presets) and colour-true shifting. Figures are printed for docs/framework.md.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <string>
#include <tuple>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/framework/averaging.h"
#include "anicoat/core/framework/baselines.h"
#include "anicoat/core/framework/characteristic.h"
#include "anicoat/core/dataset/compare.h"
#include "anicoat/core/framework/composition.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/geometry/halfdiff.h"
#include "anicoat/core/framework/reconstruct.h"
#include "anicoat/core/framework/shift_table.h"
#include "anicoat/core/synth/synth.h"
#include "support/temp_dir.h"

using namespace anicoat;
namespace fs = std::filesystem;

namespace {

const Coating& synthCoating(const std::string& name, int sizePx, std::uint64_t seed, bool full,
                            AzimuthRule rule = kDefaultAzimuthRule) {
    static std::map<std::tuple<std::string, int, std::uint64_t, bool, AzimuthRule>, Coating> cache;
    const auto key = std::make_tuple(name, sizePx, seed, full, rule);
    auto it = cache.find(key);
    if (it == cache.end()) {
        SynthOptions o;
        o.sizePx = sizePx;
        o.seed = seed;
        o.full = full;
        o.azimuthRule = rule;
        it = cache.emplace(key, synthesizeCoating(synthPreset(name), name, o)).first;
    }
    return it->second;
}

const char* const kAligned[] = {"aligned-silver", "aligned-gold", "aligned-bronze-coarse",
                                "aligned-violet-interference"};

// Mean relative BRDF error per θd of a composed B against reference luminances (fullIndex), with
// compare.h's guard (1e-6 × the brightest reference).
std::vector<double> errorByThetaD(const AngularGrid& g, const std::vector<double>& b, const std::vector<double>& ref) {
    const double guard = 1e-6 * *std::max_element(ref.begin(), ref.end());
    std::vector<double> e(g.nTheta_d(), 0.0);
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < g.nTheta_d(); ++id)
            for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip) {
                const std::size_t i = g.fullIndex(ih, id, ip);
                e[id] += std::abs(b[i] - ref[i]) / std::max(ref[i], guard) / double(g.nTheta_h() * g.nPhi_h());
            }
    return e;
}

double mean(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / double(v.size()); }

// B_C of a reference taken at azimuth index k (what a characteristic slice captured there holds).
std::vector<double> subspace(const AngularGrid& g, const std::vector<double>& ref, std::size_t k) {
    std::vector<double> bc(g.nTheta_h() * g.nTheta_d());
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < g.nTheta_d(); ++id) bc[g.charIndex(ih, id)] = ref[g.fullIndex(ih, id, k)];
    return bc;
}

// Analytic anisotropic BRDF: an anisotropic GGX lobe (Walter et al. 2007; Heitz 2014's
// anisotropic Smith masking, Schlick Fresnel, F0 = 0.04) rotated to 30°, plus a Lambert floor.
double ggxLambert(const HalfDiff& hd) {
    const DirectionPair d = fromHalfDiff(hd);
    const glm::dvec3 h = glm::normalize(d.wi + d.wo);
    const double ax = 0.08, ay = 0.35, c = std::cos(0.5236), s = std::sin(0.5236);
    const double hx = c * h.x + s * h.y, hy = -s * h.x + c * h.y;
    const double t = hx * hx / (ax * ax) + hy * hy / (ay * ay) + h.z * h.z;
    const double D = 1.0 / (3.14159265358979323846 * ax * ay * t * t);
    auto lambda = [&](const glm::dvec3& w) {
        const double wx = c * w.x + s * w.y, wy = -s * w.x + c * w.y;
        return 0.5 * (-1.0 + std::sqrt(1.0 + (wx * wx * ax * ax + wy * wy * ay * ay) / (w.z * w.z)));
    };
    const double G = 1.0 / (1.0 + lambda(d.wi) + lambda(d.wo));
    const double F = 0.04 + 0.96 * std::pow(1.0 - glm::dot(d.wi, h), 5.0);
    return 0.5 / 3.14159265358979323846 + D * F * G / (4.0 * d.wi.z * d.wo.z);
}

struct Tabulated {
    AngularGrid g = AngularGrid::paperDefault();
    std::vector<double> ba, ref;
};

Tabulated tabulateGgx() {
    Tabulated t;
    const AngularGrid& g = t.g;
    t.ba.resize(g.nTheta_h() * g.nPhi_h());
    t.ref.resize(g.nTheta_h() * g.nTheta_d() * g.nPhi_h());
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip) {
            t.ba[g.anisoIndex(ih, ip)] = ggxLambert({g.theta_h[ih], g.phi_h[ip], 0.0, g.phi_d});
            for (std::size_t id = 0; id < g.nTheta_d(); ++id)
                t.ref[g.fullIndex(ih, id, ip)] = ggxLambert({g.theta_h[ih], g.phi_h[ip], g.theta_d[id], g.phi_d});
        }
    return t;
}

void printRow(const char* what, const std::vector<double>& e) {
    std::printf("  %-34s", what);
    for (double x : e) std::printf(" %.3f", x);
    std::printf("\n");
}

}  // namespace

TEST_CASE("the shift table file equals the in-memory table", "[framework][table]") {
    const Coating& c = synthCoating("aligned-gold", 24, 7, false);
    test::TempDir tmp("shift-table");
    const fs::path dir = tmp.path();
    for (bool colour : {false, true}) {
        Coating in = c;
        // One black φ* cell so that a row is guarded and the flag travels too.
        const std::size_t k = characteristicPhiIndex(in);
        in.anisotropic->values[in.grid.anisoIndex(17, k)] = 0.0;
        ReconstructOptions o;
        o.colourTrue = colour;
        ReconstructSummary s;
        reconstructCoating(in, o, &s);
        CHECK(s.guardedRows == 1);
        const fs::path file = dir / (colour ? "colour.csv" : "plain.csv");
        saveShiftTableCsv(s.table, file);
        const ShiftTable back = loadShiftTableCsv(file, in.grid);
        REQUIRE(back.size() == s.table.size());
        std::size_t same = 0, guarded = 0;
        for (std::size_t i = 0; i < back.size(); ++i) {
            const bool eq = back.source[i] == s.table.source[i] && back.scale[i] == s.table.scale[i] &&
                            (back.flags[i] & kShiftCapped) == (s.table.flags[i] & kShiftCapped) &&
                            (back.flags[i] & kShiftGuarded) == (s.table.flags[i] & kShiftGuarded) &&
                            (!colour || back.channelGain[i] == s.table.channelGain[i]);
            same += eq;
            guarded += (back.flags[i] & kShiftGuarded) != 0;
        }
        CHECK(same == back.size());
        CHECK(guarded == in.grid.nTheta_d() * in.grid.nPhi_h());
        CHECK(back.cappedCells == s.table.cappedCells);
        CHECK(back.channelGain.empty() == !colour);
    }
    // A damaged file names the line.
    {
        std::ofstream bad(dir / "bad.csv");
        bad << "cell,theta_h_index,theta_d_index,phi_h_index,source_theta_h_index,gain,capped,guarded\n0,0,0,0,x,1,0,"
               "0\n";
    }
    CHECK_THROWS_WITH(loadShiftTableCsv(dir / "bad.csv", c.grid), Catch::Contains("line 2"));
}

TEST_CASE("the phi* override (--phi-star) moves the exactly reproduced column to the chosen azimuth",
          "[framework][phistar]") {
    const Coating& c = synthCoating("aligned-gold", 24, 7, false);
    const AngularGrid& g = c.grid;
    const std::size_t recorded = characteristicPhiIndex(c);
    const std::size_t other = (recorded + 6) % g.nPhi_h();
    ReconstructOptions o;
    o.phiStarDeg = radToDeg(g.phi_h[other]);
    ReconstructSummary s;
    const Coating rec = reconstructCoating(c, o, &s);
    CHECK(s.phiStarIndex == other);
    CHECK(rec.provenance["reconstruction"]["phi_star_deg"].get<double>() == Approx(radToDeg(g.phi_h[other])));
    // Documented effect: B = B_C (so the images are the characteristic ones) at the override,
    // and B_A / B_A(φ*) is taken against the override's column.
    std::size_t exactAtOverride = 0, exactAtRecorded = 0;
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < g.nTheta_d(); ++id) {
            const Image& ch = c.characteristic->images[g.charIndex(ih, id)];
            exactAtOverride += rec.full->images[g.fullIndex(ih, id, other)] == ch;
            exactAtRecorded += rec.full->images[g.fullIndex(ih, id, recorded)] == ch;
        }
    CHECK(exactAtOverride == g.nTheta_h() * g.nTheta_d());
    CHECK(exactAtRecorded < g.nTheta_h() * g.nTheta_d() / 2);
    const auto bc = characteristicBrdf(c);
    const auto ba = anisotropicBrdf(c);
    const ShiftTable expect = buildShiftTable(g, bc, composeBrdf(g, bc, ba, other));
    CHECK(s.table.source == expect.source);
    CHECK(s.table.scale == expect.scale);
    o.phiStarDeg = 7.5;
    CHECK_THROWS_AS(reconstructCoating(c, o), ValueError);
}

TEST_CASE("the paper's composition is the default and unchanged", "[framework][composition]") {
    const Coating& c = synthCoating("aligned-violet-interference", 24, 7, false);
    const AngularGrid& g = c.grid;
    const auto bc = characteristicBrdf(c);
    const auto ba = anisotropicBrdf(c);
    const std::size_t k = characteristicPhiIndex(c);
    const auto b4 = composeBrdf(g, bc, ba, k);
    CompositionOptions paper;
    paper.rule = CompositionRule::Paper;
    CHECK(composeBrdf(g, bc, ba, k, paper) == b4);
    // Fig. 11 written out independently: B_C · (B_A / B_A(φ*)), the ratio first as before.
    std::size_t same = 0;
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < g.nTheta_d(); ++id)
            for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip)
                same += b4[g.fullIndex(ih, id, ip)] ==
                        bc[g.charIndex(ih, id)] * (ba[g.anisoIndex(ih, ip)] / ba[g.anisoIndex(ih, k)]);
    CHECK(same == b4.size());
    // The whole reconstruction by default = the pipeline of Sec. 6 step by step.
    const Coating rec = reconstructCoating(c);
    const FullSet manual = materializeShift(*c.characteristic, buildShiftTable(g, bc, b4));
    std::size_t sameImages = 0;
    for (std::size_t i = 0; i < manual.images.size(); ++i) sameImages += rec.full->images[i] == manual.images[i];
    CHECK(sameImages == manual.images.size());
    CHECK(rec.provenance["reconstruction"]["composition"] == "paper");
}

TEST_CASE("internal composition: B_C at phi*, B_A at theta_d = 0", "[framework][composition]") {
    const Tabulated t = tabulateGgx();
    const AngularGrid& g = t.g;
    const std::size_t k = characteristicAzimuthIndex(g, t.ba);
    const auto bc = subspace(g, t.ref, k);
    for (double n : {1.0, 1.5})
        for (bool floor : {false, true}) {
            CompositionOptions o;
            o.rule = CompositionRule::Internal;
            o.binderIndex = n;
            o.separateFloor = floor;
            const auto b = composeBrdf(g, bc, t.ba, k, o);
            double worstStar = 0.0, worstRetro = 0.0;
            for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih) {
                for (std::size_t id = 0; id < g.nTheta_d(); ++id)
                    worstStar = std::max(worstStar, std::abs(b[g.fullIndex(ih, id, k)] - bc[g.charIndex(ih, id)]));
                for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip) {
                    const double a = t.ba[g.anisoIndex(ih, ip)];
                    worstRetro = std::max(worstRetro, std::abs(b[g.fullIndex(ih, 0, ip)] - a) / a);
                }
            }
            INFO("n " << n << " floor " << floor);
            CHECK(worstStar == 0.0);
            CHECK(worstRetro < 1e-12);
        }
    CompositionOptions bad;
    bad.binderIndex = 0.5;
    CHECK_THROWS_AS(composeBrdf(g, bc, t.ba, k, bad), ValueError);
    CHECK_THROWS_AS(parseCompositionRule("ratio"), ValueError);
}

TEST_CASE("internal composition halves the large-theta_d error of an analytic GGX + Lambert BRDF",
          "[framework][composition]") {
    const Tabulated t = tabulateGgx();
    const AngularGrid& g = t.g;
    // Under both φ* rules: the paper's (the fixture's figures in docs/framework.md were first
    // taken there) and the default log-median one.
    for (AzimuthRule rule : {AzimuthRule::LogMean, AzimuthRule::LogMedian}) {
        const std::size_t k = characteristicAzimuthIndex(g, t.ba, rule);
        const auto bc = subspace(g, t.ref, k);
        CompositionOptions paperRule;
        paperRule.rule = CompositionRule::Paper;
        const auto paper = errorByThetaD(g, composeBrdf(g, bc, t.ba, k, paperRule), t.ref);
        CompositionOptions o;
        o.rule = CompositionRule::Internal;
        o.binderIndex = 1.0;  // the fixture has no binder: its lobe lives at the external half vector
        const auto own = errorByThetaD(g, composeBrdf(g, bc, t.ba, k, o), t.ref);
        o.binderIndex = kDefaultBinderIndex;
        const auto clear = errorByThetaD(g, composeBrdf(g, bc, t.ba, k, o), t.ref);
        std::printf("GGX + Lambert, phi* %.0f deg (%s rule), mean rel. BRDF error at theta_d 0/15/30/45/60:\n",
                    radToDeg(g.phi_h[k]), azimuthRuleName(rule));
        printRow("paper", paper);
        printRow("internal, n = 1 (the fixture's)", own);
        printRow("internal, n = 1.5 (default)", clear);
        for (std::size_t id = 0; id < g.nTheta_d(); ++id) {
            INFO(azimuthRuleName(rule) << ", theta_d index " << id);
            if (radToDeg(g.theta_d[id]) >= 45.0 - 1e-9) {
                CHECK(own[id] <= 0.5 * paper[id]);
                // The wrong binder index still helps; by 0.6× at the paper's φ*, less (0.61–0.68×)
                // at the better φ* where the paper's composition errs less.
                if (rule == AzimuthRule::LogMean) CHECK(clear[id] <= 0.6 * paper[id]);
                else CHECK(clear[id] < 0.75 * paper[id]);
            } else {
                CHECK(own[id] <= paper[id] + 1e-9);
            }
        }
    }
}

TEST_CASE("presets: the internal composition holds across theta_d; sparkle no worse", "[framework][presets][slow]") {
    // The characteristic slice at the paper's φ* (a highlight flank, where the paper's
    // composition errs most) and at the default log-median φ* (a plateau azimuth).
    for (AzimuthRule rule : {AzimuthRule::LogMean, AzimuthRule::LogMedian}) {
        std::printf(
            "aligned presets, 32 px, seed 7, %s phi*: mean rel. BRDF error of shift at theta_d 0/15/30/45/60, "
            "typical fidelity factor, fidelity in band\n",
            azimuthRuleName(rule));
        for (const char* name : kAligned) {
            const Coating& c = synthCoating(name, 32, 7, true, rule);
            const AngularGrid& g = c.grid;
            std::vector<double> err[2];
            double factor[2], band[2], low[2] = {0.0, 0.0};
            for (int v = 0; v < 2; ++v) {
                ReconstructOptions o;
                o.composition.rule = v == 0 ? CompositionRule::Paper : CompositionRule::Internal;
                const Coating rec = reconstructCoating(c, o);
                const ComparisonReport rep = compareSets(g, *rec.full, *c.full);
                err[v].assign(g.nTheta_d(), 0.0);
                for (const ImageComparison& m : rep.images)
                    err[v][m.id] += m.relativeBrdfError / double(g.nTheta_h() * g.nPhi_h());
                for (std::size_t id = 0; id < g.nTheta_d(); ++id)
                    if (radToDeg(g.theta_d[id]) < 45.0 - 1e-9) low[v] += err[v][id];
                factor[v] = rep.overall.typicalFidelityFactor;
                band[v] = rep.overall.fractionFidelityInBand;
            }
            std::printf(" %s (phi* %.0f deg)\n", name, radToDeg(c.characteristic->phi_h));
            printRow("paper", err[0]);
            printRow("internal", err[1]);
            std::printf("  typical fidelity factor paper %.2f internal %.2f, in band %.0f %% / %.0f %%\n", factor[0],
                        factor[1], 100 * band[0], 100 * band[1]);
            INFO(name << ", " << azimuthRuleName(rule) << " phi*");
            for (std::size_t id = 0; id < g.nTheta_d(); ++id) {
                INFO("theta_d index " << id);
                if (radToDeg(g.theta_d[id]) >= 45.0 - 1e-9) CHECK(err[1][id] <= 0.5 * err[0][id]);
                else if (rule == AzimuthRule::LogMean) CHECK(err[1][id] <= err[0][id] + 1e-9);
            }
            // At the log-median φ* one θd ≤ 30° cell is worse (aligned-bronze-coarse θd 15°: 0.029
            // against 0.026); over θd ≤ 30° the internal rule is lower on every preset.
            CHECK(low[1] <= low[0]);
            CHECK(factor[1] <= factor[0] * 1.02);
        }
    }
}

TEST_CASE("presets: colour-true shifting keeps the highlight's colour", "[framework][presets][slow]") {
    // The anisotropic highlight: θh 15–35° at φh 60–120°, all θd; chromaticity (r, g) of each
    // image's mean RGB against the reference's, mean Euclidean distance. (At 32 px, seed 7,
    // violet-interference's φ* is 90° itself, where every method reproduces the slice exactly,
    // hence the azimuth band around it.)
    for (const char* name : {"aligned-gold", "aligned-violet-interference"}) {
        const Coating& c = synthCoating(name, 32, 7, true);
        const AngularGrid& g = c.grid;
        const auto refRgb = fullBrdfRgb(c);
        auto chromaError = [&](const Coating& rec, double* redRec, double* redRef) {
            const auto rgb = fullBrdfRgb(rec);
            double e = 0.0, rr = 0.0, rf = 0.0;
            int n = 0;
            for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih) {
                const double th = radToDeg(g.theta_h[ih]);
                if (th < 15.0 - 1e-9 || th > 35.0 + 1e-9) continue;
                for (std::size_t id = 0; id < g.nTheta_d(); ++id)
                    for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip) {
                        const double ph = radToDeg(g.phi_h[ip]);
                        if (ph < 60.0 - 1e-9 || ph > 120.0 + 1e-9) continue;
                        const std::size_t i = g.fullIndex(ih, id, ip);
                        const auto& a = rgb[i];
                        const auto& b = refRgb[i];
                        const double sa = a[0] + a[1] + a[2], sb = b[0] + b[1] + b[2];
                        e += std::hypot(a[0] / sa - b[0] / sb, a[1] / sa - b[1] / sb);
                        rr += a[0] / sa;
                        rf += b[0] / sb;
                        ++n;
                    }
            }
            *redRec = rr / n;
            *redRef = rf / n;
            return e / n;
        };
        double errs[3], reds[3], redRef = 0.0;
        for (int v = 0; v < 3; ++v) {
            ReconstructOptions o;
            o.method = v == 2 ? RenderMode::Weighting : ReconstructMethod::Shift;
            o.colourTrue = v == 1;
            errs[v] = chromaError(reconstructCoating(c, o), &reds[v], &redRef);
        }
        std::printf(
            "%s highlight chromaticity error: shift %.4f, colour-true shift %.4f, weighting %.4f; red r "
            "%.3f / %.3f / %.3f, reference %.3f\n",
            name, errs[0], errs[1], errs[2], reds[0], reds[1], reds[2], redRef);
        INFO(name);
        CHECK(errs[1] <= errs[2] + 1e-4);
        CHECK(errs[1] < errs[0]);
        // Texture kept: colour-true changes only per-channel gains, the sources are the same.
        ReconstructSummary plain, colour;
        ReconstructOptions o;
        reconstructCoating(c, o, &plain);
        o.colourTrue = true;
        reconstructCoating(c, o, &colour);
        CHECK(plain.table.source == colour.table.source);
    }
}

TEST_CASE("presets: the log-median phi* rule picks a better phi* than the paper's", "[framework][presets][slow]") {
    // Every aligned preset × 3 seeds × 2 tile sizes: the full-set error of the composition with
    // the characteristic slice taken at each of the 24 azimuths (the shift's images have the
    // composed mean exactly when no cell is capped, so this is the shift's BRDF error).
    double rankLog = 0.0, rankRel = 0.0, errLog = 0.0, errRel = 0.0, errBest = 0.0;
    double intLog = 0.0, intMed = 0.0, intBest = 0.0, intWorst = 0.0, paperWorst = 0.0;
    int n = 0;
    std::printf(
        "phi* sensitivity (paper composition): preset size seed | best | log-mean rule deg, rank, error | "
        "log-median rule deg, rank, error\n");
    for (const char* name : kAligned)
        for (int size : {24, 32})
            for (std::uint64_t seed : {7u, 11u, 13u}) {
                const Coating& c = synthCoating(name, size, seed, true);
                const AngularGrid& g = c.grid;
                const auto ba = anisotropicBrdf(c);
                const auto ref = fullBrdf(c);
                std::vector<double> err(g.nPhi_h()), errInt(g.nPhi_h());
                CompositionOptions internal;
                internal.rule = CompositionRule::Internal;
                for (std::size_t k = 0; k < g.nPhi_h(); ++k) {
                    err[k] = mean(errorByThetaD(g, composeBrdf(g, subspace(g, ref, k), ba, k), ref));
                    errInt[k] = mean(errorByThetaD(g, composeBrdf(g, subspace(g, ref, k), ba, k, internal), ref));
                }
                auto rank = [&](std::size_t k) {
                    return 1 + std::count_if(err.begin(), err.end(), [&](double e) { return e < err[k]; });
                };
                const std::size_t kl = characteristicAzimuthIndex(g, ba, AzimuthRule::LogMean);
                const std::size_t kr = characteristicAzimuthIndex(g, ba, AzimuthRule::LogMedian);
                const double best = *std::min_element(err.begin(), err.end());
                std::printf("  %-28s %2d %2d | %.3f | %5.0f %2ld %.3f | %5.0f %2ld %.3f\n", name, size, int(seed), best,
                            radToDeg(g.phi_h[kl]), long(rank(kl)), err[kl], radToDeg(g.phi_h[kr]), long(rank(kr)),
                            err[kr]);
                rankLog += double(rank(kl));
                rankRel += double(rank(kr));
                errLog += err[kl];
                errRel += err[kr];
                errBest += best;
                intLog += errInt[kl];
                intMed += errInt[kr];
                intBest += *std::min_element(errInt.begin(), errInt.end());
                intWorst += *std::max_element(errInt.begin(), errInt.end());
                paperWorst += *std::max_element(err.begin(), err.end());
                ++n;
            }
    std::printf("  mean over %d: best %.3f; log-mean rank %.1f error %.3f; log-median rank %.1f error %.3f\n", n,
                errBest / n, rankLog / n, errLog / n, rankRel / n, errRel / n);
    std::printf(
        "  worst candidate %.3f; internal composition: best %.3f, worst %.3f, log-mean rule %.3f, log-median "
        "rule %.3f\n",
        paperWorst / n, intBest / n, intWorst / n, intLog / n, intMed / n);
    CHECK(errRel < 0.5 * errLog);
    CHECK(rankRel < rankLog);
}

TEST_CASE("grids agree within the format's 1e-6 deg, and the composition guard is near-absolute",
          "[framework][compare][composition]") {
    AngularGrid a = AngularGrid::paperDefault(), b = a;
    b.theta_d[1] = degToRad(14.999999999999998);
    CHECK(gridsAgree(a, b));
    b.theta_d[1] = degToRad(15.00001);
    CHECK_FALSE(gridsAgree(a, b));
    b = a;
    b.phi_h.pop_back();
    CHECK_FALSE(gridsAgree(a, b));
    // A φ* cell 10⁻⁶ of the slice maximum is data, not a hole: it is not guarded (the former
    // relative floor of 10⁻⁴ raised it); an exactly black one is.
    const AngularGrid g = AngularGrid::uniformDeg(3, 10.0, 2, 15.0, 4, 90.0, 90.0);
    std::vector<double> ba(g.nTheta_h() * g.nPhi_h(), 1.0);
    ba[g.anisoIndex(2, 1)] = 1e-6;
    CHECK(guardedCompositionRows(g, ba, 1) == 0);
    ba[g.anisoIndex(2, 1)] = 0.0;
    CHECK(guardedCompositionRows(g, ba, 1) == 1);
}

TEST_CASE("presets: the composition rules on every preset (the default's evidence)", "[framework][presets][slow]") {
    // Every preset, 32 px, seed 7, the default φ* rule: overall and per-θd error of the shift,
    // typical fidelity factor and share in band, paper against internal composition.
    std::printf(
        "composition rules, 32 px, seed 7: preset | rel. error paper / internal | theta_d 45-60 paper / "
        "internal | theta_d <= 30 paper / internal | typical fidelity factor paper / internal | in band\n");
    double worstIsoFactorRatio = 0.0;
    for (const SynthPresetInfo& p : synthPresets()) {
        const Coating& c = synthCoating(p.name, 32, 7, true);
        const AngularGrid& g = c.grid;
        double overall[2], high[2], low[2], factor[2], band[2];
        for (int v = 0; v < 2; ++v) {
            ReconstructOptions o;
            o.composition.rule = v == 0 ? CompositionRule::Paper : CompositionRule::Internal;
            const Coating rec = reconstructCoating(c, o);
            const ComparisonReport rep = compareSets(g, *rec.full, *c.full);
            std::vector<double> e(g.nTheta_d(), 0.0);
            for (const ImageComparison& m : rep.images)
                e[m.id] += m.relativeBrdfError / double(g.nTheta_h() * g.nPhi_h());
            overall[v] = mean(e);
            high[v] = low[v] = 0.0;
            int nh = 0, nl = 0;
            for (std::size_t id = 0; id < g.nTheta_d(); ++id)
                if (radToDeg(g.theta_d[id]) >= 45.0 - 1e-9) high[v] += e[id], ++nh;
                else low[v] += e[id], ++nl;
            high[v] /= nh;
            low[v] /= nl;
            factor[v] = rep.overall.typicalFidelityFactor;
            band[v] = rep.overall.fractionFidelityInBand;
        }
        std::printf("  %-28s | %.3f / %.3f | %.3f / %.3f | %.3f / %.3f | %.2f / %.2f | %.0f / %.0f %%\n",
                    p.name.c_str(), overall[0], overall[1], high[0], high[1], low[0], low[1], factor[0], factor[1],
                    100 * band[0], 100 * band[1]);
        INFO(p.name);
        if (p.aligned) {
            CHECK(high[1] <= 0.5 * high[0]);
            CHECK(low[1] <= low[0]);
            CHECK(factor[1] < factor[0]);
        } else {
            // Isotropic: the BRDF passes through under either rule.
            CHECK(overall[0] < 1e-3);
            CHECK(overall[1] < 1e-3);
            worstIsoFactorRatio = std::max(worstIsoFactorRatio, factor[1] / factor[0]);
        }
    }
    std::printf("  worst isotropic typical-fidelity-factor ratio internal / paper %.3f\n", worstIsoFactorRatio);
    // The decision (docs/framework.md §3): "sparkle fidelity no worse" does not hold on the
    // isotropic presets (the internal rule's ratios, a few 10⁻³ off 1, send more cells of the
    // paper's own-image rule to other θh images), so the paper's rule stays the default.
    CHECK(worstIsoFactorRatio > 1.0);
    CHECK(CompositionOptions{}.rule == CompositionRule::Paper);
}
