#include "anicoat/core/dataset/import.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <nlohmann/json.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/framework/characteristic.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/util/parallel.h"
#include "anicoat/core/util/parse_number.h"

namespace anicoat {

namespace fs = std::filesystem;

namespace {

struct Entry {
    fs::path file;
    double th, td, ph, pd;  // degrees
    std::string origin;     // "CSV line N" or "file name"
};

// Angles are matched on a 1e-3 degree lattice: measured CSVs often print 5.0000001.
long long key(double deg) { return std::llround(deg * 1000.0); }

bool isLdr(const fs::path& p) {
    std::string e = p.extension().string();
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
    return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".tif" || e == ".tiff" || e == ".bmp";
}

bool isImage(const fs::path& p) {
    std::string e = p.extension().string();
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
    return isLdr(p) || e == ".exr" || e == ".hdr";
}

std::vector<std::string> splitCsv(const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) {
        while (!c.empty() && (c.back() == '\r' || c.back() == ' ')) c.pop_back();
        while (!c.empty() && c.front() == ' ') c.erase(c.begin());
        cells.push_back(c);
    }
    return cells;
}

double parseNumber(const std::string& s, const std::string& where) {
    try {
        return parseDoubleStrict(s, where);
    } catch (const ValueError& e) {
        throw FormatError(e.what());
    }
}

// The CSV may only name files inside the image folder: no absolute path, no "..", no symbolic
// link that leads out.
fs::path confinedImagePath(const fs::path& dir, const std::string& name, const std::string& where) {
    const fs::path p(name);
    bool bad = name.empty() || p.is_absolute() || p.has_root_name() || p.has_root_directory();
    for (const auto& part : p)
        if (part == "..") bad = true;
    if (!bad) {
        std::error_code ec;
        const std::string d = fs::weakly_canonical(dir, ec).string() + "/";
        if (fs::weakly_canonical(dir / p, ec).string().rfind(d, 0) != 0) bad = true;
    }
    if (bad) throw FormatError(where + ": file '" + name + "' is outside the image folder " + dir.string());
    return dir / p.lexically_normal();
}

std::vector<Entry> entriesFromCsv(const ImportOptions& o) {
    const fs::path csv = *o.anglesCsv;
    std::ifstream in(csv);
    if (!in) throw IoError(csv.string() + ": cannot open the angles CSV");
    std::string line;
    if (!std::getline(in, line)) throw FormatError(csv.string() + ": is empty");
    const std::vector<std::string> header = splitCsv(line);
    std::map<std::string, std::size_t> col;
    for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
    for (const char* need : {"file", "theta_h_deg", "theta_d_deg"})
        if (!col.count(need))
            throw FormatError(csv.string() + ": header lacks the column '" + need +
                              "' (expected file,theta_h_deg,theta_d_deg,phi_h_deg[,phi_d_deg])");
    if (!col.count("phi_h_deg") && !o.phi_hDeg)
        throw FormatError(csv.string() + ": header lacks 'phi_h_deg' and no parameter 'phi_hDeg' was given");
    std::vector<Entry> out;
    std::size_t lineNo = 1;
    while (std::getline(in, line)) {
        ++lineNo;
        if (line.empty() || line[0] == '#') continue;
        const std::vector<std::string> c = splitCsv(line);
        const std::string where = csv.string() + " line " + std::to_string(lineNo);
        if (c.size() != header.size())
            throw FormatError(where + ": has " + std::to_string(c.size()) + " cells, the header " +
                              std::to_string(header.size()));
        Entry e;
        e.file = confinedImagePath(o.imagesDir, c[col["file"]], where);
        e.th = parseNumber(c[col["theta_h_deg"]], where + " theta_h_deg");
        e.td = parseNumber(c[col["theta_d_deg"]], where + " theta_d_deg");
        e.ph = col.count("phi_h_deg") ? parseNumber(c[col["phi_h_deg"]], where + " phi_h_deg") : *o.phi_hDeg;
        e.pd = col.count("phi_d_deg") ? parseNumber(c[col["phi_d_deg"]], where + " phi_d_deg") : o.phi_dDeg;
        e.origin = where;
        out.push_back(e);
    }
    return out;
}

std::vector<Entry> entriesFromNames(const ImportOptions& o) {
    std::vector<Entry> out;
    std::vector<fs::path> files;
    for (const auto& f : fs::directory_iterator(o.imagesDir))
        if (f.is_regular_file() && isImage(f.path())) files.push_back(f.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
        double th = 0, td = 0;
        std::optional<double> ph, pd;
        if (!anglesFromFileName(f.filename().string(), th, td, ph, pd))
            throw FormatError(f.string() +
                              ": the file name carries no angles (expected e.g. th05_td15_ph030.exr); "
                              "give an angles CSV (parameter 'anglesCsv')");
        if (!ph && !o.phi_hDeg)
            throw FormatError(f.string() + ": the file name has no phi_h and no parameter 'phi_hDeg' was given");
        out.push_back({f, th, td, ph ? *ph : *o.phi_hDeg, pd ? *pd : o.phi_dDeg, "file name"});
    }
    return out;
}

std::vector<double> axisFrom(const std::set<long long>& keys) {
    std::vector<double> v;
    for (long long k : keys) v.push_back(degToRad(double(k) / 1000.0));
    return v;
}

// ---- importCoating's steps, in the order it takes them ----

double wrapDeg360(double deg) { return std::fmod(std::fmod(deg, 360.0) + 360.0, 360.0); }

// The grid the entries' angles span (each axis the sorted distinct values, to 0.001°); one
// fixed φd.
AngularGrid gridOfEntries(const std::vector<Entry>& entries, const ImportOptions& o) {
    std::set<long long> thK, tdK, phK, pdK;
    for (const Entry& e : entries) {
        if (e.th < 0 || e.th >= 90 || e.td < 0 || e.td >= 90)
            throw FormatError(e.origin + " (" + e.file.string() + "): theta_h and theta_d must lie in [0, 90) deg");
        thK.insert(key(e.th));
        tdK.insert(key(e.td));
        phK.insert(key(wrapDeg360(e.ph)));
        pdK.insert(key(e.pd));
    }
    if (pdK.size() != 1)
        throw FormatError(o.imagesDir.string() + ": images use " + std::to_string(pdK.size()) +
                          " different phi_d values; a coating has one fixed phi_d");
    AngularGrid g;
    g.theta_h = axisFrom(thK);
    g.theta_d = axisFrom(tdK);
    g.phi_h = axisFrom(phK);
    g.phi_d = degToRad(double(*pdK.begin()) / 1000.0);
    return g;
}

// One image, cropped, linearized and scaled. The header is read first: size, crop and the
// pixel cap are checked before any pixel is decoded.
Image readTile(const Entry& e, const ImportOptions& o) {
    if (!fs::is_regular_file(e.file)) throw IoError(e.file.string() + ": missing (named by " + e.origin + ")");
    const ImageHeader hdr = readImageHeader(e.file);
    if (hdr.format == ImageFormat::Unknown)
        throw FormatError(e.file.string() +
                          ": is not an image anicoat knows by its content (EXR, HDR, PNG, JPEG, "
                          "TIFF, BMP)");
    if (hdr.channels < 3 && hdr.channels != 1)
        throw FormatError(e.file.string() + ": has " + std::to_string(hdr.channels) + " channels; need gray or RGB");
    long long x0 = 0, y0 = 0, w = hdr.width, h = hdr.height;
    if (o.crop) {
        x0 = (*o.crop)[0];
        y0 = (*o.crop)[1];
        w = (*o.crop)[2];
        h = (*o.crop)[3];
        // 64-bit sums: 2147483000 + 1000 must not wrap to a negative int and pass.
        if (x0 + w > hdr.width || y0 + h > hdr.height)
            throw FormatError(e.file.string() + ": the crop " + std::to_string(w) + "x" + std::to_string(h) + "+" +
                              std::to_string(x0) + "+" + std::to_string(y0) + " does not fit the " +
                              std::to_string(hdr.width) + "x" + std::to_string(hdr.height) + " image");
    }
    const Image src = readImage(e.file);
    Image img(static_cast<int>(w), static_cast<int>(h), 3);
    // By content, not by extension: integer pixels (PNG, JPEG, 8/16-bit TIFF) are display
    // (sRGB) encoded, floating-point pixels (EXR, HDR, float TIFF) are linear.
    const bool ldr = !hdr.floatingPoint && o.decodeSrgb;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int ch = 0; ch < 3; ++ch) {
                double v = src.at(static_cast<int>(x0 + x), static_cast<int>(y0 + y), src.channels() == 1 ? 0 : ch);
                if (!std::isfinite(v) || v < 0.0)
                    throw FormatError(e.file.string() + ": pixel (" + std::to_string(x0 + x) + ", " +
                                      std::to_string(y0 + y) + ") is negative, NaN or infinite");
                if (ldr) v = srgbDecode(v);
                img.at(x, y, ch) = static_cast<float>(v * o.scale);
            }
    return img;
}

