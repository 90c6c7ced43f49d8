#include "anicoat/core/framework/shift_table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/framework/averaging.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/image.h"
#include "anicoat/core/util/parallel.h"

namespace anicoat {

void ShiftOptions::validate() const {
    if (!std::isfinite(maxGain) || maxGain < 1.0)
        throw ValueError("shift option maxGain = " + std::to_string(maxGain) + " must be finite and at least 1");
    if (!std::isfinite(ownGainTolerance) || ownGainTolerance < 1.0)
        throw ValueError("shift option ownGainTolerance = " + std::to_string(ownGainTolerance) +
                         " must be finite and at least 1");
}

namespace {

// Better candidate for "closest at or above": lower value, then nearer iT, then lower index.
bool closerAbove(double v, std::size_t i, double bestV, std::size_t bestI, std::size_t iT) {
    if (v != bestV) return v < bestV;
    const std::size_t d = i > iT ? i - iT : iT - i, bestD = bestI > iT ? bestI - iT : iT - bestI;
    if (d != bestD) return d < bestD;
    return i < bestI;
}

// Better candidate for "brightest": higher value, then nearer iT, then lower index.
bool brighter(double v, std::size_t i, double bestV, std::size_t bestI, std::size_t iT) {
    if (v != bestV) return v > bestV;
    const std::size_t d = i > iT ? i - iT : iT - i, bestD = bestI > iT ? bestI - iT : iT - bestI;
    if (d != bestD) return d < bestD;
    return i < bestI;
}

}  // namespace

ShiftTable buildShiftTable(const AngularGrid& grid, const std::vector<double>& bc, const std::vector<double>& b,
                           const ShiftOptions& options) {
    options.validate();
    const std::size_t nh = grid.nTheta_h(), nd = grid.nTheta_d(), np = grid.nPhi_h();
    checkBrdfValues(bc, nh * nd, "characteristic BRDF B_C");
    checkBrdfValues(b, nh * nd * np, "composed BRDF B");
    if (nh > std::numeric_limits<std::uint16_t>::max())
        throw ValueError("shift table: " + std::to_string(nh) + " theta_h values do not fit a 16-bit source index");

    ShiftTable t;
    t.grid = grid;
    t.source.assign(b.size(), 0);
    t.scale.assign(b.size(), 0.0f);
    t.flags.assign(b.size(), 0);

    std::vector<double> column(nh);
    for (std::size_t id = 0; id < nd; ++id) {
        for (std::size_t ih = 0; ih < nh; ++ih) column[ih] = bc[grid.charIndex(ih, id)];
        const bool columnBlack = *std::max_element(column.begin(), column.end()) <= 0.0;
        for (std::size_t ip = 0; ip < np; ++ip)
            for (std::size_t iT = 0; iT < nh; ++iT) {
                const std::size_t cell = grid.fullIndex(iT, id, ip);
                const double target = b[cell];
                if (columnBlack && target > 0.0)
                    throw ValueError("shift table: the characteristic slice is black at theta_d = " +
                                     std::to_string(radToDeg(grid.theta_d[id])) +
                                     " deg but the target at theta_h = " + std::to_string(radToDeg(grid.theta_h[iT])) +
                                     ", phi_h = " + std::to_string(radToDeg(grid.phi_h[ip])) + " deg is " +
                                     std::to_string(target));
                // Filip et al. 2021, Fig. 13, line 7: the candidates are all θh indices (Nearest)
                // or those below iT (the pseudocode's literal i_S < i_T); row 0 keeps its own.
                const std::size_t end = options.search == ShiftSearch::Nearest ? nh : std::max<std::size_t>(iT, 1);
                bool found = false;
                std::size_t above = 0, bright = 0;
                for (std::size_t i = 0; i < end; ++i) {
                    const double v = column[i];
                    if (v >= target && (!found || closerAbove(v, i, column[above], above, iT))) {
                        above = i;
                        found = true;
                    }
                    if (i == 0 || brighter(v, i, column[bright], bright, iT)) bright = i;
                }
                const double own = column[iT];
                const bool keepOwn = target > own && own > 0.0 && target <= options.ownGainTolerance * own;
                if (keepOwn) {
                    above = iT;
                    found = true;
                }
                const std::size_t iS = found ? above : bright;
                const double src = column[iS];
                double s;
                if (src > 0.0) {
                    s = target / src;  // Fig. 13, line 8
                } else {
                    s = target > 0.0 ? std::numeric_limits<double>::infinity() : 1.0;  // black source, black target
                }
                if (!found) {
                    ++t.cappedCells;
                    t.flags[cell] |= kShiftCapped;
                    if (s > options.maxGain) {
                        s = options.maxGain;
                        ++t.gainLimitedCells;
                        t.flags[cell] |= kShiftGainLimited;
                    }
                }
                t.source[cell] = static_cast<std::uint16_t>(iS);
                t.scale[cell] = static_cast<float>(s);
            }
    }
    return t;
}

namespace {

// Every cell of the table with its source tile and its factor per channel, s or, colour-true,
// s · g_c (Fig. 13, line 9): fullIndex = (ih · nθd + id) · nφh + ip, so the source's
// charIndex(iS, id) needs id. For the float and the half-float slices alike.
template <class Tile, class Write>
void forEachShiftCell(const std::vector<Tile>& slice, const ShiftTable& table, bool colour, Write write) {
    const AngularGrid& g = table.grid;
    const std::size_t np = g.nPhi_h();
    parallelFor(
        table.size(),
        [&](std::size_t cell) {
            const std::size_t id = (cell / np) % g.nTheta_d();
            const std::size_t iS = table.source[cell];
            ANICOAT_CHECK(iS < g.nTheta_h(), "shift table source index out of range");
            const float s = table.scale[cell];
            std::array<float, 3> k{s, s, s};
            if (colour)
                for (int c = 0; c < 3; ++c) k[c] = s * table.channelGain[cell][c];
            write(cell, slice[g.charIndex(iS, id)], k);
        },
        8);
}

}  // namespace

void materializeShiftInto(const CharacteristicSlice& slice, const ShiftTable& table, FullSet& out) {
    const AngularGrid& g = table.grid;
    const std::size_t expected = g.nTheta_h() * g.nTheta_d();
    if (slice.images.size() != expected)
        throw FormatError("shift: characteristic slice holds " + std::to_string(slice.images.size()) +
                          " images, the shift table's grid needs " + std::to_string(expected));
    if (table.source.size() != expected * g.nPhi_h() || table.scale.size() != table.source.size())
        throw FormatError("shift: table holds " + std::to_string(table.source.size()) + " cells, its grid needs " +
                          std::to_string(expected * g.nPhi_h()));
    for (const Image& im : slice.images)
        if (!im.sameShape(slice.images.front()) || im.empty())
            throw FormatError("shift: characteristic images differ in size or are empty");

    const bool colour = !table.channelGain.empty();
    if (colour && table.channelGain.size() != table.size())
        throw FormatError("shift: table holds " + std::to_string(table.channelGain.size()) + " colour gains for " +
                          std::to_string(table.size()) + " cells");
    if (colour && slice.images.front().channels() != 3)
        throw FormatError("shift: colour-true gains need RGB characteristic images");
    out.images.resize(table.size());
    forEachShiftCell(slice.images, table, colour,
                     [&](std::size_t cell, const Image& src, const std::array<float, 3>& k) {
                         Image& dst = out.images[cell];
                         if (colour) {
                             // Colour-true: one factor per channel, s · g_c (luminance s · Y(iS) kept).
                             if (!dst.sameShape(src)) dst = Image(src.width(), src.height(), 3);
                             const float* in = src.data();
                             float* o = dst.data();
                             const std::size_t n = src.values().size();
                             for (std::size_t i = 0; i + 2 < n; i += 3) {
                                 o[i] = k[0] * in[i];
                                 o[i + 1] = k[1] * in[i + 1];
                                 o[i + 2] = k[2] * in[i + 2];
                             }
                             return;
                         }
                         const float s = k[0];
                         if (dst.sameShape(src)) {
                             const float* in = src.data();
                             float* o = dst.data();
                             const std::size_t n = src.values().size();
                             for (std::size_t i = 0; i < n; ++i) o[i] = s * in[i];  // Fig. 13, line 9
                             return;
                         }
                         // Copy-construct, then scale in place: no zero fill of the new image, and the second
                         // pass runs on a tile that is still in cache (270 KiB at 150 × 150 RGB).
                         dst = src;
                         if (s != 1.0f) {
                             float* o = dst.data();
                             const std::size_t n = dst.values().size();
                             for (std::size_t i = 0; i < n; ++i) o[i] *= s;  // Fig. 13, line 9
                         }
                     });
}

HalfTile toHalfTile(const Image& image) {
    HalfTile t;
    t.width = image.width();
    t.height = image.height();
    t.channels = image.channels();
    t.values.resize(image.values().size());
    floatsToHalves(image.data(), t.values.size(), t.values.data());
    return t;
}

Image toImage(const HalfTile& tile) {
    Image im(tile.width, tile.height, tile.channels);
    halvesToFloats(tile.values.data(), tile.values.size(), im.data());
    return im;
}

std::vector<HalfTile> toHalfTiles(const CharacteristicSlice& slice) {
    std::vector<HalfTile> out(slice.images.size());
    parallelFor(out.size(), [&](std::size_t i) { out[i] = toHalfTile(slice.images[i]); });
    return out;
}

namespace {

// The checks of materializeShiftInto for half tiles; returns whether the table is colour-true.
bool checkHalfInputs(const std::vector<HalfTile>& slice, const ShiftTable& table) {
    const AngularGrid& g = table.grid;
    const std::size_t expected = g.nTheta_h() * g.nTheta_d();
    if (slice.size() != expected)
        throw FormatError("shift: characteristic slice holds " + std::to_string(slice.size()) +
                          " half tiles, the shift table's grid needs " + std::to_string(expected));
    if (table.source.size() != expected * g.nPhi_h() || table.scale.size() != table.source.size())
        throw FormatError("shift: table holds " + std::to_string(table.source.size()) + " cells, its grid needs " +
                          std::to_string(expected * g.nPhi_h()));
    for (const HalfTile& t : slice)
        if (!t.sameShape(slice.front()) || t.values.empty() ||
            t.values.size() != std::size_t(t.width) * t.height * t.channels)
            throw FormatError("shift: characteristic half tiles differ in size or are empty");
    const bool colour = !table.channelGain.empty();
    if (colour && table.channelGain.size() != table.size())
        throw FormatError("shift: table holds " + std::to_string(table.channelGain.size()) + " colour gains for " +
                          std::to_string(table.size()) + " cells");
    if (colour && slice.front().channels != 3)
        throw FormatError("shift: colour-true gains need RGB characteristic images");
    return colour;
}

}  // namespace

void materializeShiftInto(const std::vector<HalfTile>& slice, const ShiftTable& table, FullSet& out) {
    const bool colour = checkHalfInputs(slice, table);
    out.images.resize(table.size());
    forEachShiftCell(slice, table, colour, [&](std::size_t cell, const HalfTile& src, const std::array<float, 3>& k) {
        Image& dst = out.images[cell];
        if (dst.width() != src.width || dst.height() != src.height || dst.channels() != src.channels)
            dst = Image(src.width, src.height, src.channels);
        const std::size_t n = src.values.size();
        if (!colour) {
            scaleHalvesToFloats(src.values.data(), n, k[0], dst.data());
            return;
        }
        scaleHalvesRgbToFloats(src.values.data(), n, k.data(), dst.data());
    });
}

void materializeShiftInto(const std::vector<HalfTile>& slice, const ShiftTable& table, std::vector<HalfTile>& out) {
    const bool colour = checkHalfInputs(slice, table);
    out.resize(table.size());
    forEachShiftCell(slice, table, colour, [&](std::size_t cell, const HalfTile& src, const std::array<float, 3>& k) {
        HalfTile& dst = out[cell];
        if (!dst.sameShape(src) || dst.values.size() != src.values.size()) {
            dst.width = src.width;
            dst.height = src.height;
            dst.channels = src.channels;
            dst.values.resize(src.values.size());
        }
        const std::size_t n = src.values.size();
        if (!colour) {
            scaleHalves(src.values.data(), n, k[0], dst.values.data());
            return;
        }
        scaleHalvesRgb(src.values.data(), n, k.data(), dst.values.data());
    });
}

void markGuardedRows(ShiftTable& table, const std::vector<bool>& guardedRows) {
    const AngularGrid& g = table.grid;
    if (guardedRows.size() != g.nTheta_h())
        throw ValueError("shift table: " + std::to_string(guardedRows.size()) + " guarded-row entries for " +
                         std::to_string(g.nTheta_h()) + " theta_h values");
    if (table.flags.size() != table.size()) table.flags.assign(table.size(), 0);
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        if (guardedRows[ih])
            for (std::size_t id = 0; id < g.nTheta_d(); ++id)
                for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip) table.flags[g.fullIndex(ih, id, ip)] |= kShiftGuarded;
}

