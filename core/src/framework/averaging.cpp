#include "anicoat/core/framework/averaging.h"

#include <cmath>
#include <string>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"

namespace anicoat {

namespace {

std::array<double, 3> meanRgb(const Image& image) {
    const std::vector<double> m = image.channelMeans();
    if (m.size() >= 3) return {m[0], m[1], m[2]};
    const double g = m.empty() ? 0.0 : m[0];
    return {g, g, g};
}

const CharacteristicSlice& requireCharacteristic(const Coating& c) {
    if (!c.characteristic)
        throw FormatError("coating '" + c.name + "' has no characteristic slice (needed for the framework)");
    const std::size_t expected = c.grid.nTheta_h() * c.grid.nTheta_d();
    if (c.characteristic->images.size() != expected)
        throw FormatError("coating '" + c.name + "': characteristic slice holds " +
                          std::to_string(c.characteristic->images.size()) + " images, its grid needs " +
                          std::to_string(expected));
    return *c.characteristic;
}

const FullSet& requireFull(const Coating& c) {
    if (!c.full) throw FormatError("coating '" + c.name + "' has no full reference set");
    return *c.full;
}

void checkFullSize(const AngularGrid& g, const FullSet& full, const std::string& what) {
    const std::size_t expected = g.nTheta_h() * g.nTheta_d() * g.nPhi_h();
    if (full.images.size() != expected)
        throw FormatError(what + " holds " + std::to_string(full.images.size()) + " images, its grid needs " +
                          std::to_string(expected));
}

}  // namespace

void checkBrdfValues(const std::vector<double>& values, std::size_t expected, const std::string& what) {
    if (values.size() != expected)
        throw ValueError(what + " has " + std::to_string(values.size()) + " values, the grid needs " +
                         std::to_string(expected));
    for (std::size_t i = 0; i < values.size(); ++i)
        if (!std::isfinite(values[i]) || values[i] < 0.0)
            throw ValueError(what + ": value " + std::to_string(values[i]) + " at index " + std::to_string(i) +
                             " is NaN, infinite or negative");
}

std::vector<double> characteristicBrdf(const Coating& coating) {
    const CharacteristicSlice& s = requireCharacteristic(coating);
    std::vector<double> bc(s.images.size());
    for (std::size_t i = 0; i < bc.size(); ++i) {
        bc[i] = meanLuminance(s.images[i]);
        if (!std::isfinite(bc[i]) || bc[i] < 0.0)
            throw FormatError("coating '" + coating.name + "': characteristic image " + std::to_string(i) +
                              " has mean luminance " + std::to_string(bc[i]) + " (NaN, infinite or negative)");
    }
    return bc;
}

std::vector<std::array<double, 3>> characteristicBrdfRgb(const Coating& coating) {
    const CharacteristicSlice& s = requireCharacteristic(coating);
    std::vector<std::array<double, 3>> out(s.images.size());
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = meanRgb(s.images[i]);
    return out;
}

std::vector<double> anisotropicBrdf(const Coating& coating) {
    if (!coating.anisotropic)
        throw FormatError("coating '" + coating.name + "' has no anisotropic slice (needed for the framework)");
    const std::size_t expected = coating.grid.nTheta_h() * coating.grid.nPhi_h();
    if (coating.anisotropic->values.size() != expected)
        throw FormatError("coating '" + coating.name + "': anisotropic slice holds " +
                          std::to_string(coating.anisotropic->values.size()) + " values, its grid needs " +
                          std::to_string(expected));
    return coating.anisotropic->values;
}

std::vector<double> fullBrdf(const AngularGrid& grid, const FullSet& full) {
    checkFullSize(grid, full, "full set");
    std::vector<double> b(full.images.size());
    for (std::size_t i = 0; i < b.size(); ++i) b[i] = meanLuminance(full.images[i]);
    return b;
}

std::vector<double> fullBrdf(const Coating& coating) {
    const FullSet& f = requireFull(coating);
    checkFullSize(coating.grid, f, "coating '" + coating.name + "': full set");
    return fullBrdf(coating.grid, f);
}

std::vector<std::array<double, 3>> fullBrdfRgb(const Coating& coating) {
    const FullSet& f = requireFull(coating);
    checkFullSize(coating.grid, f, "coating '" + coating.name + "': full set");
    std::vector<std::array<double, 3>> out(f.images.size());
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = meanRgb(f.images[i]);
    return out;
}

std::size_t characteristicPhiIndex(const Coating& coating) {
    if (!coating.characteristic)
        throw FormatError("coating '" + coating.name + "' has no characteristic slice (needed for the framework)");
    // 1e-6 deg: the dataset format stores angles in degrees with 12 significant digits.
    const long ip = AngularGrid::findIndex(coating.grid.phi_h, coating.characteristic->phi_h, degToRad(1e-6));
    if (ip < 0)
        throw FormatError("coating '" + coating.name + "': characteristic slice azimuth " +
                          std::to_string(radToDeg(coating.characteristic->phi_h)) +
                          " deg is not a phi_h value of the grid");
    return static_cast<std::size_t>(ip);
}

}  // namespace anicoat
