#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/dataset/grid_json.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <nlohmann/json.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/atomic_file.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/util/json_limits.h"
#include "anicoat/core/util/parallel.h"

namespace anicoat {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormatTag = "anicoat-coating";
constexpr const char* kAnisotropicFile = "anisotropic.csv";
constexpr double kAngleTolDeg = 1e-6;

std::string formatDeg(double rad, const char* fmt) {
    char buf[64];
    std::snprintf(buf, sizeof buf, fmt, cleanDeg(rad));
    return buf;
}

json degArray(const std::vector<double>& rad) {
    json a = json::array();
    for (double v : rad) a.push_back(cleanDeg(v));
    return a;
}

json angleJson(const HalfDiff& hd) {
    return json{{"theta_h_deg", cleanDeg(hd.theta_h)},
                {"phi_h_deg", cleanDeg(hd.phi_h)},
                {"theta_d_deg", cleanDeg(hd.theta_d)},
                {"phi_d_deg", cleanDeg(hd.phi_d)}};
}

// --- loading -------------------------------------------------------------------------------------

// Field readers that name the path to the value ("grid.theta_h_deg[3]") in their FormatError.
const json& field(const json& obj, const char* key, const std::string& where) {
    if (!obj.is_object()) throw FormatError(jsonTypeMessage(where, "an object", obj));
    const auto it = obj.find(key);
    if (it == obj.end()) throw FormatError("field '" + (where.empty() ? "" : where + ".") + key + "' is missing");
    return *it;
}

std::string join(const std::string& where, const char* key) { return where.empty() ? key : where + "." + key; }

double number(const json& v, const std::string& name) {
    if (!v.is_number()) throw FormatError(jsonTypeMessage(name, "a number", v));
    const double d = v.get<double>();
    if (!std::isfinite(d)) throw FormatError("field '" + name + "' must be finite");
    return d;
}

double numberAt(const json& obj, const char* key, const std::string& where) {
    return number(field(obj, key, where), join(where, key));
}

// An integer field in [lo, hi], read without narrowing (3e9 is out of range, not negative).
long long integerAt(const json& obj, const char* key, const std::string& where, long long lo, long long hi) {
    const json& v = field(obj, key, where);
    const std::string name = join(where, key);
    if (!v.is_number_integer()) throw FormatError(jsonTypeMessage(name, "an integer", v));
    if (v.is_number_unsigned() ? v.get<unsigned long long>() > static_cast<unsigned long long>(hi)
                               : (v.get<long long>() < lo || v.get<long long>() > hi))
        throw FormatError("field '" + name + "' = " + v.dump() + " is outside [" + std::to_string(lo) + ", " +
                          std::to_string(hi) + "]");
    return v.get<long long>();
}

std::string stringAt(const json& obj, const char* key, const std::string& where) {
    const json& v = field(obj, key, where);
    if (!v.is_string()) throw FormatError(jsonTypeMessage(join(where, key), "a string", v));
    return v.get<std::string>();
}

std::vector<double> degAxis(const json& obj, const char* key, const std::string& where) {
    const json& a = field(obj, key, where);
    const std::string name = join(where, key);
    if (!a.is_array()) throw FormatError(jsonTypeMessage(name, "an array", a));
    if (a.size() > kMaxAxisSamples)
        throw FormatError("field '" + name + "' has " + std::to_string(a.size()) + " values, at most " +
                          std::to_string(kMaxAxisSamples));
    std::vector<double> v;
    for (std::size_t i = 0; i < a.size(); ++i)
        v.push_back(degToRad(number(a[i], name + "[" + std::to_string(i) + "]")));
    return v;
}

}  // namespace

json gridToJson(const AngularGrid& g) {
    return {{"theta_h_deg", degArray(g.theta_h)},
            {"theta_d_deg", degArray(g.theta_d)},
            {"phi_h_deg", degArray(g.phi_h)},
            {"phi_d_deg", cleanDeg(g.phi_d)}};
}

AngularGrid gridFromJson(const json& j, const std::string& where) {
    AngularGrid g;  // each reader checks that j is an object first
    g.theta_h = degAxis(j, "theta_h_deg", where);
    g.theta_d = degAxis(j, "theta_d_deg", where);
    g.phi_h = degAxis(j, "phi_h_deg", where);
    g.phi_d = degToRad(numberAt(j, "phi_d_deg", where));
    return g;
}

namespace {

class Reader {
public:
    Reader(const fs::path& dir, const LoadOptions& options) : m_dir(dir), m_options(options) {}

    std::vector<DatasetIssue> run(Coating* out);

private:
    struct ImageSlot {
        fs::path relative;
        Image* target;
    };

    void add(DatasetProblem p, const fs::path& file, const std::string& msg) {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_issues.push_back({p, file, file.string() + ": " + msg});
    }

