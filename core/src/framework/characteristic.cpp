#include "anicoat/core/framework/characteristic.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "anicoat/core/geometry/angles.h"

#include "anicoat/core/util/enum_names.h"
#include "anicoat/core/util/error.h"

namespace anicoat {

std::vector<double> columnDistancesToMean(const std::vector<double>& values, std::size_t nRows, std::size_t nColumns,
                                          double epsilon) {
    if (nRows == 0 || nColumns == 0 || values.size() != nRows * nColumns)
        throw ValueError("characteristic azimuth: table has " + std::to_string(values.size()) + " values, expected " +
                         std::to_string(nRows) + " x " + std::to_string(nColumns));
    std::vector<double> logMean(nRows, 0.0);
    for (std::size_t r = 0; r < nRows; ++r) {
        double sum = 0.0;
        for (std::size_t c = 0; c < nColumns; ++c) {
            const double v = values[r * nColumns + c];
            if (!std::isfinite(v) || v < 0.0)
                throw ValueError("characteristic azimuth: value at row " + std::to_string(r) + ", column " +
                                 std::to_string(c) + " is negative, NaN or infinite");
            sum += v;
        }
        logMean[r] = std::log(epsilon + sum / double(nColumns));
    }
    std::vector<double> dist(nColumns, 0.0);
    for (std::size_t c = 0; c < nColumns; ++c)
        for (std::size_t r = 0; r < nRows; ++r) {
            const double d = std::log(epsilon + values[r * nColumns + c]) - logMean[r];
            dist[c] += d * d;
        }
    return dist;
}

std::vector<double> columnDistancesToMedian(const std::vector<double>& values, std::size_t nRows, std::size_t nColumns,
                                            double epsilon) {
    // Validates the table as the mean rule does (sizes, NaN, negative values).
    columnDistancesToMean(values, nRows, nColumns, epsilon);
    std::vector<double> dist(nColumns, 0.0), row(nColumns), sorted(nColumns);
    for (std::size_t r = 0; r < nRows; ++r) {
        for (std::size_t c = 0; c < nColumns; ++c) row[c] = std::log(epsilon + values[r * nColumns + c]);
        sorted = row;
        std::sort(sorted.begin(), sorted.end());
        const double med =
            nColumns % 2 ? sorted[nColumns / 2] : 0.5 * (sorted[nColumns / 2 - 1] + sorted[nColumns / 2]);
        for (std::size_t c = 0; c < nColumns; ++c) dist[c] += (row[c] - med) * (row[c] - med);
    }
    return dist;
}

std::vector<double> azimuthCandidateDistances(const AngularGrid& grid, const std::vector<double>& anisotropic,
                                              AzimuthRule rule) {
    return rule == AzimuthRule::LogMean ? columnDistancesToMean(anisotropic, grid.nTheta_h(), grid.nPhi_h())
                                        : columnDistancesToMedian(anisotropic, grid.nTheta_h(), grid.nPhi_h());
}

namespace {

constexpr auto kAzimuthRules = enumNames<AzimuthRule>(
    "azimuth rule", {{AzimuthRule::LogMean, "log-mean"}, {AzimuthRule::LogMedian, "log-median"}});
static_assert(kAzimuthRules.unique());

}  // namespace

AzimuthRule parseAzimuthRule(const std::string& word) { return kAzimuthRules.parse(word); }

const char* azimuthRuleName(AzimuthRule rule) { return kAzimuthRules.name(rule).data(); }

namespace {

std::size_t argmin(const std::vector<double>& v) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < v.size(); ++i)
        if (v[i] < v[best]) best = i;
    return best;
}

}  // namespace

std::size_t characteristicAzimuthIndex(const AngularGrid& grid, const std::vector<double>& anisotropic,
                                       double epsilon) {
    return argmin(columnDistancesToMean(anisotropic, grid.nTheta_h(), grid.nPhi_h(), epsilon));
}

std::size_t characteristicAzimuthIndex(const AngularGrid& grid, const std::vector<double>& anisotropic,
                                       AzimuthRule rule) {
    return argmin(azimuthCandidateDistances(grid, anisotropic, rule));
}

std::size_t characteristicSubspaceIndex(const AngularGrid& grid, const std::vector<double>& meanLuminance,
                                        double epsilon) {
    // Rows are the θh × θd cells, columns the azimuths: fullIndex already lays them out so.
    return argmin(columnDistancesToMean(meanLuminance, grid.nTheta_h() * grid.nTheta_d(), grid.nPhi_h(), epsilon));
}

std::string describeAzimuthCandidates(const AngularGrid& grid, const std::vector<double>& anisotropic) {
    const std::vector<double> dl = azimuthCandidateDistances(grid, anisotropic, AzimuthRule::LogMean);
    const std::vector<double> dr = azimuthCandidateDistances(grid, anisotropic, AzimuthRule::LogMedian);
    const std::size_t il = argmin(dl), ir = argmin(dr);
    std::string s =
        "phi* candidates (distance of each anisotropic-slice column to the mean column):\n"
        "  phi_h deg   log-mean   log-median\n";
    char buf[128];
    for (std::size_t ip = 0; ip < grid.nPhi_h(); ++ip) {
        std::snprintf(buf, sizeof buf, "  %9.6g %10.4g%s %10.4g%s\n", radToDeg(grid.phi_h[ip]), dl[ip],
                      ip == il ? "*" : " ", dr[ip], ip == ir ? "*" : " ");
        s += buf;
    }
    std::snprintf(buf, sizeof buf,
                  "  * = chosen: log-mean (the paper's rule) %.6g deg, log-median %.6g deg (%s is the default)\n",
                  radToDeg(grid.phi_h[il]), radToDeg(grid.phi_h[ir]), azimuthRuleName(kDefaultAzimuthRule));
    s += buf;
    return s;
}

}  // namespace anicoat