// Every image (in parallel); all must have the first one's size.
std::vector<Image> readTiles(const std::vector<Entry>& entries, const ImportOptions& o) {
    std::vector<Image> images(entries.size());
    parallelFor(
        entries.size(), [&](std::size_t i) { images[i] = readTile(entries[i], o); }, 2);
    const int w = images.front().width(), h = images.front().height();
    for (std::size_t i = 0; i < images.size(); ++i)
        if (images[i].width() != w || images[i].height() != h)
            throw FormatError(entries[i].file.string() + ": is " + std::to_string(images[i].width()) + "x" +
                              std::to_string(images[i].height()) + ", the first image " +
                              entries.front().file.string() + " is " + std::to_string(w) + "x" + std::to_string(h));
    return images;
}

// Every image's cell on the grid (AngularGrid::fullIndex -> entry); a cell given twice is an error.
std::map<std::size_t, std::size_t> placeOnGrid(const std::vector<Entry>& entries, const AngularGrid& g) {
    auto indexOf = [&](const std::vector<double>& axis, double deg) {
        return static_cast<std::size_t>(AngularGrid::findIndex(axis, degToRad(double(key(deg)) / 1000.0), 1e-9));
    };
    std::map<std::size_t, std::size_t> byCell;
    for (std::size_t i = 0; i < entries.size(); ++i) {
        const Entry& e = entries[i];
        const std::size_t cell =
            g.fullIndex(indexOf(g.theta_h, e.th), indexOf(g.theta_d, e.td), indexOf(g.phi_h, wrapDeg360(e.ph)));
        if (byCell.count(cell))
            throw FormatError(e.origin + " (" + e.file.string() + "): gives the same angles as " +
                              entries[byCell[cell]].origin + " (" + entries[byCell[cell]].file.string() + ")");
        byCell[cell] = i;
    }
    return byCell;
}