    bool parseManifest(Coating& c, json& manifest);
    bool safeRelative(const std::string& rel, fs::path& resolved);
    void parseImageList(const json& list, const char* what, Coating& c, std::vector<Image>& images, bool full,
                        std::vector<HalfDiff>* actual);
    void readAnisotropic(Coating& c);
    void readImages();
    void findExtraFiles();

    fs::path m_dir;
    LoadOptions m_options;
    fs::path m_manifestPath;
    std::vector<DatasetIssue> m_issues;
    std::vector<ImageSlot> m_slots;
    std::set<std::string> m_listed;
    int m_tileW = 0, m_tileH = 0;
    std::mutex m_mutex;
};

bool Reader::safeRelative(const std::string& rel, fs::path& resolved) {
    const fs::path p(rel);
    bool bad = rel.empty() || p.is_absolute() || p.has_root_name() || p.has_root_directory();
    for (const auto& part : p)
        if (part == "..") bad = true;
    if (!bad) {
        std::error_code ec;
        const fs::path canonDir = fs::weakly_canonical(m_dir, ec);
        const fs::path canonFile = fs::weakly_canonical(m_dir / p, ec);
        const std::string d = canonDir.string() + "/";
        if (canonFile.string().rfind(d, 0) != 0) bad = true;  // a symbolic link leads out
    }
    if (bad) {
        add(DatasetProblem::UnsafePath, m_manifestPath, "file path '" + rel + "' leaves the coating folder");
        return false;
    }
    resolved = p.lexically_normal();
    return true;
}

bool Reader::parseManifest(Coating& c, json& m) {
    m_manifestPath = m_dir / kManifestName;
    if (!fs::is_regular_file(m_manifestPath)) {
        add(DatasetProblem::MissingManifest, m_manifestPath, "missing: a coating folder needs a coating.json manifest");
        return false;
    }
    std::string text;
    try {
        text = readFileBounded(m_manifestPath);
    } catch (const IoError&) {
        add(DatasetProblem::UnreadableFile, m_manifestPath, "cannot be read (or is larger than 256 MiB)");
        return false;
    }
    try {
        // Depth-limited: a provenance nested 150,000 arrays deep must not reach the recursive parser.
        checkJsonDepth(text, "", kMaxJsonDepth);
        m = json::parse(text);
    } catch (const FormatError& e) {
        add(DatasetProblem::BadManifest, m_manifestPath, e.what());
        return false;
    } catch (const json::exception& e) {
        add(DatasetProblem::BadManifest, m_manifestPath, std::string("is not valid JSON: ") + e.what());
        return false;
    }
    try {
        if (!m.is_object() || !m.contains("format") || m["format"] != kFormatTag) {
            add(DatasetProblem::BadManifest, m_manifestPath,
                std::string("field 'format' must be \"") + kFormatTag + "\"");
            return false;
        }
        if (!m.contains("format_version") || !m["format_version"].is_number_integer()) {
            add(DatasetProblem::BadManifest, m_manifestPath, "field 'format_version' is missing or not an integer");
            return false;
        }
        const long long version = integerAt(m, "format_version", "", -1000000, 1000000);
        if (version != kDatasetFormatVersion) {
            add(DatasetProblem::UnknownVersion, m_manifestPath,
                "format_version " + std::to_string(version) + " is not supported (this anicoat reads version " +
                    std::to_string(kDatasetFormatVersion) + ")");
            return false;
        }
        c.name = m.contains("name") ? stringAt(m, "name", "") : std::string();
        c.grid = gridFromJson(field(m, "grid", ""), "grid");
        const json& t = field(m, "tile", "");
        c.tileWidthPx = m_tileW = static_cast<int>(integerAt(t, "width_px", "tile", 1, kMaxTileSidePx));
        c.tileHeightPx = m_tileH = static_cast<int>(integerAt(t, "height_px", "tile", 1, kMaxTileSidePx));
        c.pixelPitchUm = numberAt(t, "pixel_pitch_um", "tile");
        if (!(c.pixelPitchUm > 0.0)) {
            add(DatasetProblem::BadManifest, m_manifestPath, "field 'tile.pixel_pitch_um' must be positive");
            return false;
        }
        if (static_cast<long long>(m_tileW) * m_tileH > kMaxImagePixels) {
            add(DatasetProblem::BadManifest, m_manifestPath,
                "tile " + std::to_string(m_tileW) + "x" + std::to_string(m_tileH) + " exceeds " +
                    std::to_string(kMaxImagePixels) + " pixels");
            return false;
        }
        if (m.contains("color_space") && m["color_space"] != "linear-rec709")
            add(DatasetProblem::BadManifest, m_manifestPath,
                "color_space " + m["color_space"].dump() + " is not supported (linear-rec709)");
        if (m.contains("provenance")) c.provenance = m["provenance"];
        if (m.contains("top_surface_reflection")) {
            if (!m["top_surface_reflection"].is_boolean())
                throw FormatError("field 'top_surface_reflection' must be true or false");
            c.topSurfaceReflection = m["top_surface_reflection"].get<bool>();
        }
    } catch (const FormatError& e) {
        add(DatasetProblem::BadManifest, m_manifestPath, e.what());
        return false;
    } catch (const json::exception& e) {
        add(DatasetProblem::BadManifest, m_manifestPath, std::string("missing or mistyped field: ") + e.what());
        return false;
    }
    try {
        c.grid.validate();
    } catch (const ValueError& e) {
        add(DatasetProblem::BadGrid, m_manifestPath, e.what());
        return false;
    }
    return true;
}

void Reader::parseImageList(const json& list, const char* what, Coating& c, std::vector<Image>& images, bool full,
                            std::vector<HalfDiff>* actual) {
    const AngularGrid& g = c.grid;
    const std::size_t expected = g.nTheta_h() * g.nTheta_d() * (full ? g.nPhi_h() : 1);
    images.assign(expected, Image());
    std::vector<bool> seen(expected, false);
    std::vector<HalfDiff> act(expected);
    std::size_t withActual = 0;
    if (!list.is_array()) {
        add(DatasetProblem::BadManifest, m_manifestPath, std::string(what) + ".images must be an array");
        return;
    }
    if (list.size() != expected)
        add(DatasetProblem::GridMismatch, m_manifestPath,
            std::string(what) + " lists " + std::to_string(list.size()) + " images, the grid needs " +
                std::to_string(expected));
    const double charPhi = c.characteristic ? c.characteristic->phi_h : 0.0;
    for (std::size_t n = 0; n < list.size(); ++n) {
        const json& e = list[n];
        const std::string where = std::string(what) + ".images[" + std::to_string(n) + "]";
        try {
            const std::string rel = stringAt(e, "file", where);
            fs::path resolved;
            const bool safe = safeRelative(rel, resolved);
            if (safe) m_listed.insert(resolved.generic_string());
            const double th = degToRad(numberAt(e, "theta_h_deg", where));
            const double td = degToRad(numberAt(e, "theta_d_deg", where));
            const double ph = degToRad(numberAt(e, "phi_h_deg", where));
            const double pd = degToRad(numberAt(e, "phi_d_deg", where));
            const double tol = degToRad(kAngleTolDeg);
            const long ih = AngularGrid::findIndex(g.theta_h, th, tol);
            const long id = AngularGrid::findIndex(g.theta_d, td, tol);
            const long ip = full ? AngularGrid::findIndex(g.phi_h, ph, tol) : 0;
            const bool phiOk = full ? ip >= 0 : std::abs(azimuthDifference(ph, charPhi)) <= tol;
            if (ih < 0 || id < 0 || !phiOk || std::abs(azimuthDifference(pd, g.phi_d)) > tol) {
                add(DatasetProblem::GridMismatch, m_manifestPath,
                    std::string(what) + " image '" + rel + "' has angles (theta_h " + std::to_string(radToDeg(th)) +
                        ", theta_d " + std::to_string(radToDeg(td)) + ", phi_h " + std::to_string(radToDeg(ph)) +
                        ", phi_d " + std::to_string(radToDeg(pd)) + ") deg that are not on the grid");
                continue;
            }
            const std::size_t idx = full ? g.fullIndex(ih, id, ip) : g.charIndex(ih, id);
            if (seen[idx]) {
                add(DatasetProblem::GridMismatch, m_manifestPath,
                    std::string(what) + " image '" + rel + "' repeats the angles of another image");
                continue;
            }
            seen[idx] = true;
            if (e.contains("actual")) {
                const json& a = e["actual"];
                const std::string aw = where + ".actual";
                act[idx] = {degToRad(numberAt(a, "theta_h_deg", aw)), degToRad(numberAt(a, "phi_h_deg", aw)),
                            degToRad(numberAt(a, "theta_d_deg", aw)), degToRad(numberAt(a, "phi_d_deg", aw))};
                ++withActual;
            }
            if (!safe) continue;
            m_slots.push_back({resolved, &images[idx]});
        } catch (const FormatError& ex) {
            add(DatasetProblem::BadManifest, m_manifestPath, ex.what());
        } catch (const json::exception& ex) {
            add(DatasetProblem::BadManifest, m_manifestPath, where + " is missing or mistypes a field: " + ex.what());
        }
    }
    if (actual) {
        if (withActual == expected) *actual = act;
        else if (withActual != 0)
            add(DatasetProblem::BadManifest, m_manifestPath,
                std::string(what) + ": 'actual' angles are given for " + std::to_string(withActual) + " of " +
                    std::to_string(expected) + " images (all or none)");
    }
}

void Reader::readAnisotropic(Coating& c) {
    const fs::path rel(kAnisotropicFile);
    m_listed.insert(rel.generic_string());
    const fs::path path = m_dir / rel;
    if (!fs::is_regular_file(path)) {
        add(DatasetProblem::MissingFile, path, "missing: the manifest declares an anisotropic slice");
        return;
    }
    std::ifstream in(path);
    std::string line;
    if (!std::getline(in, line)) {
        add(DatasetProblem::UnreadableFile, path, "is empty");
        return;
    }
    const bool withActual = line.find("actual_theta_h_deg") != std::string::npos;
    if (line.rfind("theta_h_deg,phi_h_deg,theta_d_deg,phi_d_deg,brdf", 0) != 0) {
        add(DatasetProblem::BadManifest, path,
            "header must start with theta_h_deg,phi_h_deg,theta_d_deg,phi_d_deg,brdf");
        return;
    }
    const AngularGrid& g = c.grid;
    const std::size_t expected = g.nTheta_h() * g.nPhi_h();
    AnisotropicSlice slice;
    slice.values.assign(expected, 0.0);
    if (withActual) slice.actual.assign(expected, HalfDiff{});
    std::vector<bool> seen(expected, false);
    std::size_t lineNo = 1;
    const double tol = degToRad(kAngleTolDeg);
    while (std::getline(in, line)) {
        ++lineNo;
        if (line.empty()) continue;
        std::vector<double> f;
        std::stringstream ss(line);
        std::string cell;
        bool numeric = true;
        while (std::getline(ss, cell, ',')) {
            // Strict: the whole cell ("0.5abc" is not 0.5; trailing spaces and '\r' are fine).
            // NaN and infinities parse here and are reported as bad values below.
            while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\r')) cell.pop_back();
            char* end = nullptr;
            const double v = std::strtod(cell.c_str(), &end);
            if (cell.empty() || end != cell.c_str() + cell.size()) numeric = false;
            f.push_back(v);
        }
        const std::size_t need = withActual ? 9 : 5;
        if (!numeric || f.size() != need) {
            add(DatasetProblem::BadManifest, path,
                "line " + std::to_string(lineNo) + " is not " + std::to_string(need) + " comma-separated numbers ('" +
                    line.substr(0, 80) + "')");
            continue;
        }
        const long ih = AngularGrid::findIndex(g.theta_h, degToRad(f[0]), tol);
        const long ip = AngularGrid::findIndex(g.phi_h, degToRad(f[1]), tol);
        if (ih < 0 || ip < 0 || std::abs(f[2]) > kAngleTolDeg ||
            std::abs(azimuthDifference(degToRad(f[3]), g.phi_d)) > tol) {
            add(DatasetProblem::GridMismatch, path,
                "line " + std::to_string(lineNo) + ": angles are not on the grid (theta_d must be 0)");
            continue;
        }
        const std::size_t idx = g.anisoIndex(ih, ip);
        if (seen[idx]) {
            add(DatasetProblem::GridMismatch, path,
                "line " + std::to_string(lineNo) + " repeats an earlier (theta_h, phi_h)");
            continue;
        }
        seen[idx] = true;
        if (m_options.checkValues && (!std::isfinite(f[4]) || f[4] < 0.0)) {
            add(DatasetProblem::BadValue, path,
                "line " + std::to_string(lineNo) + ": BRDF value " + std::to_string(f[4]) +
                    " is negative, NaN or infinite");
            continue;
        }
        slice.values[idx] = f[4];
        if (withActual) slice.actual[idx] = {degToRad(f[5]), degToRad(f[6]), degToRad(f[7]), degToRad(f[8])};
    }
    const std::size_t count = static_cast<std::size_t>(std::count(seen.begin(), seen.end(), true));
    if (count != expected)
        add(DatasetProblem::GridMismatch, path,
            "holds " + std::to_string(count) + " of the " + std::to_string(expected) +
                " (theta_h, phi_h) values the grid needs");
    c.anisotropic = std::move(slice);
}

void Reader::readImages() {
    parallelFor(
        m_slots.size(),
        [&](std::size_t i) {
            const ImageSlot& s = m_slots[i];
            const fs::path path = m_dir / s.relative;
            if (!fs::is_regular_file(path)) {
                add(DatasetProblem::MissingFile, path, "missing: listed in coating.json");
                return;
            }
            // The header is checked against the tile size before any pixel is decoded: a small
            // compressed file claiming 14000 x 14000 pixels costs nothing.
            ImageHeader h;
            try {
                h = readImageHeader(path);
            } catch (const Error& e) {
                add(DatasetProblem::UnreadableFile, path, std::string("cannot be read as an image (") + e.what() + ")");
                return;
            }
            if (h.format != ImageFormat::Exr) {
                add(DatasetProblem::UnreadableFile, path,
                    std::string("is ") +
                        (h.format == ImageFormat::Unknown ? "not an image anicoat knows" : imageFormatName(h.format)) +
                        " by its content; coating tiles are OpenEXR");
                return;
            }
            if (h.width != m_tileW || h.height != m_tileH) {
                add(DatasetProblem::BadImageSize, path,
                    "is " + std::to_string(h.width) + "x" + std::to_string(h.height) + " pixels, the tile is " +
                        std::to_string(m_tileW) + "x" + std::to_string(m_tileH));
                return;
            }
            Image img;
            try {
                img = readImage(path, ImageExpectation{m_tileW, m_tileH, ImageFormat::Exr});
            } catch (const Error& e) {
                add(DatasetProblem::UnreadableFile, path, std::string("cannot be read as an image (") + e.what() + ")");
                return;
            }
            if (img.channels() != 3) {
                add(DatasetProblem::BadChannelCount, path,
                    "has " + std::to_string(img.channels()) + " channels, expected 3 (linear RGB)");
                return;
            }
            if (m_options.checkValues) {
                for (float v : img.values()) {
                    if (!std::isfinite(v) || v < 0.0f) {
                        add(DatasetProblem::BadValue, path,
                            std::string("holds a ") + (std::isfinite(v) ? "negative" : "NaN or infinite") +
                                " value; BRDF values are finite and non-negative");
                        return;
                    }
                }
            }
            *s.target = std::move(img);
        },
        4);
}

void Reader::findExtraFiles() {
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(m_dir, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec)) {
        if (it->is_directory()) continue;
        const fs::path rel = fs::relative(it->path(), m_dir, ec).lexically_normal();
        const std::string key = rel.generic_string();
        if (key == kManifestName || m_listed.count(key)) continue;
        if (it->is_symlink()) {
            std::error_code lec;
            const fs::path target = fs::weakly_canonical(it->path(), lec);
            const std::string d = fs::weakly_canonical(m_dir, lec).string() + "/";
            if (target.string().rfind(d, 0) != 0) {
                add(DatasetProblem::UnsafePath, it->path(),
                    "is a symbolic link that leaves the coating folder (to " + target.string() + ")");
                continue;
            }
        }
        add(DatasetProblem::ExtraFile, it->path(),
            "is not listed in coating.json (remove it or add it to the manifest)");
    }
}

