#include "anicoat/core/model/aniso_model.h"

#include <algorithm>
#include <atomic>
#include <fstream>
#include <limits>
#include <sstream>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "anicoat/core/util/atomic_file.h"
#include "anicoat/core/framework/characteristic.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/util/json_limits.h"
#include "anicoat/core/plot/plot.h"

namespace anicoat {

namespace fs = std::filesystem;
using nlohmann::json;

// Bounds of the fitted parameters. Amplitudes are in remapped (natural-log) units: 30 covers a
// ratio of e^30 ≈ 10^13 to ρ_ref, far beyond any measured specular peak. Widths have a floor
// well below the 5° grid step (0.5° for the specular lobe, 1° otherwise) so that a fit can
// still describe a lobe narrower than one cell. The θh widths end at 90°. The φh widths end at
// 10^5°: with Δ wrapped to (−180°, 180°] a lobe at σφ = 360° still varies by 11.8% of its
// amplitude (Gaussian; 20% Cauchy), while at 10^5° the variation is below 4·10^-6 of it, i.e.
// the lobe is flat in φh (isotropic); the fit reaches that ceiling through κφ = 1/σφ²
// (evalAnisoModelPrecision). μθ2 stays on the hemisphere. w in 1/rad: −30 halves the decline
// term within 1.3°, +10 allows a mild rise towards grazing angles. The azimuths are periodic:
// the fit leaves them free and wraps them; validate() accepts [−360°, 720°].
const std::array<ParamBound, kAnisoParamCount> kAnisoBounds = {{
    {"a1", 0.0, 30.0, false},
    {"sigmaTheta1", degToRad(0.5), degToRad(90.0), true},
    {"muPhi1", degToRad(-360.0), degToRad(720.0), true},
    {"sigmaPhi1", degToRad(1.0), degToRad(1e5), true},
    {"a2", 0.0, 30.0, false},
    {"muTheta2", 0.0, degToRad(90.0), true},
    {"sigmaTheta2", degToRad(1.0), degToRad(90.0), true},
    {"muPhi2", degToRad(-360.0), degToRad(720.0), true},
    {"sigmaPhi2", degToRad(1.0), degToRad(1e5), true},
    {"c", 0.0, 30.0, false},
    {"w", -30.0, 10.0, false},
}};

namespace {

// JSON keys of the block, in AnisoParamIndex order; angles in degrees, w per degree.
constexpr std::array<const char*, kAnisoParamCount> kJsonKeys = {
    "a1",        "sigmaTheta1Deg", "muPhi1Deg", "sigmaPhi1Deg", "a2", "muTheta2Deg", "sigmaTheta2Deg",
    "muPhi2Deg", "sigmaPhi2Deg",   "c",         "wPerDeg"};

// Factor from internal units to file units.
double fileScale(std::size_t i) {
    if (i == kW) return degToRad(1.0);  // 1/rad -> 1/deg
    return kAnisoBounds[i].angle ? radToDeg(1.0) : 1.0;
}

// The struct field of each block index, in AnisoParamIndex order.
constexpr std::array<double AnisoModelParams::*, kAnisoParamCount> kFields = {&AnisoModelParams::a1,
                                                                              &AnisoModelParams::sigmaTheta1,
                                                                              &AnisoModelParams::muPhi1,
                                                                              &AnisoModelParams::sigmaPhi1,
                                                                              &AnisoModelParams::a2,
                                                                              &AnisoModelParams::muTheta2,
                                                                              &AnisoModelParams::sigmaTheta2,
                                                                              &AnisoModelParams::muPhi2,
                                                                              &AnisoModelParams::sigmaPhi2,
                                                                              &AnisoModelParams::c,
                                                                              &AnisoModelParams::w};

double* fieldOf(AnisoModelParams& p, std::size_t i) { return &(p.*kFields[i]); }

std::string num(double v) {
    std::ostringstream o;
    o.precision(6);
    o << v;
    return o.str();
}

// "" when value i (internal units) is in bounds, else what is wrong, in file units.
std::string boundProblem(std::size_t i, double v) {
    const ParamBound& b = kAnisoBounds[i];
    if (std::isfinite(v) && v >= b.lower && v <= b.upper) return {};
    const double s = fileScale(i);
    return "= " + num(v * s) + " is outside [" + num(b.lower * s) + ", " + num(b.upper * s) + "]";
}

}  // namespace

const char* lobeTypeName(LobeType lobe) { return lobe.name(); }

std::string lobeNames(std::span<const LobeType> lobes, std::string_view separator) {
    std::string out;
    for (LobeType l : lobes) {
        if (!out.empty()) out += separator;
        out += l.name();
    }
    return out;
}

LobeType lobeTypeFromName(std::string_view name, std::span<const LobeType> lobes) {
    for (LobeType l : lobes) {
        if (name == l.name()) return l;
        for (std::string_view alias : l.profile().aliases)
            if (name == alias) return l;
    }
    throw ValueError("lobe type '" + std::string(name) + "' is not one of " + lobeNames(lobes));
}

void AnisoModelParams::validate() const {
    AnisoModelParams copy = *this;
    for (std::size_t i = 0; i < kAnisoParamCount; ++i) {
        const std::string why = boundProblem(i, *fieldOf(copy, i));
        if (!why.empty())
            throw ValueError(std::string("aniso model parameter ") + kAnisoBounds[i].name + " " + why +
                             (kAnisoBounds[i].angle ? " deg" : (i == kW ? " per deg" : "")));
    }
    if (!std::isfinite(nu) || nu < kNuLower || nu > kNuUpper)
        throw ValueError("aniso model parameter nu = " + num(nu) + " is outside [" + num(kNuLower) + ", " +
                         num(kNuUpper) + "]");
    if (!std::isfinite(rhoRef) || rhoRef < 0.0)
        throw ValueError("aniso model parameter rhoRef = " + num(rhoRef) + " must be finite and >= 0");
}

AnisoParamBlock toBlock(const AnisoModelParams& p) {
    AnisoModelParams copy = p;
    AnisoParamBlock b{};
    for (std::size_t i = 0; i < kAnisoParamCount; ++i) b[i] = *fieldOf(copy, i);
    return b;
}

void fromBlock(const AnisoParamBlock& block, AnisoModelParams& p) {
    for (std::size_t i = 0; i < kAnisoParamCount; ++i) *fieldOf(p, i) = block[i];
    p.muPhi1 = wrapAzimuth(p.muPhi1);
    p.muPhi2 = wrapAzimuth(p.muPhi2);
}

double remap(double rho, double theta_h, double rhoRef) {
    const double c = remapCosFactor(theta_h);
    return std::log((rho * c + kRemapEpsilon) / (rhoRef * c + kRemapEpsilon));
}

double unremap(double v, double theta_h, double rhoRef) {
    const double c = remapCosFactor(theta_h);
    return ((rhoRef * c + kRemapEpsilon) * std::exp(v) - kRemapEpsilon) / c;
}

double defaultRhoRef(const std::vector<double>& slice) {
    if (slice.empty()) throw ValueError("remap reference: the slice is empty");
    double lo = std::numeric_limits<double>::infinity();
    for (double v : slice)
        if (std::isfinite(v)) lo = std::min(lo, v);
    if (!std::isfinite(lo)) throw ValueError("remap reference: the slice holds no finite value");
    return std::max(0.0, lo);
}

double evalAnisoModel(const AnisoModelParams& p, double theta_h, double phi_h) {
    const AnisoParamBlock b = toBlock(p);
    return evalAnisoModel<double, double>(b.data(), p.lobe, p.symmetric, p.nu, theta_h, phi_h);
}

std::vector<double> evaluateSliceRemapped(const AnisoModelParams& p, const AngularGrid& grid) {
    const AnisoParamBlock b = toBlock(p);
    std::vector<double> out(grid.nTheta_h() * grid.nPhi_h());
    for (std::size_t ih = 0; ih < grid.nTheta_h(); ++ih)
        for (std::size_t ip = 0; ip < grid.nPhi_h(); ++ip)
            out[grid.anisoIndex(ih, ip)] =
                evalAnisoModel<double, double>(b.data(), p.lobe, p.symmetric, p.nu, grid.theta_h[ih], grid.phi_h[ip]);
    return out;
}

std::vector<double> evaluateSlice(const AnisoModelParams& p, const AngularGrid& grid) {
    std::vector<double> out = evaluateSliceRemapped(p, grid);
    for (std::size_t ih = 0; ih < grid.nTheta_h(); ++ih)
        for (std::size_t ip = 0; ip < grid.nPhi_h(); ++ip) {
            double& v = out[grid.anisoIndex(ih, ip)];
            v = std::max(0.0, unremap(v, grid.theta_h[ih], p.rhoRef));
        }
    return out;
}

// ---------------------------------------------------------------------------------------------
// Params file

json paramsToJson(const AnisoModelParams& p, const FitSummary* fit) {
    json params = json::object();
    const AnisoParamBlock b = toBlock(p);
    for (std::size_t i = 0; i < kAnisoParamCount; ++i) params[kJsonKeys[i]] = b[i] * fileScale(i);
    json j = {{"format", "anicoat-aniso-params"},
              {"version", kAnisoParamsVersion},
              {"model", "Filip et al. 2021 Eq. (1), remapped domain (Nielsen et al. 2015)"},
              {"lobe", lobeTypeName(p.lobe)},
              {"symmetric", p.symmetric},
              {"nu", p.nu},
              {"rhoRef", p.rhoRef},
              {"params", params}};
    if (fit)
        j["fit"] = {{"cost", fit->cost},
                    {"rmseRemapped", fit->rmseRemapped},
                    {"rmseLinear", fit->rmseLinear},
                    {"iterations", fit->iterations},
                    {"timeMs", fit->timeMs},
                    {"starts", fit->starts},
                    {"winningStart", fit->winningStart},
                    {"converged", fit->converged}};
    return j;
}

namespace {

const json& requireField(const json& obj, const std::string& key, const std::string& path) {
    auto it = obj.find(key);
    if (it == obj.end()) throw FormatError("params: field '" + path + key + "' is missing");
    return *it;
}

double requireNumber(const json& obj, const std::string& key, const std::string& path) {
    const json& v = requireField(obj, key, path);
    if (!v.is_number()) throw FormatError("params: field '" + path + key + "' must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) throw FormatError("params: field '" + path + key + "' is not finite");
    return d;
}

}  // namespace

AnisoModelParams paramsFromJson(const json& j, std::span<const LobeType> lobes) {
    if (!j.is_object()) throw FormatError("params: the file must hold a JSON object");
    const json& ver = requireField(j, "version", "");
    if (!ver.is_number_integer()) throw FormatError("params: field 'version' must be an integer");
    if (ver.get<long long>() != kAnisoParamsVersion)
        throw FormatError("params: field 'version' is " + std::to_string(ver.get<long long>()) +
                          ", this anicoat reads version " + std::to_string(kAnisoParamsVersion));
    AnisoModelParams p;
    const json& lobe = requireField(j, "lobe", "");
    if (!lobe.is_string()) throw FormatError("params: field 'lobe' must be a string");
    try {
        p.lobe = lobeTypeFromName(lobe.get<std::string>(), lobes);
    } catch (const ValueError& e) {
        throw FormatError(std::string("params: field 'lobe': ") + e.what());
    }
    const json& sym = requireField(j, "symmetric", "");
    if (!sym.is_boolean()) throw FormatError("params: field 'symmetric' must be true or false");
    p.symmetric = sym.get<bool>();
    p.nu = j.contains("nu") ? requireNumber(j, "nu", "") : 4.0;
    if (p.nu < kNuLower || p.nu > kNuUpper)
        throw FormatError("params: field 'nu' = " + num(p.nu) + " is outside [" + num(kNuLower) + ", " + num(kNuUpper) +
                          "]");
    p.rhoRef = requireNumber(j, "rhoRef", "");
    if (p.rhoRef < 0.0) throw FormatError("params: field 'rhoRef' = " + num(p.rhoRef) + " must be >= 0");
    const json& params = requireField(j, "params", "");
    if (!params.is_object()) throw FormatError("params: field 'params' must be an object");
    for (std::size_t i = 0; i < kAnisoParamCount; ++i) {
        const double fileValue = requireNumber(params, kJsonKeys[i], "params.");
        const double v = fileValue / fileScale(i);
        const std::string why = boundProblem(i, v);
        if (!why.empty()) throw FormatError(std::string("params: field 'params.") + kJsonKeys[i] + "' " + why);
        *fieldOf(p, i) = v;
    }
    p.muPhi1 = wrapAzimuth(p.muPhi1);
    p.muPhi2 = wrapAzimuth(p.muPhi2);
    return p;
}

bool fitSummaryFromJson(const json& j, FitSummary& out) {
    if (!j.is_object() || !j.contains("fit") || !j["fit"].is_object()) return false;
    const json& f = j["fit"];
    out.cost = f.value("cost", 0.0);
    out.rmseRemapped = f.value("rmseRemapped", 0.0);
    out.rmseLinear = f.value("rmseLinear", 0.0);
    out.iterations = f.value("iterations", 0);
    out.timeMs = f.value("timeMs", 0.0);
    out.starts = f.value("starts", 0);
    out.winningStart = f.value("winningStart", 0);
    out.converged = f.value("converged", false);
    return true;
}

AnisoModelParams loadParams(const fs::path& path, std::span<const LobeType> lobes) {
    const json j = readJsonFile(path);  // depth- and size-bounded (json_limits.h)
    try {
        return paramsFromJson(j, lobes);
    } catch (const FormatError& e) {
        throw FormatError(path.string() + ": " + e.what());
    }
}

void saveParams(const fs::path& path, const AnisoModelParams& p, const FitSummary* fit) {
    p.validate();
    writeFileAtomic(path, paramsToJson(p, fit).dump(2) + "\n");
}

// ---------------------------------------------------------------------------------------------
// Edits

void setParam(AnisoModelParams& p, std::string_view name, double value) {
    AnisoModelParams q = p;
    bool found = false;
    for (std::size_t i = 0; i < kAnisoParamCount; ++i)
        if (name == kAnisoBounds[i].name || name == kJsonKeys[i]) {
            *fieldOf(q, i) = value / fileScale(i);
            found = true;
        }
    if (name == "nu") {
        q.nu = value;
        found = true;
    } else if (name == "rhoRef") {
        q.rhoRef = value;
        found = true;
    }
    if (!found) {
        std::string names;
        for (const auto& b : kAnisoBounds) names += std::string(b.name) + ", ";
        throw ValueError("edit: unknown parameter '" + std::string(name) + "' (known: " + names + "nu, rhoRef)");
    }
    q.validate();
    q.muPhi1 = wrapAzimuth(q.muPhi1);
    q.muPhi2 = wrapAzimuth(q.muPhi2);
    p = q;
}

void scaleIntensity(AnisoModelParams& p, double k) {
    if (!std::isfinite(k) || k < 0.0) throw ValueError("edit: intensity scale " + num(k) + " must be finite and >= 0");
    AnisoModelParams q = p;
    q.a2 *= k;
    q.validate();
    p = q;
}

void scaleWidth(AnisoModelParams& p, double k) {
    if (!std::isfinite(k) || k <= 0.0) throw ValueError("edit: width scale " + num(k) + " must be finite and > 0");
    AnisoModelParams q = p;
    q.sigmaPhi2 *= k;
    q.validate();
    p = q;
}

void rotate(AnisoModelParams& p, double angle) {
    if (!std::isfinite(angle)) throw ValueError("edit: rotation angle must be finite");
    p.muPhi1 = wrapAzimuth(p.muPhi1 + angle);
    p.muPhi2 = wrapAzimuth(p.muPhi2 + angle);
}

// ---------------------------------------------------------------------------------------------
// Fit figure

Image renderFitFigure(const AngularGrid& grid, const std::vector<double>& measured, const AnisoModelParams& fitted,
                      const FitSummary* summary, const std::string& title) {
    const std::size_t nT = grid.nTheta_h(), nP = grid.nPhi_h();
    if (measured.size() != nT * nP)
        throw ValueError("fit figure: the slice has " + std::to_string(measured.size()) + " values, the grid needs " +
                         std::to_string(nT * nP));
    std::vector<double> meas(nT * nP), model = evaluateSliceRemapped(fitted, grid), resid(nT * nP);
    for (std::size_t ih = 0; ih < nT; ++ih)
        for (std::size_t ip = 0; ip < nP; ++ip) {
            const std::size_t k = grid.anisoIndex(ih, ip);
            meas[k] = remap(measured[k], grid.theta_h[ih], fitted.rhoRef);
            resid[k] = model[k] - meas[k];
        }
    double lo = meas[0], hi = meas[0];
    for (std::size_t k = 0; k < meas.size(); ++k) {
        lo = std::min({lo, meas[k], model[k]});
        hi = std::max({hi, meas[k], model[k]});
    }
    auto heat = [&](const std::string& t, const std::vector<double>& v, plot::ColorMap map, const std::string& bar) {
        plot::HeatMap h = plot::anisoSliceHeatMap(grid, v, t, bar);
        h.map = map;
        if (map == plot::ColorMap::Viridis) {
            h.vmin = lo;
            h.vmax = hi;
        }
        return plot::renderHeatMap(h, 440, 320);
    };
    std::vector<Image> panels;
    panels.push_back(heat("measured", meas, plot::ColorMap::Viridis, "ρ̃"));
    panels.push_back(heat("fitted", model, plot::ColorMap::Viridis, "ρ̃"));
    panels.push_back(heat("residual fitted − measured", resid, plot::ColorMap::Diverging, "Δρ̃"));

    // Profiles at the grid rows nearest 0°, 15°, 30°, 45° (distinct rows only).
    std::vector<std::size_t> rows;
    for (double deg : {0.0, 15.0, 30.0, 45.0}) {
        std::size_t best = 0;
        for (std::size_t ih = 1; ih < nT; ++ih)
            if (std::abs(grid.theta_h[ih] - degToRad(deg)) < std::abs(grid.theta_h[best] - degToRad(deg))) best = ih;
        if (std::find(rows.begin(), rows.end(), best) == rows.end()) rows.push_back(best);
    }
    plot::LineChart remapped, linear;
    remapped.title = "azimuthal profiles, remapped";
    remapped.xLabel = "φh [°]";
    remapped.yLabel = "ρ̃";
    remapped.xMin = 0;
    remapped.xMax = 360;
    linear = remapped;
    linear.title = "azimuthal profiles, BRDF";
    linear.yLabel = "BRDF [1/sr]";
    linear.logY = true;
    for (std::size_t r = 0; r < rows.size(); ++r) {
        const std::size_t ih = rows[r];
        const plot::Rgb color = plot::seriesColor(r);
        plot::Series dots, dotsLin, curve, curveLin;
        char label[48];
        std::snprintf(label, sizeof label, "θh = %g°", std::round(radToDeg(grid.theta_h[ih]) * 100) / 100);
        dots.style = dotsLin.style = plot::SeriesStyle::Points;
        dots.color = dotsLin.color = curve.color = curveLin.color = color;
        curve.label = curveLin.label = label;
        for (std::size_t ip = 0; ip < nP; ++ip) {
            dots.x.push_back(radToDeg(grid.phi_h[ip]));
            dots.y.push_back(meas[grid.anisoIndex(ih, ip)]);
            dotsLin.x.push_back(radToDeg(grid.phi_h[ip]));
            dotsLin.y.push_back(measured[grid.anisoIndex(ih, ip)]);
        }
        for (int deg = 0; deg <= 360; ++deg) {
            const double v = evalAnisoModel(fitted, grid.theta_h[ih], degToRad(deg));
            curve.x.push_back(deg);
            curve.y.push_back(v);
            curveLin.x.push_back(deg);
            curveLin.y.push_back(std::max(0.0, unremap(v, grid.theta_h[ih], fitted.rhoRef)));
        }
        remapped.series.push_back(curve);
        remapped.series.push_back(dots);
        linear.series.push_back(curveLin);
        linear.series.push_back(dotsLin);
    }
    std::vector<Image> charts{plot::renderLineChart(remapped, 664, 360), plot::renderLineChart(linear, 664, 360)};

    std::string head = title;
    if (summary) {
        char buf[200];
        std::snprintf(buf, sizeof buf, "  ·  %s lobe%s, RMSE %.4f remapped, %.4g 1/sr linear, %d it, %.1f ms",
                      lobeTypeName(fitted.lobe), fitted.symmetric ? " (symmetric)" : "", summary->rmseRemapped,
                      summary->rmseLinear, summary->iterations, summary->timeMs);
        head += buf;
    }
    plot::letterPanels(panels);
    plot::letterPanels(charts, static_cast<int>(panels.size()));
    const Image top = plot::composeGrid(panels, 3, 8);
    const Image bottom = plot::composeGrid(charts, 2, 8);
    return plot::composeGrid({top, bottom}, 1, 0, head);
}

// ---------------------------------------------------------------------------------------------
// Transfer

namespace {

// Position of x on an increasing axis: lower index and weight of the upper one, clamped at the ends.
void axisPosition(const std::vector<double>& axis, double x, std::size_t& i0, double& t) {
    if (axis.size() == 1 || x <= axis.front()) {
        i0 = 0;
        t = 0.0;
        return;
    }
    if (x >= axis.back()) {
        i0 = axis.size() - 2;
        t = 1.0;
        return;
    }
    const auto it = std::upper_bound(axis.begin(), axis.end(), x);
    i0 = static_cast<std::size_t>(it - axis.begin()) - 1;
    t = (x - axis[i0]) / (axis[i0 + 1] - axis[i0]);
}

// The same on the periodic φh axis: neighbours j0, j1 (wrapping past 2π) and the weight of j1.
void azimuthPosition(const std::vector<double>& axis, double phi, std::size_t& j0, std::size_t& j1, double& t) {
    const std::size_t n = axis.size();
    if (n == 1) {
        j0 = j1 = 0;
        t = 0.0;
        return;
    }
    phi = wrapAzimuth(phi);
    j0 = n - 1;
    for (std::size_t j = 0; j < n; ++j)
        if (axis[j] <= phi) j0 = j;
    if (phi < axis[0]) j0 = n - 1;
    j1 = (j0 + 1) % n;
    double span = axis[j1] - axis[j0];
    if (span <= 0.0) span += 2.0 * kPi;
    double d = phi - axis[j0];
    if (d < 0.0) d += 2.0 * kPi;
    t = std::clamp(d / span, 0.0, 1.0);
}

// Bilinear sample of a θh × φh table (anisoIndex layout of `g`), clamped in θh, periodic in φh.
double sampleSlice(const AngularGrid& g, const std::vector<double>& v, double theta_h, double phi_h) {
    std::size_t i0, j0, j1;
    double ti, tj;
    axisPosition(g.theta_h, theta_h, i0, ti);
    const std::size_t i1 = std::min(i0 + 1, g.nTheta_h() - 1);
    azimuthPosition(g.phi_h, phi_h, j0, j1, tj);
    const double a = v[g.anisoIndex(i0, j0)] * (1 - tj) + v[g.anisoIndex(i0, j1)] * tj;
    const double b = v[g.anisoIndex(i1, j0)] * (1 - tj) + v[g.anisoIndex(i1, j1)] * tj;
    return a * (1 - ti) + b * ti;
}

}  // namespace

Coating transferAnisotropy(const AngularGrid& sourceGrid, const AnisotropicSlice& source, const Coating& target,
                           double intensity) {
    if (!std::isfinite(intensity) || intensity <= 0.0)
        throw ValueError("transfer: parameter 'intensity' " + num(intensity) + " must be finite and > 0");
    sourceGrid.validate();
    if (source.values.size() != sourceGrid.nTheta_h() * sourceGrid.nPhi_h())
        throw ValueError("transfer: the source anisotropic slice has " + std::to_string(source.values.size()) +
                         " values, its grid needs " + std::to_string(sourceGrid.nTheta_h() * sourceGrid.nPhi_h()));
    if (!target.characteristic)
        throw ValueError("transfer: target coating '" + target.name + "' has no characteristic slice");
    const AngularGrid& tg = target.grid;
    tg.validate();
    if (std::abs(tg.theta_d.front()) > degToRad(0.01))
        throw ValueError("transfer: target coating '" + target.name +
                         "' has no theta_d = 0 row in its characteristic slice (first theta_d is " +
                         num(radToDeg(tg.theta_d.front())) + " deg)");
    const auto& images = target.characteristic->images;
    if (images.size() != tg.nTheta_h() * tg.nTheta_d())
        throw ValueError("transfer: target coating '" + target.name + "' characteristic slice has " +
                         std::to_string(images.size()) + " images, its grid needs " +
                         std::to_string(tg.nTheta_h() * tg.nTheta_d()));

    // Source modulation relative to its characteristic azimuth φ*.
    const std::size_t jStar = characteristicAzimuthIndex(sourceGrid, source.values);
    const double phiStar = sourceGrid.phi_h[jStar];
    // 1e-12 1/sr guards a zero reference column without changing any real value.
    constexpr double kTiny = 1e-12;
    std::vector<double> modulation(source.values.size());
    for (std::size_t ih = 0; ih < sourceGrid.nTheta_h(); ++ih) {
        const double ref = source.values[sourceGrid.anisoIndex(ih, jStar)] + kTiny;
        for (std::size_t ip = 0; ip < sourceGrid.nPhi_h(); ++ip) {
            const std::size_t k = sourceGrid.anisoIndex(ih, ip);
            modulation[k] = (source.values[k] + kTiny) / ref;
        }
    }

    // Target azimuth nearest φ*, where the new slice will equal B_C exactly.
    std::size_t jt = 0;
    for (std::size_t ip = 1; ip < tg.nPhi_h(); ++ip)
        if (std::abs(azimuthDifference(tg.phi_h[ip], phiStar)) < std::abs(azimuthDifference(tg.phi_h[jt], phiStar)))
            jt = ip;

    AnisotropicSlice out;
    out.values.resize(tg.nTheta_h() * tg.nPhi_h());
    for (std::size_t ih = 0; ih < tg.nTheta_h(); ++ih) {
        const double column = meanLuminance(images[tg.charIndex(ih, 0)]);  // B_C,target(θh, θd = 0)
        const double refM = sampleSlice(sourceGrid, modulation, tg.theta_h[ih], tg.phi_h[jt]);
        for (std::size_t ip = 0; ip < tg.nPhi_h(); ++ip) {
            const double m = sampleSlice(sourceGrid, modulation, tg.theta_h[ih], tg.phi_h[ip]) / refM;
            out.values[tg.anisoIndex(ih, ip)] = std::max(0.0, intensity * column * m);
        }
    }

    Coating result = target;
    result.anisotropic = std::move(out);
    result.full.reset();
    result.characteristic->phi_h = tg.phi_h[jt];
    result.provenance["anisotropyTransfer"] = {{"intensity", intensity},
                                               {"sourceCharacteristicPhiDeg", radToDeg(phiStar)},
                                               {"characteristicPhiDeg", radToDeg(tg.phi_h[jt])}};
    return result;
}

Coating transferAnisotropy(const AnisoModelParams& source, const Coating& target, double intensity) {
    source.validate();
    target.grid.validate();
    AnisotropicSlice slice;
    slice.values = evaluateSlice(source, target.grid);
    Coating result = transferAnisotropy(target.grid, slice, target, intensity);
    result.provenance["anisotropyTransfer"]["sourceParams"] = paramsToJson(source);
    return result;
}

}  // namespace anicoat
