#include "anicoat/core/dataset/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>
#include <nlohmann/json.hpp>

#include "anicoat/core/util/atomic_file.h"
#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/util/parallel.h"

namespace anicoat {

bool gridsAgree(const AngularGrid& a, const AngularGrid& b, double toleranceDeg) {
    const double tol = toleranceDeg * 3.14159265358979323846 / 180.0;
    auto axis = [tol](const std::vector<double>& x, const std::vector<double>& y) {
        if (x.size() != y.size()) return false;
        for (std::size_t i = 0; i < x.size(); ++i)
            if (!(std::abs(x[i] - y[i]) <= tol)) return false;
        return true;
    };
    return axis(a.theta_h, b.theta_h) && axis(a.theta_d, b.theta_d) && axis(a.phi_h, b.phi_h) &&
           std::abs(a.phi_d - b.phi_d) <= tol;
}

void CompareOptions::validate() const {
    if (!std::isfinite(nearSpecularDeg) || nearSpecularDeg < 0.0)
        throw ValueError("compare option nearSpecularDeg = " + std::to_string(nearSpecularDeg) + " must be >= 0");
    if (highPassRadiusPx < 1)
        throw ValueError("compare option highPassRadiusPx = " + std::to_string(highPassRadiusPx) + " must be >= 1");
    if (!(fidelityLow > 0.0) || !(fidelityHigh > fidelityLow))
        throw ValueError("compare option fidelity band [" + std::to_string(fidelityLow) + ", " +
                         std::to_string(fidelityHigh) + "] is empty or not positive");
}

double imageRmse(const Image& a, const Image& b) {
    if (!a.sameShape(b) || a.empty()) throw FormatError("compare: images differ in size or channel count");
    double s = 0.0;
    const std::size_t n = a.values().size();
    for (std::size_t k = 0; k < n; ++k) {
        const double d = double(a.data()[k]) - double(b.data()[k]);
        s += d * d;
    }
    return std::sqrt(s / double(n));
}

namespace {

std::vector<double> luminancePlane(const Image& im) {
    std::vector<double> y(im.pixelCount());
    const int nc = im.channels();
    for (std::size_t p = 0; p < y.size(); ++p) {
        const float* v = im.data() + p * nc;
        y[p] = nc >= 3 ? luminance709(v[0], v[1], v[2]) : v[0];
    }
    return y;
}

// Periodic running-sum box filter along one axis.
void boxPass(const std::vector<double>& in, std::vector<double>& out, int w, int h, int r, bool horizontal) {
    const int len = horizontal ? w : h, lines = horizontal ? h : w;
    const double inv = 1.0 / double(2 * r + 1);
    auto at = [&](int line, int k) -> std::size_t {
        k = ((k % len) + len) % len;
        return horizontal ? std::size_t(line) * w + k : std::size_t(k) * w + line;
    };
    for (int line = 0; line < lines; ++line) {
        double sum = 0.0;
        for (int k = -r; k <= r; ++k) sum += in[at(line, k)];
        for (int k = 0; k < len; ++k) {
            out[at(line, k)] = sum * inv;
            sum += in[at(line, k + r + 1)] - in[at(line, k - r)];
        }
    }
}

double median(std::vector<double> v) {
    if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
    const std::size_t m = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + m, v.end());
    if (v.size() % 2) return v[m];
    const double hi = v[m];
    return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + m));
}

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json aggregateJson(const ComparisonAggregate& a) {
    return {{"images", a.images},
            {"mean_rmse", number(a.meanRmse)},
            {"mean_relative_brdf_error", number(a.meanRelativeBrdfError)},
            {"max_relative_brdf_error", number(a.maxRelativeBrdfError)},
            {"median_sparkle_fidelity", number(a.medianSparkleFidelity)},
            {"fraction_fidelity_in_band", number(a.fractionFidelityInBand)},
            {"typical_fidelity_factor", number(a.typicalFidelityFactor)}};
}

}  // namespace