std::vector<DatasetIssue> Reader::run(Coating* out) {
    Coating c;
    json m;
    if (!fs::is_directory(m_dir)) {
        add(DatasetProblem::MissingManifest, m_dir, "is not a folder");
        return m_issues;
    }
    if (!parseManifest(c, m)) return m_issues;
    try {
        if (m.contains("characteristic") && !m["characteristic"].is_null()) {
            const json& ch = m["characteristic"];
            c.characteristic = CharacteristicSlice{};
            c.characteristic->phi_h = degToRad(numberAt(ch, "phi_h_deg", "characteristic"));
            parseImageList(field(ch, "images", "characteristic"), "characteristic", c, c.characteristic->images, false,
                           &c.characteristic->actual);
        }
        if (m.contains("anisotropic") && !m["anisotropic"].is_null()) readAnisotropic(c);
        if (m.contains("full") && !m["full"].is_null()) {
            if (m_options.loadFull || out == nullptr) {
                c.full = FullSet{};
                parseImageList(field(m["full"], "images", "full"), "full", c, c.full->images, true, nullptr);
            } else {
                const json& list = field(m["full"], "images", "full");
                if (!list.is_array()) throw FormatError(jsonTypeMessage("full.images", "an array", list));
                for (std::size_t n = 0; n < list.size(); ++n) {
                    fs::path r;
                    if (safeRelative(stringAt(list[n], "file", "full.images[" + std::to_string(n) + "]"), r))
                        m_listed.insert(r.generic_string());
                }
            }
        }
    } catch (const FormatError& e) {
        add(DatasetProblem::BadManifest, m_manifestPath, e.what());
    } catch (const json::exception& e) {
        add(DatasetProblem::BadManifest, m_manifestPath, std::string("missing or mistyped field: ") + e.what());
    }
    if (!c.characteristic && !c.anisotropic && !c.full)
        add(DatasetProblem::BadManifest, m_manifestPath, "declares no slice (characteristic, anisotropic or full)");
    // Images are read in parallel: sort their problems by file so the report is stable.
    const std::size_t before = m_issues.size();
    readImages();
    std::sort(m_issues.begin() + static_cast<long>(before), m_issues.end(),
              [](const DatasetIssue& a, const DatasetIssue& b) { return a.file.string() < b.file.string(); });
    findExtraFiles();
    if (out) *out = std::move(c);
    return m_issues;
}

