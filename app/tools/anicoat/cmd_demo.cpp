// anicoat demo (the main job: the whole framework on the embedded synthetic coatings, written
// up as an offline HTML report) and anicoat plot-slices (Filip et al. 2021, Fig. 10).
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <CLI/CLI.hpp>

#include "anicoat/app/scene.h"
#include "anicoat/core/shading/alignment_field.h"
#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/framework/averaging.h"
#include "anicoat/core/framework/characteristic.h"
#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/plot/plot.h"
#include "anicoat/core/synth/synth.h"
#include "commands.h"
#include "demo_metrics.h"
#include "demo_runner.h"
#include "report_html.h"

namespace anicoat::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// --- Fig. 10: the captured slices ----------------------------------------------------------------

// φ* candidates: each column's distance to the mean (the paper's rule) and to the median column
// of the anisotropic slice (characteristic.h), each scaled to its largest value.
plot::LineChart azimuthCandidatesChart(const AngularGrid& g, const std::vector<double>& ba) {
    plot::LineChart chart;
    chart.title = "φ* candidates";
    chart.xLabel = "φh [°]";
    chart.yLabel = "distance / max";
    std::size_t colour = 0;
    for (AzimuthRule rule : {AzimuthRule::LogMean, AzimuthRule::LogMedian}) {
        const std::vector<double> d = azimuthCandidateDistances(g, ba, rule);
        const double top = std::max(*std::max_element(d.begin(), d.end()), 1e-300);
        const std::size_t pick = characteristicAzimuthIndex(g, ba, rule);
        plot::Series s;
        s.label = std::string(azimuthRuleName(rule)) + " (min " +
                  std::to_string(int(std::lround(radToDeg(g.phi_h[pick])))) + "°)";
        s.color = plot::seriesColor(colour++);
        s.style = plot::SeriesStyle::LineAndPoints;
        for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip) {
            s.x.push_back(radToDeg(g.phi_h[ip]));
            s.y.push_back(d[ip] / top);
        }
        chart.series.push_back(s);
    }
    chart.yMin = 0.0;
    chart.yMax = 1.3;  // room for the legend above the curves
    return chart;
}

Image slicesFigure(const Coating& c) {
    const AngularGrid& g = c.grid;
    std::vector<Image> panels;
    if (c.characteristic) {
        const std::vector<double> bc = characteristicBrdf(c);
        plot::LineChart chart;
        chart.title = "B_C at φ* = " + std::to_string(int(std::lround(radToDeg(c.characteristic->phi_h)))) + "°";
        chart.xLabel = "θh [°]";
        chart.yLabel = "BRDF [1/sr]";
        chart.logY = true;
        for (std::size_t id = 0; id < g.nTheta_d(); ++id) {
            plot::Series s;
            s.label = "θd " + std::to_string(int(std::lround(radToDeg(g.theta_d[id])))) + "°";
            s.color = plot::seriesColor(id);
            s.style = plot::SeriesStyle::LineAndPoints;
            for (std::size_t ih = 0; ih < g.nTheta_h(); ++ih) {
                s.x.push_back(radToDeg(g.theta_h[ih]));
                s.y.push_back(bc[g.charIndex(ih, id)]);
            }
            chart.series.push_back(s);
        }
        panels.push_back(plot::renderLineChart(chart, 420, 330));
    }
    if (c.anisotropic) {
        const std::vector<double>& ba = c.anisotropic->values;
        std::vector<double> logBa;
        for (double v : ba) logBa.push_back(std::log10(std::max(v, 1e-6)));
        panels.push_back(plot::renderHeatMap(
            plot::anisoSliceHeatMap(g, std::move(logBa), "log10 B_A at θd = 0", "log10 BRDF"), 420, 330));

        plot::LineChart prof;
        prof.title = "B_A over φh";
        prof.xLabel = "φh [°]";
        prof.yLabel = "BRDF [1/sr]";
        prof.logY = true;
        std::size_t colour = 0;
        for (double thDeg : {5.0, 15.0, 25.0, 35.0, 45.0}) {
            const long ih = AngularGrid::findIndex(g.theta_h, degToRad(thDeg), degToRad(0.01));
            if (ih < 0) continue;
            plot::Series s;
            s.label = "θh " + std::to_string(int(thDeg)) + "°";
            s.color = plot::seriesColor(colour++);
            s.style = plot::SeriesStyle::LineAndPoints;
            for (std::size_t ip = 0; ip < g.nPhi_h(); ++ip) {
                s.x.push_back(radToDeg(g.phi_h[ip]));
                s.y.push_back(ba[g.anisoIndex(static_cast<std::size_t>(ih), ip)]);
            }
            prof.series.push_back(s);
        }
        if (!prof.series.empty()) panels.push_back(plot::renderLineChart(prof, 420, 330));
        panels.push_back(plot::renderLineChart(azimuthCandidatesChart(g, ba), 420, 330));
    }
    if (panels.empty()) throw FormatError("coating '" + c.name + "' has neither slice to plot");
    plot::letterPanels(panels);
    return plot::composeGrid(panels, 3, 12, "Captured slices of " + c.name + " (cf. Filip et al. 2021, Fig. 10)");
}