void colourTrueGains(ShiftTable& table, const std::vector<std::array<double, 3>>& bcRgb) {
    const AngularGrid& g = table.grid;
    if (bcRgb.size() != g.nTheta_h() * g.nTheta_d())
        throw ValueError("colour-true gains: " + std::to_string(bcRgb.size()) + " mean colours for " +
                         std::to_string(g.nTheta_h() * g.nTheta_d()) + " characteristic images");
    table.channelGain.assign(table.size(), {1.0f, 1.0f, 1.0f});
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < g.nTheta_d(); ++id)
            for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip) {
                const std::size_t cell = g.fullIndex(ih, id, ip);
                const std::size_t iS = table.source[cell];
                if (iS == ih) continue;  // own image: its colour is the composed colour already
                const auto& own = bcRgb[g.charIndex(ih, id)];
                const auto& src = bcRgb[g.charIndex(iS, id)];
                const double yo = luminance709(own[0], own[1], own[2]), ys = luminance709(src[0], src[1], src[2]);
                if (!(yo > 0.0) || !(ys > 0.0)) continue;
                std::array<float, 3> gc{1.0f, 1.0f, 1.0f};
                bool ok = true;
                for (int c = 0; c < 3; ++c) {
                    if (!(src[c] > 0.0)) {
                        ok = false;
                        break;
                    }
                    gc[c] = static_cast<float>((own[c] / yo) / (src[c] / ys));
                }
                if (ok) table.channelGain[cell] = gc;
            }
}