// --- saving --------------------------------------------------------------------------------------

// Leftovers of killed saves: ".NAME.saving-PID-..." (an unfinished or swapped-out folder) and
// ".NAME.old-PID-..." (the previous version, moved aside by the two-rename fallback). A dead
// writer's old version is moved back when `dir` is missing; the rest is removed.
void recoverAndClean(const fs::path& parent, const fs::path& dir) {
    const std::string name = dir.filename().string();
    std::error_code ec;
    if (!fs::exists(dir, ec)) {
        const std::string oldPrefix = "." + name + ".old-";
        for (auto it = fs::directory_iterator(parent, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
            const std::string n = it->path().filename().string();
            if (n.rfind(oldPrefix, 0) != 0 || !fs::is_regular_file(it->path() / kManifestName)) continue;
            const long pid = std::strtol(n.c_str() + oldPrefix.size(), nullptr, 10);
            if (pid <= 0 || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
            std::error_code rec;
            fs::rename(it->path(), dir, rec);
            if (!rec) {
                syncDirectory(parent);
                break;
            }
        }
    }
    removeStaleTemporaries(parent, "." + name + ".saving-");
    removeStaleTemporaries(parent, "." + name + ".old-");
}

// The folder that will hold `dir`, created when missing; refuses a `dir` that is something other
// than a coating folder or an empty one, and a parent it cannot write into.
fs::path prepareParent(const fs::path& dir) {
    std::error_code ec;
    if (fs::exists(dir) && !fs::is_regular_file(dir / kManifestName) && !fs::is_empty(dir, ec))
        throw IoError(dir.string() + ": exists and is not a coating folder; refusing to replace it");
    const fs::path parent = dir.parent_path().empty() ? fs::path(".") : dir.parent_path();
    fs::create_directories(parent, ec);
    if (ec) throw IoError(parent.string() + ": cannot create folder: " + ec.message());
    if (::access(parent.c_str(), W_OK) != 0)
        throw IoError(parent.string() + ": cannot write into this folder: " + std::strerror(errno));
    return parent;
}

// SaveOptions' two callbacks: the count of files written so far and the swap's steps.
class SaveProgress {
public:
    explicit SaveProgress(const SaveOptions& options) : m_options(options) {}
    void fileDone() {
        ++m_written;
        if (m_options.onFileWritten) m_options.onFileWritten(m_written);
    }
    void step(const char* name) const {
        if (m_options.onSwapStep) m_options.onSwapStep(name);
    }

private:
    const SaveOptions& m_options;
    std::size_t m_written = 0;
};

void createFolder(const fs::path& folder) {
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) throw IoError(folder.string() + ": cannot create folder: " + ec.message());
}

// The manifest's fields other than the slices (which saveSlices fills in).
json manifestHead(const Coating& coating) {
    json m;
    m["format"] = kFormatTag;
    m["format_version"] = kDatasetFormatVersion;
    m["name"] = coating.name;
    m["grid"] = gridToJson(coating.grid);
    m["tile"] = {{"width_px", coating.tileWidthPx},
                 {"height_px", coating.tileHeightPx},
                 {"pixel_pitch_um", coating.pixelPitchUm}};
    m["color_space"] = "linear-rec709";
    m["values"] = "brdf_per_sr_without_cosine";
    m["provenance"] = coating.provenance.json();
    if (coating.topSurfaceReflection) m["top_surface_reflection"] = *coating.topSurfaceReflection;
    return m;
}

// One EXR per (theta_h, theta_d) under characteristic/; returns the manifest's entry.
json saveCharacteristic(const CharacteristicSlice& ch, const AngularGrid& g, const fs::path& tmp,
                        SaveProgress& progress) {
    createFolder(tmp / "characteristic");
    json list = json::array();
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < g.nTheta_d(); ++id) {
            const std::size_t idx = g.charIndex(ih, id);
            const std::string rel = characteristicFileName(g.theta_h[ih], g.theta_d[id]);
            writeExr(tmp / rel, ch.images[idx], PixelStorage::Half, WriteMode::Staged);
            progress.fileDone();
            json e = angleJson({g.theta_h[ih], ch.phi_h, g.theta_d[id], g.phi_d});
            e["file"] = rel;
            if (!ch.actual.empty()) e["actual"] = angleJson(ch.actual[idx]);
            list.push_back(e);
        }
    return {{"phi_h_deg", cleanDeg(ch.phi_h)}, {"images", list}};
}

