#include "anicoat/core/characteristic.h"

#include <cmath>
#include <string>

#include "anicoat/core/error.h"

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

namespace {

std::size_t argmin(const std::vector<double>& v) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < v.size(); ++i)
        if (v[i] < v[best]) best = i;
    return best;
}

}  // namespace

std::size_t characteristicAzimuthIndex(const AngularGrid& grid, const std::vector<double>& anisotropic, double epsilon) {
    return argmin(columnDistancesToMean(anisotropic, grid.nTheta_h(), grid.nPhi_h(), epsilon));
}

std::size_t characteristicSubspaceIndex(const AngularGrid& grid, const std::vector<double>& meanLuminance,
                                        double epsilon) {
    // Rows are the θh × θd cells, columns the azimuths: fullIndex already lays them out so.
    return argmin(columnDistancesToMean(meanLuminance, grid.nTheta_h() * grid.nTheta_d(), grid.nPhi_h(), epsilon));
}

}  // namespace anicoat