// The anisotropic slice when every θh × φh cell at θd = 0 is there: each image's mean luminance.
std::optional<AnisotropicSlice> anisotropicSliceOf(const AngularGrid& g, const std::vector<Image>& images,
                                                   std::map<std::size_t, std::size_t>& byCell) {
    bool complete = true;
    for (std::size_t ih = 0; ih < g.nTheta_h() && complete; ++ih)
        for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip)
            if (!byCell.count(g.fullIndex(ih, 0, ip))) {
                complete = false;
                break;
            }
    complete = complete && g.theta_d.front() == 0.0;
    if (!complete) return std::nullopt;
    AnisotropicSlice an;
    an.values.resize(g.nTheta_h() * g.nPhi_h());
    for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
        for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip)
            an.values[g.anisoIndex(ih, ip)] = meanLuminance(images[byCell[g.fullIndex(ih, 0, ip)]]);
    return an;
}

// The characteristic azimuth: the one azimuth whose θh × θd set is complete, or, with a full
// set and an anisotropic slice, the one `rule` picks; none otherwise.
std::optional<std::size_t> characteristicAzimuthOf(const AngularGrid& g,
                                                   const std::map<std::size_t, std::size_t>& byCell, bool fullSet,
                                                   const std::optional<AnisotropicSlice>& anisotropic,
                                                   AzimuthRule rule) {
    std::vector<std::size_t> completePhi;
    for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip) {
        bool ok = true;
        for (std::size_t ih = 0; ih < g.nTheta_h() && ok; ++ih)
            for (std::size_t id = 0; id < g.nTheta_d() && ok; ++id) ok = byCell.count(g.fullIndex(ih, id, ip)) > 0;
        if (ok) completePhi.push_back(ip);
    }
    if (completePhi.size() == 1) return completePhi.front();
    if (fullSet && anisotropic) return characteristicAzimuthIndex(g, anisotropic->values, rule);
    return std::nullopt;
}

// Images left over (neither slice nor a full set) would be silently dropped: refuse.
void refuseLeftoverImages(const Coating& c, const std::vector<Entry>& entries,
                          const std::map<std::size_t, std::size_t>& byCell, std::optional<std::size_t> charPhi) {
    const AngularGrid& g = c.grid;
    for (auto& [cell, i] : byCell) {
        const std::size_t ip = cell % g.nPhi_h();
        const std::size_t id = (cell / g.nPhi_h()) % g.nTheta_d();
        const bool inAniso = c.anisotropic && id == 0;
        const bool inChar = charPhi && ip == *charPhi;
        if (!inAniso && !inChar)
            throw FormatError(entries[i].origin + " (" + entries[i].file.string() +
                              "): belongs to no complete slice (the other images of its azimuth are missing)");
    }
}

std::string describeImport(const Coating& c, std::size_t images) {
    const AngularGrid& g = c.grid;
    std::ostringstream d;
    d << images << " images on a " << g.nTheta_h() << " x " << g.nTheta_d() << " x " << g.nPhi_h() << " grid (phi_d "
      << radToDeg(g.phi_d) << " deg), tiles " << c.tileWidthPx << "x" << c.tileHeightPx
      << "; slices: " << (c.characteristic ? "characteristic " : "") << (c.anisotropic ? "anisotropic " : "")
      << (c.full ? "full" : "");
    return d.str();
}

}  // namespace