double highFrequencyEnergy(const Image& image, int radiusPx) {
    if (image.empty()) throw ValueError("high-frequency energy: the image is empty");
    if (radiusPx < 1) throw ValueError("high-frequency energy: radius must be >= 1");
    const int w = image.width(), h = image.height();
    const std::vector<double> y = luminancePlane(image);
    std::vector<double> tmp(y.size()), blur(y.size());
    boxPass(y, tmp, w, h, radiusPx, true);
    boxPass(tmp, blur, w, h, radiusPx, false);
    double e = 0.0;
    for (std::size_t p = 0; p < y.size(); ++p) e += (y[p] - blur[p]) * (y[p] - blur[p]);
    return e / double(y.size());
}

Image differenceImage(const Image& reconstruction, const Image& reference, double gain) {
    if (!reconstruction.sameShape(reference) || reference.empty())
        throw FormatError("difference image: images differ in size or channel count");
    const double level = meanLuminance(reference);
    // A black reference has no level to relate to: show absolute differences then.
    const double exposure = level > 0.0 ? 0.5 / level : 1.0;
    Image d(reference.width(), reference.height(), reference.channels());
    for (std::size_t k = 0; k < d.values().size(); ++k)
        d.data()[k] = float(gain * exposure * std::abs(double(reconstruction.data()[k]) - reference.data()[k]));
    return d;
}

ComparisonAggregate aggregate(const std::vector<ImageComparison>& images, const CompareOptions& options) {
    ComparisonAggregate a;
    a.images = images.size();
    if (images.empty()) {
        a.meanRmse = a.meanRelativeBrdfError = a.maxRelativeBrdfError = a.medianSparkleFidelity =
            a.fractionFidelityInBand = a.typicalFidelityFactor = std::numeric_limits<double>::quiet_NaN();
        return a;
    }
    std::vector<double> fid;
    std::size_t inBand = 0;
    double sumAbsLog = 0.0;
    for (const ImageComparison& c : images) {
        a.meanRmse += c.rmse;
        a.meanRelativeBrdfError += c.relativeBrdfError;
        a.maxRelativeBrdfError = std::max(a.maxRelativeBrdfError, c.relativeBrdfError);
        if (std::isfinite(c.sparkleFidelity)) {
            fid.push_back(c.sparkleFidelity);
            // 1e-12: a reconstruction with no texture at all counts as ~28 orders off, not −∞.
            sumAbsLog += std::abs(std::log(std::max(c.sparkleFidelity, 1e-12)));
            if (c.sparkleFidelity >= options.fidelityLow && c.sparkleFidelity <= options.fidelityHigh) ++inBand;
        }
    }
    a.meanRmse /= double(images.size());
    a.meanRelativeBrdfError /= double(images.size());
    a.medianSparkleFidelity = median(fid);
    a.fractionFidelityInBand =
        fid.empty() ? std::numeric_limits<double>::quiet_NaN() : double(inBand) / double(fid.size());
    a.typicalFidelityFactor =
        fid.empty() ? std::numeric_limits<double>::quiet_NaN() : std::exp(sumAbsLog / double(fid.size()));
    return a;
}

