#include <catch2/catch.hpp>

#include "anicoat/core/framework/characteristic.h"
#include "anicoat/core/util/error.h"

using namespace anicoat;

TEST_CASE("characteristic azimuth is the column closest to the mean column", "[characteristic]") {
    // 3 rows (θh) x 4 columns (φh): column 2 is the mean exactly, column 0 holds a peak.
    const AngularGrid g = AngularGrid::uniformDeg(3, 5, 1, 15, 4, 90, 90);
    std::vector<double> v = {
        10.0, 1.0, 3.0, 1.0,  // mean 3.75
        4.0,  1.0, 2.0, 1.0,  // mean 2.0
        1.0,  1.0, 1.0, 1.0,  // mean 1.0
    };
    // Column 2 matches rows 1 and 2 and is closest on row 0 in log terms.
    CHECK(characteristicAzimuthIndex(g, v, AzimuthRule::LogMean) == 2);
}

TEST_CASE("the log distance keeps the specular peak from deciding alone", "[characteristic]") {
    // Row 0 is a huge specular value; on a linear distance column 1 (closest there) would win,
    // although columns 0 and 2 match the mean much better on every other row.
    const AngularGrid g = AngularGrid::uniformDeg(4, 5, 1, 15, 3, 120, 90);
    std::vector<double> v = {
        1000.0, 1200.0, 1000.0, 0.10, 0.40, 0.20, 0.10, 0.40, 0.20, 0.10, 0.40, 0.20,
    };
    const auto d = columnDistancesToMean(v, 4, 3);
    CHECK(d[2] < d[1]);
    CHECK(characteristicAzimuthIndex(g, v, AzimuthRule::LogMean) == 2);
}

TEST_CASE("subspace rule over full reference luminances", "[characteristic]") {
    const AngularGrid g = AngularGrid::uniformDeg(2, 5, 2, 15, 3, 120, 90);
    std::vector<double> y(g.nTheta_h() * g.nTheta_d() * g.nPhi_h(), 1.0);
    for (std::size_t ih = 0; ih < 2; ++ih)
        for (std::size_t id = 0; id < 2; ++id) {
            y[g.fullIndex(ih, id, 0)] = 5.0;
            y[g.fullIndex(ih, id, 1)] = 2.5;
            y[g.fullIndex(ih, id, 2)] = 0.5;
        }
    // Mean is 8/3 ≈ 2.67 everywhere: column 1 is the closest.
    CHECK(characteristicSubspaceIndex(g, y) == 1);
}

TEST_CASE("characteristic azimuth rejects bad tables", "[characteristic]") {
    const AngularGrid g = AngularGrid::uniformDeg(2, 5, 1, 15, 2, 180, 90);
    CHECK_THROWS_AS(characteristicAzimuthIndex(g, {1.0, 2.0, 3.0}), ValueError);
    CHECK_THROWS_WITH(characteristicAzimuthIndex(g, {1.0, -2.0, 3.0, 4.0}), Catch::Contains("negative"));
}

TEST_CASE("the log-median rule picks the plateau column, the log-mean rule the highlight's flank", "[characteristic]") {
    // 2 rows x 8 columns: a highlight of 100 on column 1 with flanks of 10 on columns 0 and 2, a
    // plateau of 1 elsewhere. The mean column sits between flank and plateau; the median is the
    // plateau.
    const AngularGrid g = AngularGrid::uniformDeg(2, 5, 1, 15, 8, 45, 90);
    std::vector<double> v = {
        10.0, 100.0, 10.0, 1.0, 1.0, 1.0, 1.0, 1.0, 10.0, 100.0, 10.0, 1.0, 1.0, 1.0, 1.0, 1.0,
    };
    CHECK(characteristicAzimuthIndex(g, v, AzimuthRule::LogMean) == 0);
    CHECK(characteristicAzimuthIndex(g, v, AzimuthRule::LogMedian) == 3);
    const auto d = columnDistancesToMedian(v, 2, 8);
    CHECK(d[3] == 0.0);
    CHECK(d[1] > d[0]);
    CHECK(parseAzimuthRule("log-median") == AzimuthRule::LogMedian);
    CHECK_THROWS_AS(parseAzimuthRule("median"), ValueError);
    CHECK_THAT(describeAzimuthCandidates(g, v), Catch::Contains("log-median 135 deg"));
}
