// The angular sampling grid of a coating: θh × θd × φh with a fixed φd (Filip et al. 2021, Sec. 4).
// Every algorithm reads the grid from the data; none hard-codes the paper's default.
#pragma once

#include <cstddef>
#include <vector>

namespace anicoat {

// Limits of every grid anicoat accepts (files, options, captures): 1024 samples per axis and
// 2^20 cells in θh × θd × φh, about 500 times the paper's 2160. Checked before anything the size
// of the grid is allocated, so a small file cannot ask for gigabytes.
inline constexpr std::size_t kMaxAxisSamples = 1024;
inline constexpr std::size_t kMaxGridCells = std::size_t(1) << 20;

struct AngularGrid {
    std::vector<double> theta_h;  // radians, strictly increasing
    std::vector<double> theta_d;  // radians, strictly increasing
    std::vector<double> phi_h;    // radians, strictly increasing in [0, 2π)
    double phi_d = 0.0;           // radians, fixed for the whole capture

    // The paper's grid: θh 0–85° step 5° (18), θd 0–60° step 15° (5), φh 0–345° step 15° (24),
    // φd = 90°.
    static AngularGrid paperDefault();
    // A uniform grid from counts and steps in degrees, all starting at 0. Throws ValueError for
    // a count above kMaxAxisSamples (before allocating).
    static AngularGrid uniformDeg(std::size_t nTheta_h, double stepTheta_hDeg, std::size_t nTheta_d,
                                  double stepTheta_dDeg, std::size_t nPhi_h, double stepPhi_hDeg, double phi_dDeg);

    std::size_t nTheta_h() const { return theta_h.size(); }
    std::size_t nTheta_d() const { return theta_d.size(); }
    std::size_t nPhi_h() const { return phi_h.size(); }

    // Index of a characteristic-slice image: ih * nθd + id.
    std::size_t charIndex(std::size_t ih, std::size_t id) const { return ih * nTheta_d() + id; }
    // Index of an anisotropic-slice value: ih * nφh + ip.
    std::size_t anisoIndex(std::size_t ih, std::size_t ip) const { return ih * nPhi_h() + ip; }
    // Index of a full-set image: (ih * nθd + id) * nφh + ip.
    std::size_t fullIndex(std::size_t ih, std::size_t id, std::size_t ip) const {
        return (ih * nTheta_d() + id) * nPhi_h() + ip;
    }

    // Index of the grid value equal to `value` within `tol` radians, or -1.
    static long findIndex(const std::vector<double>& axis, double value, double tol = 1e-6);

    // Throws ValueError naming the axis when an axis is empty, not increasing, or out of range
    // (θh in [0, 90°), θd in [0, 90°), φh in [0, 360°)), or when an axis has more than
    // kMaxAxisSamples values or the grid more than kMaxGridCells cells.
    void validate() const;

    bool operator==(const AngularGrid& other) const = default;
};

}  // namespace anicoat