// The anisotropic slice's values as one CSV; returns the manifest's entry.
json saveAnisotropic(const AnisotropicSlice& an, const AngularGrid& g, const fs::path& tmp, SaveProgress& progress) {
    std::ostringstream out;
    out << "theta_h_deg,phi_h_deg,theta_d_deg,phi_d_deg,brdf";
    if (!an.actual.empty()) out << ",actual_theta_h_deg,actual_phi_h_deg,actual_theta_d_deg,actual_phi_d_deg";
    out << "\n";
    char buf[256];
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip) {
            const std::size_t idx = g.anisoIndex(ih, ip);
            // %.17g: doubles survive the text round trip bit-exactly.
            std::snprintf(buf, sizeof buf, "%.12g,%.12g,0,%.12g,%.17g", cleanDeg(g.theta_h[ih]), cleanDeg(g.phi_h[ip]),
                          cleanDeg(g.phi_d), an.values[idx]);
            out << buf;
            if (!an.actual.empty()) {
                const HalfDiff& a = an.actual[idx];
                std::snprintf(buf, sizeof buf, ",%.12g,%.12g,%.12g,%.12g", cleanDeg(a.theta_h), cleanDeg(a.phi_h),
                              cleanDeg(a.theta_d), cleanDeg(a.phi_d));
                out << buf;
            }
            out << "\n";
        }
    writeFileAtomic(tmp / kAnisotropicFile, out.str(), WriteMode::Staged);
    progress.fileDone();
    return {{"file", kAnisotropicFile}};
}