ComparisonReport compareSets(const AngularGrid& grid, const FullSet& reconstruction, const FullSet& reference,
                             const CompareOptions& options) {
    options.validate();
    const std::size_t n = grid.nTheta_h() * grid.nTheta_d() * grid.nPhi_h();
    if (reconstruction.images.size() != n || reference.images.size() != n)
        throw FormatError("compare: the reconstruction holds " + std::to_string(reconstruction.images.size()) +
                          " images and the reference " + std::to_string(reference.images.size()) + ", the grid needs " +
                          std::to_string(n));
    for (std::size_t i = 0; i < n; ++i)
        if (!reconstruction.images[i].sameShape(reference.images[i]) || reference.images[i].empty())
            throw FormatError("compare: image " + std::to_string(i) +
                              " differs in size or channels from the reference");

    ComparisonReport r;
    r.grid = grid;
    r.options = options;
    r.images.resize(n);
    std::vector<double> bref(n);
    parallelFor(
        n, [&](std::size_t i) { bref[i] = meanLuminance(reference.images[i]); }, 16);
    // Guard of the relative error: 1e-6 of the brightest reference image, far below any diffuse
    // floor, so only truly black references are affected.
    const double floor = std::max(1e-12, 1e-6 * *std::max_element(bref.begin(), bref.end()));
    const double nearRad = degToRad(options.nearSpecularDeg) + 1e-9;
    parallelFor(
        n,
        [&](std::size_t i) {
            ImageComparison& c = r.images[i];
            c.ip = i % grid.nPhi_h();
            c.id = (i / grid.nPhi_h()) % grid.nTheta_d();
            c.ih = i / (grid.nPhi_h() * grid.nTheta_d());
            const Image& a = reconstruction.images[i];
            const Image& b = reference.images[i];
            c.rmse = imageRmse(a, b);
            c.brdfReconstruction = meanLuminance(a);
            c.brdfReference = bref[i];
            c.relativeBrdfError = std::abs(c.brdfReconstruction - c.brdfReference) / std::max(c.brdfReference, floor);
            c.hfReconstruction = highFrequencyEnergy(a, options.highPassRadiusPx);
            c.hfReference = highFrequencyEnergy(b, options.highPassRadiusPx);
            // A flat reference (no texture at float precision) has no sparkle to be faithful to.
            c.sparkleFidelity =
                c.hfReference > 1e-30 ? c.hfReconstruction / c.hfReference : std::numeric_limits<double>::quiet_NaN();
            c.nearSpecular = grid.theta_h[c.ih] <= nearRad;
        },
        4);

    std::vector<ImageComparison> near, off;
    std::vector<std::vector<ImageComparison>> perRow(grid.nTheta_h());
    for (const ImageComparison& c : r.images) {
        (c.nearSpecular ? near : off).push_back(c);
        perRow[c.ih].push_back(c);
    }
    for (const auto& row : perRow) r.perTheta_h.push_back(aggregate(row, options));
    r.nearSpecular = aggregate(near, options);
    r.offSpecular = aggregate(off, options);
    r.overall = aggregate(r.images, options);
    return r;
}

nlohmann::json ComparisonReport::toJson() const {
    nlohmann::json j;
    j["format"] = "anicoat-comparison";
    j["format_version"] = 1;
    j["options"] = {{"near_specular_deg", options.nearSpecularDeg},
                    {"high_pass_radius_px", options.highPassRadiusPx},
                    {"fidelity_band", {options.fidelityLow, options.fidelityHigh}}};
    j["overall"] = aggregateJson(overall);
    j["near_specular"] = aggregateJson(nearSpecular);
    j["off_specular"] = aggregateJson(offSpecular);
    nlohmann::json rows = nlohmann::json::array();
    for (std::size_t ih = 0; ih < perTheta_h.size(); ++ih) {
        nlohmann::json a = aggregateJson(perTheta_h[ih]);
        a["theta_h_deg"] = cleanDeg(grid.theta_h[ih]);
        rows.push_back(a);
    }
    j["per_theta_h"] = rows;
    nlohmann::json ims = nlohmann::json::array();
    for (const ImageComparison& c : images)
        ims.push_back({{"theta_h_deg", cleanDeg(grid.theta_h[c.ih])},
                       {"theta_d_deg", cleanDeg(grid.theta_d[c.id])},
                       {"phi_h_deg", cleanDeg(grid.phi_h[c.ip])},
                       {"rmse", number(c.rmse)},
                       {"brdf_reconstruction", number(c.brdfReconstruction)},
                       {"brdf_reference", number(c.brdfReference)},
                       {"relative_brdf_error", number(c.relativeBrdfError)},
                       {"sparkle_fidelity", number(c.sparkleFidelity)},
                       {"near_specular", c.nearSpecular}});
    j["images"] = ims;
    return j;
}

void saveComparisonJson(const ComparisonReport& report, const std::filesystem::path& path) {
    writeFileAtomic(path, report.toJson().dump(1) + "\n");
}

}  // namespace anicoat
