// Framework speed at the paper's size: 2160 images of 150 × 150 RGB from 90 characteristic tiles.
// Targets (issue 4): materializing within 2× of a plain scaled copy of the same number of bytes,
// measured in this run; the shift table in under 1 ms (the paper's MATLAB took seconds).
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "anicoat/core/framework/averaging.h"
#include "anicoat/core/framework/composition.h"
#include "anicoat/core/dataset/compare.h"
#include "anicoat/core/framework/lowfreq.h"
#include "anicoat/core/util/parallel.h"
#include "anicoat/core/framework/shift_table.h"
#include "bench_util.h"

using namespace anicoat;

int main() {
    Coating c;
    c.name = "bench";
    c.grid = AngularGrid::paperDefault();
    const AngularGrid& g = c.grid;
    const int n = 150;
    CharacteristicSlice s;
    s.phi_h = g.phi_h[3];
    unsigned seed = 12345u;
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < g.nTheta_d(); ++id) {
            Image im(n, n, 3);
            const double level = 50.0 * std::exp(-0.25 * double(ih)) * (1.0 - 0.1 * double(id)) + 0.05;
            for (float& v : im.values()) {
                seed = seed * 1664525u + 1013904223u;
                v = float(level * (0.2 + 1.6 * double(seed >> 8) / double(1u << 24)));
            }
            s.images.push_back(im);
        }
    c.characteristic = s;
    const std::vector<double> bc = characteristicBrdf(c);
    std::vector<double> ba(g.nTheta_h() * g.nPhi_h());
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip)
            ba[g.anisoIndex(ih, ip)] =
                bc[g.charIndex(ih, 0)] * (1.0 + 2.0 * std::exp(-std::pow((g.phi_h[ip] - 1.0) / 0.4, 2.0)) * (ih > 2));
    const std::size_t phiStar = 3;

    std::vector<double> b;
    CompositionOptions paperCompose;
    paperCompose.rule = CompositionRule::Paper;
    const double composeMs = bench::medianMs(200, [&] { b = composeBrdf(g, bc, ba, phiStar, paperCompose); });
    ShiftTable t;
    const double tableMs = bench::medianMs(200, [&] { t = buildShiftTable(g, bc, b); });
    // Floor of the table: one pass reading every target and writing one entry per cell.
    std::vector<float> sink(b.size());
    const double passMs = bench::medianMs(200, [&] {
        for (std::size_t i = 0; i < b.size(); ++i) sink[i] = float(b[i] * 0.5);
    });

    const std::size_t perImage = std::size_t(n) * n * 3;
    std::vector<float> flat(t.size() * perImage);
    const double copyMs = bench::medianMs(5, [&] {
        for (std::size_t cell = 0; cell < t.size(); ++cell) {
            const float* in = s.images[(cell / g.nPhi_h())].data();
            float* o = flat.data() + cell * perImage;
            const float k = t.scale[cell];
            for (std::size_t i = 0; i < perImage; ++i) o[i] = k * in[i];
        }
    });
    // Median of `repeats` timed calls of make(); the previous result is released before each
    // call, untimed, so that neither side pays for freeing 556 MiB.
    auto timedFresh = [](int repeats, auto make) {
        std::vector<double> ms;
        decltype(make()) keep = make();  // warm-up
        for (int r = 0; r < repeats; ++r) {
            keep = {};
            const auto t0 = std::chrono::steady_clock::now();
            keep = make();
            ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        }
        std::sort(ms.begin(), ms.end());
        return ms[ms.size() / 2];
    };
    // The same copy into newly allocated buffers, one per image as an image set needs: the page
    // faults of new output memory included, as any producer of a new image set pays them.
    const double freshMs = timedFresh(5, [&] {
        std::vector<std::vector<float>> out(t.size());
        for (std::size_t cell = 0; cell < t.size(); ++cell) {
            const float* in = s.images[(cell / g.nPhi_h())].data();
            out[cell].resize(perImage);
            float* o = out[cell].data();
            const float k = t.scale[cell];
            for (std::size_t i = 0; i < perImage; ++i) o[i] = k * in[i];
        }
        return out;
    });
    const double matMs = timedFresh(5, [&] { return materializeShift(s, t); });
    FullSet reused = materializeShift(s, t);
    const double intoMs = bench::medianMs(5, [&] { materializeShiftInto(s, t, reused); });

    // Table + materialization into the existing set: the paper's composition and plain scale
    // against the internal composition with colour-true gains, alternating in the same run.
    const std::vector<std::array<double, 3>> bcRgb = characteristicBrdfRgb(c);
    CompositionOptions internal, paperRule;
    internal.rule = CompositionRule::Internal;
    paperRule.rule = CompositionRule::Paper;
    // Half-float tiles (util/half.h): the characteristic slice as half (12 MiB instead of 24),
    // materialized into the float set or into a half set (278 MiB instead of 556).
    const std::vector<HalfTile> halfSlice = toHalfTiles(s);
    std::vector<HalfTile> halfSet;
    FullSet reusedFromHalf = materializeShift(s, t);
    // Round by round (one call of each per round), so that load changes hit all alike.
    const std::vector<bench::RoundResult> paths = bench::roundsMs(
        9, {
               [&] {
                   const ShiftTable tp = buildShiftTable(g, bc, composeBrdf(g, bc, ba, phiStar, paperRule));
                   materializeShiftInto(s, tp, reused);
               },
               [&] {
                   ShiftTable tn = buildShiftTable(g, bc, composeBrdf(g, bc, ba, phiStar, internal));
                   colourTrueGains(tn, bcRgb);
                   materializeShiftInto(s, tn, reused);
               },
               [&] {
                   ShiftTable tn = buildShiftTable(g, bc, composeBrdf(g, bc, ba, phiStar, internal));
                   colourTrueGains(tn, bcRgb);
                   materializeShiftInto(halfSlice, tn, reusedFromHalf);
               },
               [&] {
                   ShiftTable tn = buildShiftTable(g, bc, composeBrdf(g, bc, ba, phiStar, internal));
                   colourTrueGains(tn, bcRgb);
                   materializeShiftInto(halfSlice, tn, halfSet);
               },
           });
    const double internalComposeMs = bench::medianMs(200, [&] { b = composeBrdf(g, bc, ba, phiStar, internal); });
    ShiftTable tc = buildShiftTable(g, bc, b);
    const double gainsMs = bench::medianMs(200, [&] { colourTrueGains(tc, bcRgb); });
    const double colourNewMs = timedFresh(5, [&] { return materializeShift(s, tc); });

    std::vector<Image> tiles(s.images.begin(), s.images.end());
    const double lowMs = bench::medianMs(3, [&] { removeLowFrequencies(tiles, 4); });
    const double mb = double(t.size() * perImage * sizeof(float)) / (1024.0 * 1024.0);

    std::printf("framework benchmark: grid 18x5x24, %d x %d RGB float tiles, %u worker threads\n", n, n, workerCount());
    std::printf("  %zu cells, %zu capped, output %.0f MiB\n", t.size(), t.cappedCells, mb);
    bench::report("composeBrdf (2160 cells)", composeMs, "one pass over 2160 cells", passMs);
    bench::report("buildShiftTable (2160 cells)", tableMs, "one pass over 2160 cells", passMs);
    bench::report("materializeShiftInto (existing set)", intoMs, "scaled copy, same bytes, 1 thread", copyMs);
    bench::report("materializeShift (new set)", matMs, "scaled copy into new buffers", freshMs);
    bench::report("materializeShift (new set)", matMs, "scaled copy, same bytes, 1 thread", copyMs);
    std::printf("  shift table under 1 ms: %s; materialize within 2x of the copy: existing set %s, new set %s\n",
                tableMs < 1.0 ? "yes" : "NO", intoMs < 2.0 * copyMs ? "yes" : "NO",
                matMs < 2.0 * freshMs ? "yes (vs new buffers)" : "NO");
    bench::report("composeBrdf internal (2160 cells)", internalComposeMs, "one pass over 2160 cells", passMs);
    bench::report("colourTrueGains (2160 cells)", gainsMs, "one pass over 2160 cells", passMs);
    bench::report("materializeShift colour-true (new set)", colourNewMs, "scaled copy into new buffers", freshMs);
    bench::report("materializeShift colour-true (new set)", colourNewMs, "scaled copy, same bytes, 1 thread", copyMs);
    bench::report("table + materializeShiftInto, paper", paths[0].medianMs, "scaled copy, same bytes, 1 thread",
                  copyMs);
    bench::report("table + materializeShiftInto, internal+colour", paths[1].medianMs, "paper path, same rounds",
                  paths[0].medianMs, paths[1].medianRatioToFirst);
    bench::report("table + materializeShiftInto, internal+colour", paths[1].medianMs,
                  "scaled copy, same bytes, 1 thread", copyMs);
    std::printf("  internal composition + colour-true within 1.2x of the paper's path (median round ratio %.2f): %s\n",
                paths[1].medianRatioToFirst, paths[1].medianRatioToFirst <= 1.2 ? "yes" : "NO");
    const char* halfNames[] = {"half tiles -> float set, internal+colour", "half tiles -> half set, internal+colour"};
    for (int h = 0; h < 2; ++h) {
        const bench::RoundResult& r = paths[2 + h];
        bench::report(halfNames[h], r.medianMs, "paper path, same rounds", paths[0].medianMs, r.medianRatioToFirst);
        bench::report(halfNames[h], r.medianMs, "scaled copy, same bytes, 1 thread", copyMs);
        bench::report(halfNames[h], r.medianMs, "scaled copy into new buffers", freshMs);
        std::printf("  %s within 1.2x of the paper's path (median round ratio %.2f): %s\n", halfNames[h],
                    r.medianRatioToFirst, r.medianRatioToFirst <= 1.2 ? "yes" : "NO");
    }
    std::printf("  memory: characteristic tiles %.1f MiB float, %.1f MiB half; set %.0f MiB float, %.0f MiB half\n",
                double(s.images.size() * perImage * sizeof(float)) / 1048576.0,
                double(s.images.size() * perImage * sizeof(Half)) / 1048576.0, mb,
                double(t.size() * perImage * sizeof(Half)) / 1048576.0);
    std::printf("  removeLowFrequencies, 90 tiles, cut-off 4: %.1f ms (%.2f ms per tile)\n", lowMs, lowMs / 90.0);
    return 0;
}