void ImportOptions::validate() const {
    if (imagesDir.empty()) throw ValueError("import: no image folder given");
    if (!fs::is_directory(imagesDir)) throw IoError(imagesDir.string() + ": is not a folder");
    if (!(pixelPitchUm > 0.0)) throw ValueError("import: parameter 'pixelPitchUm' must be positive");
    if (!(scale > 0.0) || !std::isfinite(scale))
        throw ValueError("import: parameter 'scale' must be positive and finite");
    if (crop && ((*crop)[2] <= 0 || (*crop)[3] <= 0 || (*crop)[0] < 0 || (*crop)[1] < 0))
        throw ValueError("import: parameter 'crop' needs x,y >= 0 and width,height > 0");
    if (crop && static_cast<long long>((*crop)[2]) * (*crop)[3] > kMaxImagePixels)
        throw ValueError("import: parameter 'crop' " + std::to_string((*crop)[2]) + "x" + std::to_string((*crop)[3]) +
                         " is larger than " + std::to_string(kMaxImagePixels) + " pixels");
}

bool anglesFromFileName(const std::string& name, double& th, double& td, std::optional<double>& ph,
                        std::optional<double>& pd) {
    static const std::regex reTh("th_?([0-9]+(\\.[0-9]+)?)", std::regex::icase);
    static const std::regex reTd("td_?([0-9]+(\\.[0-9]+)?)", std::regex::icase);
    static const std::regex rePh("ph_?([0-9]+(\\.[0-9]+)?)", std::regex::icase);
    static const std::regex rePd("pd_?([0-9]+(\\.[0-9]+)?)", std::regex::icase);
    std::smatch m;
    const std::string stem = fs::path(name).stem().string();
    if (!std::regex_search(stem, m, reTh)) return false;
    th = std::stod(m[1]);
    if (!std::regex_search(stem, m, reTd)) return false;
    td = std::stod(m[1]);
    ph.reset();
    pd.reset();
    if (std::regex_search(stem, m, rePh)) ph = std::stod(m[1]);
    if (std::regex_search(stem, m, rePd)) pd = std::stod(m[1]);
    return true;
}

Coating importCoating(const ImportOptions& o, ImportSummary* summary) {
    o.validate();
    const std::vector<Entry> entries = o.anglesCsv ? entriesFromCsv(o) : entriesFromNames(o);
    if (entries.empty()) throw FormatError(o.imagesDir.string() + ": no images to import");
    Coating c;
    c.name = o.name.empty() ? o.imagesDir.filename().string() : o.name;
    c.grid = gridOfEntries(entries, o);
    c.grid.validate();
    const AngularGrid& g = c.grid;
    c.pixelPitchUm = o.pixelPitchUm;

    const std::vector<Image> images = readTiles(entries, o);
    c.tileWidthPx = images.front().width();
    c.tileHeightPx = images.front().height();
    std::map<std::size_t, std::size_t> byCell = placeOnGrid(entries, g);
    const bool fullSet = byCell.size() == g.nTheta_h() * g.nTheta_d() * g.nPhi_h();
    c.anisotropic = anisotropicSliceOf(g, images, byCell);
    const std::optional<std::size_t> charPhi =
        characteristicAzimuthOf(g, byCell, fullSet, c.anisotropic, o.azimuthRule);
    if (charPhi) {
        CharacteristicSlice ch;
        ch.phi_h = g.phi_h[*charPhi];
        for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih)
            for (std::size_t id = 0; id < g.nTheta_d(); ++id)
                ch.images.push_back(images[byCell[g.fullIndex(ih, id, *charPhi)]]);
        c.characteristic = std::move(ch);
    }
    if (fullSet) {
        FullSet f;
        f.images.resize(byCell.size());
        for (auto& [cell, i] : byCell) f.images[cell] = images[i];
        c.full = std::move(f);
    }
    if (!c.characteristic && !c.anisotropic)
        throw FormatError(o.imagesDir.string() + ": the " + std::to_string(entries.size()) +
                          " images form neither a characteristic slice (all theta_h x theta_d at one phi_h) nor an "
                          "anisotropic slice (all theta_h x phi_h at theta_d = 0)");
    if (!fullSet) refuseLeftoverImages(c, entries, byCell, charPhi);
    c.provenance = {{"imported_from", fs::absolute(o.imagesDir).string()},
                    {"images", entries.size()},
                    {"scale", o.scale},
                    {"srgb_decoded", o.decodeSrgb}};
    c.validate();
    if (summary) {
        summary->images = entries.size();
        summary->characteristic = c.characteristic.has_value();
        summary->anisotropic = c.anisotropic.has_value();
        summary->full = c.full.has_value();
        summary->description = describeImport(c, entries.size());
    }
    return c;
}

}  // namespace anicoat