// One EXR per cell of the full grid under full/, written in parallel; returns the manifest's entry.
json saveFull(const FullSet& full, const AngularGrid& g, const fs::path& tmp, SaveProgress& progress) {
    createFolder(tmp / "full");
    json list = json::array();
    std::vector<std::string> names(full.images.size());
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < g.nTheta_d(); ++id)
            for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip) {
                const std::size_t idx = g.fullIndex(ih, id, ip);
                names[idx] = fullFileName(g.theta_h[ih], g.theta_d[id], g.phi_h[ip]);
                json e = angleJson({g.theta_h[ih], g.phi_h[ip], g.theta_d[id], g.phi_d});
                e["file"] = names[idx];
                list.push_back(e);
            }
    std::mutex doneMutex;
    parallelFor(
        names.size(),
        [&](std::size_t i) {
            writeExr(tmp / names[i], full.images[i], PixelStorage::Half, WriteMode::Staged);
            std::lock_guard<std::mutex> lock(doneMutex);
            progress.fileDone();
        },
        8);
    return {{"images", list}};
}

// Every file of the coating into the staging folder `tmp`, the manifest last, then flushed.
void writeStagingFolder(const Coating& coating, const fs::path& tmp, SaveProgress& progress) {
    createFolder(tmp);
    json m = manifestHead(coating);
    m["characteristic"] = nullptr;
    m["anisotropic"] = nullptr;
    m["full"] = nullptr;
    if (coating.characteristic)
        m["characteristic"] = saveCharacteristic(*coating.characteristic, coating.grid, tmp, progress);
    if (coating.anisotropic) m["anisotropic"] = saveAnisotropic(*coating.anisotropic, coating.grid, tmp, progress);
    if (coating.full) m["full"] = saveFull(*coating.full, coating.grid, tmp, progress);
    // The manifest goes last: a folder without it is never taken for a coating. The staging
    // folder's files are written without an fsync each; one syncfs flushes them all before
    // the folder is swapped into place.
    const fs::path manifest = tmp / kManifestName;
    writeFileAtomic(manifest, m.dump(1) + "\n", WriteMode::Staged);
    syncFileSystem(tmp);
    syncDirectory(tmp);
    progress.fileDone();
}