void saveShiftTableCsv(const ShiftTable& table, const std::filesystem::path& path) {
    namespace fs = std::filesystem;
    const AngularGrid& g = table.grid;
    const bool colour = !table.channelGain.empty();
    const fs::path tmp = path.string() + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw IoError(tmp.string() + ": cannot be opened for writing");
        out << "cell,theta_h_index,theta_d_index,phi_h_index,source_theta_h_index,gain,capped,guarded";
        if (colour) out << ",gain_r,gain_g,gain_b";
        out << "\n";
        char buf[160];
        for (std::size_t cell = 0; cell < table.size(); ++cell) {
            const std::size_t ip = cell % g.nPhi_h(), id = (cell / g.nPhi_h()) % g.nTheta_d(),
                              ih = cell / (g.nPhi_h() * g.nTheta_d());
            const std::uint8_t f = cell < table.flags.size() ? table.flags[cell] : 0;
            std::snprintf(buf, sizeof buf, "%zu,%zu,%zu,%zu,%u,%.9g,%d,%d", cell, ih, id, ip,
                          unsigned(table.source[cell]), double(table.scale[cell]), (f & kShiftCapped) ? 1 : 0,
                          (f & kShiftGuarded) ? 1 : 0);
            out << buf;
            if (colour) {
                const auto& gc = table.channelGain[cell];
                std::snprintf(buf, sizeof buf, ",%.9g,%.9g,%.9g", double(gc[0]), double(gc[1]), double(gc[2]));
                out << buf;
            }
            out << "\n";
        }
        out.flush();
        if (!out) throw IoError(tmp.string() + ": write failed");
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw IoError(path.string() + ": cannot be written (" + ec.message() + ")");
    }
}