// --- the demo ------------------------------------------------------------------------------------

struct DemoArgs {
    std::string out = "out/demo";
    int size = 64;
    int renderSize = 320;
    bool quick = false;
    std::string aligned, isotropic;
    std::uint64_t seed = 1;
};

std::vector<std::string> splitList(const std::string& s) {
    std::vector<std::string> v;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty()) v.push_back(item);
    return v;
}

json readJson(const fs::path& p) {
    std::ifstream in(p);
    if (!in) throw IoError(p.string() + ": cannot open");
    try {
        return json::parse(in);
    } catch (const json::exception& e) {
        throw FormatError(p.string() + ": not valid JSON: " + e.what());
    }
}

std::string fmt(double v, int decimals = 3) {
    if (!std::isfinite(v)) return "n/a";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

double jnum(const json& j, const char* key) {
    return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

// Places linear HDR renders side by side with a title, all with ONE exposure (the renderer's
// automatic exposure of the first), so that a change in brightness between them (before/after a
// transfer, two alignments) stays visible instead of being normalized away.
void composeRenders(const std::vector<fs::path>& files, const std::vector<std::string>& labels,
                    const std::string& title, const fs::path& out) {
    std::vector<Image> hdr;
    for (const fs::path& f : files) hdr.push_back(readImage(f));
    const double ev = autoExposureEv(hdr.front());
    std::vector<Image> panels;
    for (std::size_t i = 0; i < hdr.size(); ++i) {
        panels.push_back(toDisplay(hdr[i], ev));
        if (i < labels.size()) plot::labelPanel(panels.back(), labels[i]);
    }
    plot::savePng(out, plot::composeGrid(panels, static_cast<int>(panels.size()), 12, title));
}

// Size of the demo's videos: small, so that the 24-frame sweeps add little time.
const char* const kVideoSize = "320x240";
// The car is seen in the procedural studio (blurred background, ground, ACES) rather than under
// one point light on black: 16 median-cut lights keep the figures and videos quick.

// The demo's step lists. The loops of Demo::run iterate them and plannedSteps counts from them,
// so the progress line's "[i/N]" follows any change; run() checks the count at the end.
constexpr std::array<const char*, 3> kMethods = {"shift", "iso", "weight"};  // reconstruct + compare each
constexpr std::array<const char*, 2> kAlignments = {"0", "90"};              // sphere renders, transfer renders
constexpr std::array<const char*, 4> kSphereModes = {"reference", "iso", "shift", "parametric"};

// Fig. 14 on the sphere, the whole car on its default framing, and a close-up of the bonnet
// (0.46 m away, 0.27 mm a pixel at 768 px: the sparkle as texture) under a light near its
// mirror direction.
struct Fig14View {
    const char* label;
    const char* mesh;
    std::vector<std::string> extra;
};
const std::vector<Fig14View>& fig14Views() {
    static const std::vector<Fig14View> views{
        {"sphere", "sphere", {}},
        {"car", "car", {"--env", "studio", "--samples", "16"}},
        {"bonnet", "car", {"--camera", "1.55,1.2,0.35,1.3,0.9,0.1,0,1,0,25", "--light", "0.9,1.6,-0.3,1.0"}}};
    return views;
}
constexpr std::size_t kFieldRenders = 2;       // stripes and rings (Demo::fieldFigures), first coating only
constexpr std::size_t kEnvironmentScenes = 2;  // car in the studio, sphere in sunset (or the studio)

// Steps of one run: per aligned coating synth, plot, each method's reconstruct and compare, fit,
// parametric reconstruct and compare, the Fig. 14 views, two videos and the sphere renders; the
// field renders of the first; per isotropic target synth, transfer, before, after and the
// alignments, plus the two turntables of the first; the environment scenes.
std::size_t plannedSteps(std::size_t aligned, std::size_t iso) {
    const std::size_t perAligned =
        2 + 2 * kMethods.size() + 3 + fig14Views().size() + 2 + kAlignments.size() * kSphereModes.size();
    const std::size_t perIso = 4 + kAlignments.size();
    return aligned * perAligned + (aligned > 0 ? kFieldRenders : 0) + iso * perIso + (iso > 0 ? 2 : 0) +
           kEnvironmentScenes;
}

ReportTable validationTable() {
    return {"Reconstruction against the full reference (anicoat compare)",
            {"coating", "method", "mean rel. BRDF error", "max rel. BRDF error", "mean RMSE [1/sr]",
             "sparkle fidelity near spec. (median)", "sparkle fidelity off spec. (median)",
             "off-spec. images with fidelity in [0.7, 1.4]"},
            {},
            "Relative BRDF error: |mean luminance of the reconstructed image − that of the reference| / "
            "reference, averaged over the 2160 images. Sparkle fidelity: high-frequency energy of the "
            "reconstruction over that of the reference (1 = same sparkle); near specular θh ≤ 10°."};
}

ReportTable psychoTable() {
    return {"Computational analogue of the psychophysical study (paper Sec. 8.3)",
            {"coating", "ΔE(iso, ref)", "ΔE(shift, ref)", "ΔE(parametric, ref)", "shift score 0–10",
             "parametric score 0–10", "shift score, per pixel", "parametric score, per pixel"},
            {},
            "Metric: mean CIE 1976 ΔE*ab between renders of the sphere (point light, two anisotropy "
            "alignments 90° apart, averaged), both tone-mapped identically (reference 99th-percentile "
            "luminance → 1, clipped, sRGB, CIELAB D65), over the object's pixels, after pooling both "
            "linear renders spatially (two passes of a 5 × 5 box filter, about a Gaussian of σ = 2 px; the "
            "spatial step of S-CIELAB, Zhang &amp; Wandell 1997), so that it compares the appearance, not the "
            "positions of individual flakes, which no reconstruction from slices preserves. Score = 10 · "
            "ΔE(model, ref) / ΔE(iso, ref), the scale on which the paper's subjects rated the parametric "
            "model 3.8–4.9. The last two columns give the same score without pooling."};
}

ReportTable fitsTable() {
    return {"Parametric model fits (anicoat fit, Eq. 1)",
            {"coating", "lobe", "RMSE remapped", "RMSE linear [1/sr]", "iterations", "starts", "fit time [ms]"},
            {},
            "Levenberg–Marquardt (Ceres) on the remapped anisotropic slice; the lobe type with the lowest "
            "cost of Gaussian, Cauchy and Student-t is kept (--lobe best)."};
}

// The demo's steps, in the order run() takes them: pick the presets, start the report, each
// aligned coating (slices, reconstructions, fit, Fig. 14, videos, sphere renders), each
// isotropic transfer target, the environment scenes, then the tables and the check of the step
// count.
class Demo {
public:
    Demo(const DemoArgs& a, fs::path exe) : m_a(a), m_dir(a.out), m_exe(std::move(exe)) {}
    void run();

private:
    std::string p(const fs::path& rel) const { return (m_dir / rel).string(); }
    const StepRecord& step(const std::string& label, const std::vector<std::string>& args) {
        const StepRecord& r = m_runner->run(label, args);
        m_seconds[label] = r.seconds;
        return r;
    }
    // Every command of the run goes into the report's closing command block.
    void record(const StepRecord& r) { m_allCommands.push_back(DemoRunner::commandLine(r.args)); }
    std::string lastCommand() const { return DemoRunner::commandLine(m_runner->steps().back().args); }

    void choosePresets();
    void startReport();
    void alignedCoating(const std::string& name);
    void plotSlices(const std::string& name, const std::string& coat);
    std::map<std::string, json> reconstructAndCompare(const std::string& name, const std::string& coat);
    void tabulateValidation(const std::string& name, const std::string& params, std::map<std::string, json>& cmp);
    void fig14Figures(const std::string& name, const std::string& coat, const std::string& params);
    void motionVideos(const std::string& name, const std::string& coat);
    void sphereRenders(const std::string& name, const std::string& coat, const std::string& params);
    // Alignment patterns over the body (paper Sec. 8.5, Fig. 18): magnet-like fields on the car.
    void fieldFigures(const std::string& coat, const std::string& name);
    void transferTo(const std::string& name);
    void transferTurntables(const std::string& name, const std::string& coat, const std::string& out);
    void environmentScenes();
    void finishReport(std::chrono::steady_clock::time_point t0);

    DemoArgs m_a;
    fs::path m_dir;
    fs::path m_exe;
    std::unique_ptr<DemoRunner> m_runner;
    std::map<std::string, double> m_seconds;

    std::vector<std::string> m_aligned, m_iso;  // preset names
    std::string m_first;                        // the first aligned preset: transfer source, fields, environment
    std::string m_size, m_rsize, m_seed;        // --size, --render-size (WxH), --seed as arguments
    std::size_t m_planned = 0;
    HtmlReport m_report{"anicoat: capturing, modelling, editing and transferring anisotropic effect coatings"};
    ReportTable m_validation = validationTable(), m_psycho = psychoTable(), m_fits = fitsTable();
    std::vector<std::string> m_allCommands;
};

void Demo::run() {
    const auto t0 = std::chrono::steady_clock::now();
    choosePresets();
    startReport();
    for (const std::string& name : m_aligned) alignedCoating(name);
    // Transfer of anisotropy (Fig. 17) and two alignments (Fig. 18).
    if (!m_iso.empty()) {
        m_report.section(
            "Transfer of anisotropy from " + m_first + " to isotropic coatings",
            "Each isotropic coating keeps its own characteristic slice; its anisotropic slice takes the "
            "azimuthal modulation of " +
                m_first +
                " relative to that coating's characteristic azimuth "
                "(anicoat transfer), then the framework reconstructs and the renderer shows it (cf. paper "
                "Fig. 17). Below each pair: the transferred coating at two anisotropy alignments 90° apart "
                "(cf. Fig. 18).");
    }
    for (const std::string& name : m_iso) transferTo(name);
    environmentScenes();
    finishReport(t0);
}

// The presets named by --aligned / --isotropic (all of each kind by default; one of each with
// --quick), checked before any work.
void Demo::choosePresets() {
    m_aligned = splitList(m_a.aligned);
    m_iso = splitList(m_a.isotropic);
    for (const SynthPresetInfo& info : synthPresets()) {
        if (m_a.aligned.empty() && info.aligned) m_aligned.push_back(info.name);
        if (m_a.isotropic.empty() && !info.aligned) m_iso.push_back(info.name);
    }
    if (m_a.quick) {
        m_aligned.resize(std::min<std::size_t>(m_aligned.size(), 1));
        m_iso.resize(std::min<std::size_t>(m_iso.size(), 1));
    }
    for (const std::string& n : m_aligned) (void)synthPreset(n);  // ValueError for a bad name, before any work
    for (const std::string& n : m_iso) (void)synthPreset(n);
    if (m_aligned.empty()) throw ValueError("demo: no aligned preset to run");
    m_first = m_aligned.front();
}

// The output folders, the step runner with its planned count, and the report's first section.
void Demo::startReport() {
    for (const char* sub : {"coatings", "recon", "compare", "params", "figures", "renders", "videos", "fields"})
        fs::create_directories(m_dir / sub);
    m_size = std::to_string(m_a.size);
    m_rsize = std::to_string(m_a.renderSize) + "x" + std::to_string(m_a.renderSize);
    m_seed = std::to_string(m_a.seed);
    m_planned = plannedSteps(m_aligned.size(), m_iso.size());
    m_runner = std::make_unique<DemoRunner>(m_exe, m_dir / "demo.log", m_planned);
    std::cout << "anicoat demo: " << m_aligned.size() << " aligned and " << m_iso.size()
              << " isotropic synthetic coatings, tiles " << m_size << "x" << m_size << " px, renders " << m_rsize
              << "; output in " << m_dir.string() << std::endl;
    m_report.section("About this report",
                     "Every figure below was produced by the <code>anicoat</code> command shown under it "
                     "(<i>reproduce</i>), run from the folder that holds this report's parent. The coatings are "
                     "anicoat's physically based synthetic effect coatings (binder with Fresnel interface over flakes; "
                     "docs/synthetic-coatings.md), simulated at " +
                         m_size + " × " + m_size +
                         " px tiles of 42 µm on the "
                         "paper's grid (θh 0–85° step 5°, θd 0–60° step 15°, φh 0–345° step 15°, φd 90°). For each "
                         "magnetically aligned coating the full 2160-image reference set is simulated as ground truth, "
                         "and the framework of Filip et al. 2021 rebuilds it from only the two capture slices "
                         "(507 images).");
}

// One aligned coating: its slices, the reconstructions against the full reference, the
// parametric fit, Fig. 14, the videos, the field figures (first coating only) and the sphere
// renders of the psychophysical analogue.
void Demo::alignedCoating(const std::string& name) {
    const std::string coat = p("coatings/" + name);
    plotSlices(name, coat);
    std::map<std::string, json> cmp = reconstructAndCompare(name, coat);
    // Parametric model.
    const std::string params = p("params/" + name + ".json");
    const std::string fitPng = "figures/" + name + "-fit.png";
    record(step(name + ": fit the parametric model",
                {"fit", coat, "--out", params, "--lobe", "best", "--plot", p(fitPng)}));
    const std::string fitCommand = m_allCommands.back();
    const std::string recParam = p("recon/" + name + "-parametric");
    record(step(name + ": reconstruct (parametric)",
                {"reconstruct", coat, "--out", recParam, "--method", "shift", "--anisotropy", params}));
    record(step(name + ": compare parametric with the reference",
                {"compare", recParam, coat, "--out", p("compare/" + name + "-parametric"), "--no-diff-images"}));
    cmp["parametric"] = readJson(m_dir / "compare" / (name + "-parametric") / "compare.json");
    tabulateValidation(name, params, cmp);
    fig14Figures(name, coat, params);
    motionVideos(name, coat);
    if (name == m_first) fieldFigures(coat, name);
    m_report.figure({fitPng,
                     "Parametric fit of " + name,
                     "(a) Measured and (b) fitted anisotropic slices (remapped), (c) the residual, and the azimuthal "
                     "profiles (d) remapped and (e) as BRDF, with the measured points as dots (cf. paper Fig. 15).",
                     {fitCommand}});
    sphereRenders(name, coat, params);
}

// The simulated full reference and slices, and Fig. 10.
void Demo::plotSlices(const std::string& name, const std::string& coat) {
    record(step(name + ": simulate full reference + slices",
                {"synth", name, "--out", coat, "--full", "--size", m_size, "--seed", m_seed}));
    const std::string slicesPng = "figures/" + name + "-slices.png";
    record(step(name + ": plot the captured slices", {"plot-slices", coat, "--out", p(slicesPng)}));
    m_report.section("Captured slices: " + name, "");
    m_report.figure({slicesPng,
                     "Captured slices of " + name,
                     "(a) The characteristic slice B_C(θh, θd) at φ*; (b) the anisotropic slice B_A(θh, φh) at "
                     "θd = 0; (c) its azimuthal profiles; (d) each φh's distance as the characteristic azimuth "
                     "under the paper's log-mean rule and the log-median rule (docs/framework.md). Note the "
                     "one-sided azimuthal highlight (no copy at φ + 180°), as in the paper's measured coatings "
                     "(Fig. 10).",
                     {lastCommand()}});
}

// Each method's reconstruction and its comparison with the reference (compare.json by method).
std::map<std::string, json> Demo::reconstructAndCompare(const std::string& name, const std::string& coat) {
    std::map<std::string, json> cmp;
    for (const char* method : kMethods) {
        const std::string rec = p("recon/" + name + "-" + method);
        record(step(name + ": reconstruct (" + method + ")", {"reconstruct", coat, "--out", rec, "--method", method}));
        record(step(name + ": compare " + method + " with the reference",
                    {"compare", rec, coat, "--out", p("compare/" + name + "-" + method), "--no-diff-images"}));
        cmp[method] = readJson(m_dir / "compare" / (name + "-" + method) / "compare.json");
    }
    return cmp;
}

// The coating's rows of the validation and fit tables.
void Demo::tabulateValidation(const std::string& name, const std::string& params, std::map<std::string, json>& cmp) {
    for (const char* method : {"shift", "parametric", "iso", "weight"}) {
        const json& j = cmp[method];
        m_validation.rows.push_back({name, method, fmt(jnum(j["overall"], "mean_relative_brdf_error"), 4),
                                     fmt(jnum(j["overall"], "max_relative_brdf_error"), 4),
                                     fmt(jnum(j["overall"], "mean_rmse"), 4),
                                     fmt(jnum(j["near_specular"], "median_sparkle_fidelity"), 3),
                                     fmt(jnum(j["off_specular"], "median_sparkle_fidelity"), 3),
                                     fmt(100.0 * jnum(j["off_specular"], "fraction_fidelity_in_band"), 1) + " %"});
    }
    const json pj = readJson(params);
    const json& f = pj["fit"];
    m_fits.rows.push_back({name, pj.value("lobe", std::string("?")), fmt(jnum(f, "rmseRemapped"), 4),
                           fmt(jnum(f, "rmseLinear"), 4), fmt(jnum(f, "iterations"), 0), fmt(jnum(f, "starts"), 0),
                           fmt(jnum(f, "timeMs"), 1)});
}

// Fig. 14 on the sphere and the car.
void Demo::fig14Figures(const std::string& name, const std::string& coat, const std::string& params) {
    m_report.section("Reference, isotropic, shift and parametric renders: " + name, "");
    for (const Fig14View& v : fig14Views()) {
        const std::string figPng = "figures/" + name + "-fig14-" + v.label + ".png";
        std::vector<std::string> args{
            "figure",
            "--coating",
            coat,
            "--params",
            params,
            "--mesh",
            v.mesh,
            "--size",
            std::to_string(m_a.renderSize / 4 * 3) + "x" + std::to_string(m_a.renderSize / 4 * 3),
            "--out",
            p(figPng)};
        args.insert(args.end(), v.extra.begin(), v.extra.end());
        record(step(name + ": Fig. 14 on the " + v.label, args));
        m_report.figure(
            {figPng,
             name + " on the " + std::string(v.label == std::string("bonnet") ? "car's bonnet, close up" : v.label),
             "(a) full reference set, (b) isotropic characteristic slice, (c) shift reconstruction from "
             "the two slices, (d) the same with the parametric model of the anisotropic slice; insets: "
             "|difference from the reference| in luminance over the reference's highlight level, in false "
             "colour with its scale below (cf. paper Fig. 14).",
             {lastCommand()}});
    }
}

// Motion (the paper's supplementary video): a turntable of the car, and the alignment turning
// with object, light and camera fixed. Small frames, one exposure per video.
void Demo::motionVideos(const std::string& name, const std::string& coat) {
    const std::string turn = "videos/" + name + "-turntable.webm", sweep = "videos/" + name + "-alignment.webm";
    const StepRecord& t = step(name + ": turntable video",
                               {"render", "--coating", coat, "--mode", "shift", "--mesh", "car", "--size", kVideoSize,
                                "--env", "studio", "--samples", "16", "--sweep", "orbit:0:345:15", "--out", p(turn)});
    record(t);
    const std::string turnCmd = DemoRunner::commandLine(t.args);
    const StepRecord& a =
        step(name + ": alignment sweep video",
             {"render", "--coating", coat, "--mode", "shift", "--mesh", "car", "--size", kVideoSize, "--env", "studio",
              "--samples", "16", "--sweep", "alignment:0:345:15", "--out", p(sweep)});
    record(a);
    m_report.videos({{turn, sweep},
                     {"(a) turntable", "(b) alignment 0° → 345°"},
                     name + " in motion",
                     "(a) The camera orbits the car (24 frames, 15° apart); (b) object, light and camera stay "
                     "fixed while the azimuthal alignment of the flakes turns by 15° per frame (cf. the paper's "
                     "supplementary video). Shift reconstruction, one exposure for each whole video.",
                     {turnCmd, DemoRunner::commandLine(a.args)}});
}

// Psychophysical analogue: sphere renders at two alignments, the coating's row of that table.
void Demo::sphereRenders(const std::string& name, const std::string& coat, const std::string& params) {
    std::map<std::string, double> dist, pooledDist;
    for (const char* alignment : kAlignments) {
        std::map<std::string, Image> img;
        for (const char* mode : kSphereModes) {
            const std::string exr = p("renders/" + name + "-" + mode + "-a" + alignment + ".exr");
            std::vector<std::string> args = {"render", "--coating",   coat,      "--mode", mode,    "--mesh",
                                             "sphere", "--alignment", alignment, "--size", m_rsize, "--out",
                                             exr};
            if (std::string(mode) == "parametric") {
                args.push_back("--params");
                args.push_back(params);
            }
            record(step(name + ": render " + mode + " (alignment " + alignment + "°)", args));
            img[mode] = readImage(exr);
        }
        for (const char* mode : {"iso", "shift", "parametric"}) {
            dist[mode] += 0.5 * meanDeltaE76(img[mode], img["reference"]);
            pooledDist[mode] += 0.5 * pooledDeltaE76(img[mode], img["reference"]);
        }
    }
    m_psycho.rows.push_back(
        {name, fmt(pooledDist["iso"], 2), fmt(pooledDist["shift"], 2), fmt(pooledDist["parametric"], 2),
         fmt(relativeScore(pooledDist["shift"], pooledDist["iso"]), 2),
         fmt(relativeScore(pooledDist["parametric"], pooledDist["iso"]), 2),
         fmt(relativeScore(dist["shift"], dist["iso"]), 2), fmt(relativeScore(dist["parametric"], dist["iso"]), 2)});
}

void Demo::fieldFigures(const std::string& coat, const std::string& name) {
    // Stripes alternating ±45° every 150 mm up the body, and rings around a point on the door.
    AlignmentField stripes;
    stripes.kind = FieldKind::Stripes;
    stripes.direction = {1, 0, 0};
    stripes.across = {0, 1, 0};
    stripes.angleDeg = 45.0;
    stripes.angle2Deg = -45.0;
    stripes.periodMm = 150.0;
    stripes.transitionMm = 30.0;
    AlignmentField rings;
    rings.kind = FieldKind::Concentric;
    rings.centre = {0.3, 0.5, 0.9};
    std::vector<fs::path> exrs;
    std::vector<std::string> cmds;
    for (const auto& [tag, field] : {std::pair<std::string, AlignmentField>{"stripes", stripes}, {"rings", rings}}) {
        const fs::path json = m_dir / "fields" / (tag + ".json");
        saveAlignmentField(json, field);
        const std::string exr = p("renders/" + name + "-field-" + tag + ".exr");
        const StepRecord& r =
            step(name + ": render the " + tag + " field",
                 {"render", "--coating", coat, "--mode", "shift", "--mesh", "car", "--size",
                  std::to_string(m_a.renderSize) + "x" + std::to_string(m_a.renderSize * 3 / 4), "--env", "studio",
                  "--samples", "16", "--alignment-field", json.string(), "--out", exr});
        record(r);
        cmds.push_back(DemoRunner::commandLine(r.args));
        exrs.push_back(exr);
    }
    const std::string png = "figures/" + name + "-fields.png";
    composeRenders(exrs, {"(a) stripes ±45°, 150 mm", "(b) concentric rings"}, name + ": alignment patterns",
                   m_dir / png);
    m_report.figure({png, "Alignment patterns over the body: " + name,
                     "(a) Parallel stripes whose flake direction alternates between +45° and −45° every 150 mm up the "
                     "body (30 mm transitions); (b) concentric rings around a point on the door, as a ring magnet "
                     "under the wet paint would align them (fields/*.json, docs/alignment-fields.md).",
                     cmds});
}

// One isotropic target: its slices, the transfer of the first aligned coating's anisotropy,
// before/after renders and the two alignments (Fig. 17, 18), the turntables for the first.
void Demo::transferTo(const std::string& name) {
    const std::string coat = p("coatings/" + name);
    const std::string out = p("coatings/" + name + "-with-" + m_first);
    std::vector<std::string> cmds;
    auto rec = [&](const StepRecord& r) {
        record(r);
        cmds.push_back(DemoRunner::commandLine(r.args));
    };
    rec(step(name + ": simulate slices", {"synth", name, "--out", coat, "--size", m_size, "--seed", m_seed}));
    rec(step(name + ": transfer the anisotropy of " + m_first,
             {"transfer", "--anisotropy", p("coatings/" + m_first), "--to", coat, "--out", out}));
    const std::string before = p("renders/" + name + "-before.exr"), after = p("renders/" + name + "-after.exr");
    rec(step(name + ": render before",
             {"render", "--coating", coat, "--mode", "iso", "--mesh", "car", "--size", m_rsize, "--out", before}));
    rec(step(name + ": render after",
             {"render", "--coating", out, "--mode", "shift", "--mesh", "car", "--size", m_rsize, "--out", after}));
    const std::string pair = "figures/" + name + "-transfer.png";
    composeRenders({before, after}, {"(a) original isotropic", "(b) with the anisotropy of " + m_first},
                   "Transfer to " + name, m_dir / pair);
    m_report.figure({pair, "Transfer to " + name,
                     "(a) the isotropic coating, (b) with the transferred anisotropy; both with the same exposure.",
                     cmds});
    std::vector<std::string> cmds2;
    std::vector<fs::path> al;
    for (const char* alignment : kAlignments) {
        const std::string png = p("renders/" + name + "-with-" + m_first + "-a" + alignment + ".exr");
        const StepRecord& r = step(name + ": render alignment " + alignment + "°",
                                   {"render", "--coating", out, "--mode", "shift", "--mesh", "car", "--alignment",
                                    alignment, "--size", m_rsize, "--out", png});
        record(r);
        cmds2.push_back(DemoRunner::commandLine(r.args));
        al.push_back(png);
    }
    if (name == m_iso.front()) transferTurntables(name, coat, out);
    const std::string alPng = "figures/" + name + "-alignments.png";
    composeRenders(al, {"(a) alignment 0°", "(b) alignment 90°"}, name + " with " + m_first + "'s anisotropy",
                   m_dir / alPng);
    m_report.figure({alPng, "Two alignments of the transferred anisotropy on " + name,
                     "The same coating, light and camera; only the azimuthal alignment of the flakes is rotated by "
                     "90° (cf. paper Fig. 18).",
                     cmds2});
}

// The same turntable before and after the transfer.
void Demo::transferTurntables(const std::string& name, const std::string& coat, const std::string& out) {
    const std::string vb = "videos/" + name + "-before.webm", va = "videos/" + name + "-after.webm";
    const StepRecord& b = step(name + ": turntable before",
                               {"render", "--coating", coat, "--mode", "iso", "--mesh", "car", "--size", kVideoSize,
                                "--env", "studio", "--samples", "16", "--sweep", "orbit:0:345:15", "--out", p(vb)});
    record(b);
    const std::string bCmd = DemoRunner::commandLine(b.args);
    const StepRecord& a = step(name + ": turntable after",
                               {"render", "--coating", out, "--mode", "shift", "--mesh", "car", "--size", kVideoSize,
                                "--env", "studio", "--samples", "16", "--sweep", "orbit:0:345:15", "--out", p(va)});
    record(a);
    m_report.videos({{vb, va},
                     {"(a) before: " + name, "(b) after: with the anisotropy of " + m_first},
                     "Transfer to " + name + " in motion",
                     "The same turntable before and after the transfer of anisotropy.",
                     {bCmd, DemoRunner::commandLine(a.args)}});
}

// The first aligned coating in a virtual environment: the procedural studio and a Debian
// blender-data HDRI when it is installed (docs/renderer.md, "Environment").
void Demo::environmentScenes() {
    m_report.section("In a virtual environment: " + m_first, "");
    const std::string coat = p("coatings/" + m_first);
    std::error_code ec;
    const bool sunset = fs::is_regular_file("/usr/share/blender/datafiles/studiolights/world/sunset.exr", ec);
    const std::pair<const char*, const char*> scenes[] = {{"car", "studio"}, {"sphere", sunset ? "sunset" : "studio"}};
    static_assert(sizeof(scenes) / sizeof(scenes[0]) == kEnvironmentScenes);
    for (const auto& [mesh, env] : scenes) {
        const std::string png = "figures/" + m_first + "-env-" + mesh + "-" + env + ".png";
        record(step(m_first + ": " + mesh + " in the " + env + " environment",
                    {"render", "--coating", coat, "--mode", "shift", "--mesh", mesh, "--env", env, "--env-rotate", "30",
                     "--size", m_rsize, "--supersample", "2", "--out", p(png)}));
        m_report.figure({png,
                         m_first + " on the " + std::string(mesh) + ", " + env + " environment",
                         "64 median-cut lights of the environment through the shift tables, blurred environment "
                         "background, ground with contact shadow, ACES tone curve; no added clear coat (the "
                         "simulated images contain their top-surface reflection).",
                         {lastCommand()}});
    }
}

// The step count against the plan, the tables, the timings and the command block; writes the
// report and checks that every figure it lists exists.
void Demo::finishReport(std::chrono::steady_clock::time_point t0) {
    // A step added without its place in plannedSteps shows as a wrong "[i/N]"; fail here instead.
    ANICOAT_CHECK(m_runner->steps().size() == m_planned, "demo: " + std::to_string(m_runner->steps().size()) +
                                                             " steps run, " + std::to_string(m_planned) +
                                                             " planned (plannedSteps)");
    m_report.section("Validation figures", "");
    m_report.table(m_validation);
    m_report.table(m_psycho);
    m_report.table(m_fits);
    ReportTable timing{"Timings of the steps (this run)", {"step", "seconds"}, {}, ""};
    for (const StepRecord& r : m_runner->steps()) timing.rows.push_back({r.label, fmt(r.seconds, 2)});
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    timing.rows.push_back({"total (wall clock, including in-process work)", fmt(wall, 1)});
    m_report.table(timing);
    m_report.commandBlock("All commands of this run, in order", m_allCommands);
    m_report.write(m_dir);

    // Every figure the index lists must exist: a report never points at a missing image.
    for (const std::string& f : m_report.figureFiles())
        if (!fs::is_regular_file(m_dir / f)) throw Error("demo: figure " + (m_dir / f).string() + " was not written");
    std::cout << "anicoat demo: done in " << fmt(wall, 1) << " s; open " << (m_dir / "index.html").string()
              << std::endl;
}

fs::path selfExecutable() {
    std::error_code ec;
    fs::path p = fs::read_symlink("/proc/self/exe", ec);
    if (ec) throw IoError("/proc/self/exe: cannot find the anicoat executable: " + ec.message());
    return p;
}

}  // namespace

void addDemoCommands(CLI::App& app, int& rc) {
    auto ps = std::make_shared<std::pair<std::string, std::string>>();
    CLI::App* plotCmd = app.add_subcommand(
        "plot-slices", "Plot a coating's characteristic and anisotropic slices (paper Fig. 10) as PNG");
    plotCmd->add_option("COATING", ps->first, "Coating folder")->required();
    plotCmd->add_option("--out", ps->second, "PNG to write")->required();
    plotCmd->callback([ps, &rc] {
        LoadOptions o;
        o.loadFull = false;
        plot::savePng(ps->second, slicesFigure(loadCoating(ps->first, o)));
        std::cout << "wrote " << ps->second << "\n";
        rc = 0;
    });

    auto a = std::make_shared<DemoArgs>();
    CLI::App* demo = app.add_subcommand(
        "demo",
        "The main job: simulate the embedded coatings, reconstruct, fit, render, transfer, and write an HTML report");
    demo->add_option("--out", a->out, "Report folder (index.html and everything it shows)")->capture_default_str();
    demo->add_option("--size", a->size, "Tile size in pixels of the simulated coatings (the paper's is 150)")
        ->capture_default_str()
        ->check(CLI::Range(8, 512));
    demo->add_option("--render-size", a->renderSize, "Side of the rendered images in pixels")
        ->capture_default_str()
        ->check(CLI::Range(64, 2048));
    demo->add_option("--aligned", a->aligned, "Comma-separated aligned presets (default: all)");
    demo->add_option("--isotropic", a->isotropic, "Comma-separated isotropic transfer targets (default: all)");
    demo->add_option("--seed", a->seed, "Seed of the simulated coatings")->capture_default_str();
    demo->add_flag("--quick", a->quick, "One aligned and one isotropic coating (for tests)");
    demo->callback([a, &rc] {
        Demo d(*a, selfExecutable());
        d.run();
        rc = 0;
    });
}

}  // namespace anicoat::cli