// The staged folder `tmp` takes the place of `dir`: one atomic exchange where the file system
// has it, else old -> aside, new -> place, then the old one is dropped. `tmp` is gone afterwards.
void swapIntoPlace(const fs::path& tmp, const fs::path& dir, const fs::path& parent, bool forceTwoRenames,
                   const SaveProgress& progress) {
    std::error_code ec;
    const bool hadOld = fs::exists(dir);
    try {
        // One atomic exchange: `dir` holds the old or the new folder at every instant.
        if (hadOld && !forceTwoRenames) {
            progress.step("exchange");
            if (exchangePaths(tmp, dir)) {
                syncDirectory(parent);
                progress.step("exchanged");
                fs::remove_all(tmp, ec);  // now the previous version
                return;
            }
        }
    } catch (const IoError&) {
        fs::remove_all(tmp, ec);
        throw;
    }
    // Fallback: old -> aside, new -> place, then drop the old one.
    const fs::path aside = parent / ("." + dir.filename().string() + ".old-" + uniqueTempSuffix());
    if (hadOld) {
        progress.step("aside");
        fs::rename(dir, aside, ec);
        if (ec) {
            const std::string why = ec.message();
            fs::remove_all(tmp, ec);
            throw IoError(dir.string() + ": cannot move the previous coating aside: " + why);
        }
    }
    progress.step("place");
    fs::rename(tmp, dir, ec);
    if (ec) {
        const std::string why = ec.message();
        if (hadOld) fs::rename(aside, dir, ec);
        fs::remove_all(tmp, ec);
        throw IoError(dir.string() + ": cannot move the saved coating into place: " + why);
    }
    syncDirectory(parent);
    progress.step("placed");
    if (hadOld) fs::remove_all(aside, ec);
}

}  // namespace