ShiftTable loadShiftTableCsv(const std::filesystem::path& path, const AngularGrid& grid) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path.string() + ": cannot be opened");
    std::string line;
    if (!std::getline(in, line) || line.rfind("cell,theta_h_index,", 0) != 0)
        throw FormatError(path.string() + ": line 1 is not a shift table header");
    const bool colour = line.find(",gain_r,gain_g,gain_b") != std::string::npos;
    const std::size_t n = grid.nTheta_h() * grid.nTheta_d() * grid.nPhi_h();
    ShiftTable t;
    t.grid = grid;
    t.source.assign(n, 0);
    t.scale.assign(n, 0.0f);
    t.flags.assign(n, 0);
    if (colour) t.channelGain.assign(n, {1.0f, 1.0f, 1.0f});
    std::size_t row = 0;
    while (std::getline(in, line)) {
        if (line.empty()) continue;
        const std::string where = path.string() + ": line " + std::to_string(row + 2);
        std::istringstream ls(line);
        std::vector<std::string> f;
        for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
        if (f.size() != (colour ? 11u : 8u)) throw FormatError(where + " has " + std::to_string(f.size()) + " fields");
        try {
            const std::size_t cell = std::stoul(f[0]);
            if (cell != row || cell >= n)
                throw FormatError(where + ": field cell = " + f[0] + " out of order or range");
            const unsigned long src = std::stoul(f[4]);
            if (src >= grid.nTheta_h())
                throw FormatError(where + ": field source_theta_h_index = " + f[4] + " out of range");
            t.source[cell] = static_cast<std::uint16_t>(src);
            t.scale[cell] = std::stof(f[5]);
            t.flags[cell] = (f[6] == "1" ? kShiftCapped : 0) | (f[7] == "1" ? kShiftGuarded : 0);
            if (colour)
                for (int c = 0; c < 3; ++c) t.channelGain[cell][std::size_t(c)] = std::stof(f[8 + std::size_t(c)]);
        } catch (const std::logic_error&) {
            throw FormatError(where + ": a field is not a number");
        }
        if (t.flags[row] & kShiftCapped) ++t.cappedCells;
        ++row;
    }
    if (row != n)
        throw FormatError(path.string() + ": " + std::to_string(row) + " cells, the grid needs " + std::to_string(n));
    return t;
}

FullSet materializeShift(const CharacteristicSlice& slice, const ShiftTable& table) {
    FullSet out;
    materializeShiftInto(slice, table, out);
    return out;
}

}  // namespace anicoat