std::string characteristicFileName(double theta_h, double theta_d) {
    return "characteristic/th" + formatDeg(theta_h, "%05.2f") + "_td" + formatDeg(theta_d, "%05.2f") + ".exr";
}

std::string fullFileName(double theta_h, double theta_d, double phi_h) {
    return "full/th" + formatDeg(theta_h, "%05.2f") + "_td" + formatDeg(theta_d, "%05.2f") + "_ph" +
           formatDeg(phi_h, "%06.2f") + ".exr";
}

std::vector<DatasetIssue> validateDataset(const fs::path& dir) {
    LoadOptions o;
    Reader r(dir, o);
    return r.run(nullptr);
}

Coating loadCoating(const fs::path& dir, const LoadOptions& options) {
    Reader r(dir, options);
    Coating c;
    const std::vector<DatasetIssue> issues = r.run(&c);
    if (!issues.empty()) {
        std::string msg = issues.front().message;
        if (issues.size() > 1)
            msg += " (and " + std::to_string(issues.size() - 1) + " more problems; run 'anicoat validate')";
        if (issues.front().problem == DatasetProblem::UnreadableFile) throw IoError(msg);
        throw FormatError(msg);
    }
    return c;
}

void saveCoating(const Coating& coating, const fs::path& dirIn, const SaveOptions& options) {
    coating.validate();
    const fs::path dir = dirIn.has_filename() ? dirIn : dirIn.parent_path();
    const fs::path parent = prepareParent(dir);
    recoverAndClean(parent, dir);
    const fs::path tmp = parent / ("." + dir.filename().string() + ".saving-" + uniqueTempSuffix());
    SaveProgress progress(options);
    std::error_code ec;
    try {
        writeStagingFolder(coating, tmp, progress);
    } catch (...) {
        fs::remove_all(tmp, ec);
        throw;
    }
    swapIntoPlace(tmp, dir, parent, options.forceTwoRenames, progress);
}

std::string describeCoating(const Coating& c) {
    std::ostringstream o;
    const AngularGrid& g = c.grid;
    auto range = [](const std::vector<double>& a) {
        std::ostringstream r;
        r << a.size() << " values, " << cleanDeg(a.front()) << ".." << cleanDeg(a.back()) << " deg";
        return r.str();
    };
    o << "name:            " << (c.name.empty() ? "(unnamed)" : c.name) << "\n";
    o << "grid theta_h:    " << range(g.theta_h) << "\n";
    o << "grid theta_d:    " << range(g.theta_d) << "\n";
    o << "grid phi_h:      " << range(g.phi_h) << "\n";
    o << "grid phi_d:      " << cleanDeg(g.phi_d) << " deg\n";
    o << "tile:            " << c.tileWidthPx << "x" << c.tileHeightPx << " px at " << c.pixelPitchUm << " um ("
      << c.tileSizeMm() << " mm)\n";
    auto imageRange = [](const std::vector<Image>& imgs, double& lo, double& hi, double& meanLo, double& meanHi) {
        lo = meanLo = 1e300;
        hi = meanHi = 0.0;
        for (const Image& im : imgs) {
            for (float v : im.values()) {
                lo = std::min(lo, double(v));
                hi = std::max(hi, double(v));
            }
            const double y = meanLuminance(im);
            meanLo = std::min(meanLo, y);
            meanHi = std::max(meanHi, y);
        }
    };
    if (c.characteristic) {
        double lo, hi, mlo, mhi;
        imageRange(c.characteristic->images, lo, hi, mlo, mhi);
        o << "characteristic:  " << c.characteristic->images.size()
          << " RGB images at phi_h = " << cleanDeg(c.characteristic->phi_h) << " deg; pixel BRDF " << lo << ".." << hi
          << " 1/sr; mean luminance " << mlo << ".." << mhi << " 1/sr\n";
    } else {
        o << "characteristic:  absent\n";
    }
    if (c.anisotropic) {
        const auto [mn, mx] = std::minmax_element(c.anisotropic->values.begin(), c.anisotropic->values.end());
        o << "anisotropic:     " << c.anisotropic->values.size() << " luminance values at theta_d = 0; BRDF " << *mn
          << ".." << *mx << " 1/sr\n";
    } else {
        o << "anisotropic:     absent\n";
    }
    if (c.full) {
        double lo, hi, mlo, mhi;
        imageRange(c.full->images, lo, hi, mlo, mhi);
        o << "full set:        " << c.full->images.size() << " RGB images; pixel BRDF " << lo << ".." << hi
          << " 1/sr; mean luminance " << mlo << ".." << mhi << " 1/sr\n";
    } else {
        o << "full set:        absent\n";
    }
    return o.str();
}

}  // namespace anicoat
