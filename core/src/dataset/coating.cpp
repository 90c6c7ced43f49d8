#include "anicoat/core/dataset/coating.h"

#include <cmath>
#include <string>

#include "anicoat/core/util/error.h"

namespace anicoat {

namespace {

void checkImage(const Image& img, int w, int h, const std::string& what) {
    if (img.width() != w || img.height() != h)
        throw FormatError(what + ": image is " + std::to_string(img.width()) + "x" + std::to_string(img.height()) +
                          ", the tile is " + std::to_string(w) + "x" + std::to_string(h));
    if (img.channels() != 3)
        throw FormatError(what + ": image has " + std::to_string(img.channels()) + " channels, expected 3 (RGB)");
    for (float v : img.values())
        if (!std::isfinite(v) || v < 0.0f)
            throw FormatError(what + ": image holds a " + (std::isfinite(v) ? "negative" : "NaN or infinite") +
                              " value");
}

}  // namespace

void Coating::validate() const {
    grid.validate();
    if (tileWidthPx <= 0 || tileHeightPx <= 0) throw FormatError("coating '" + name + "': tile size must be positive");
    if (!(pixelPitchUm > 0.0) || !std::isfinite(pixelPitchUm))
        throw FormatError("coating '" + name + "': pixel pitch must be positive");
    if (characteristic) {
        const std::size_t n = grid.nTheta_h() * grid.nTheta_d();
        if (characteristic->images.size() != n)
            throw FormatError("coating '" + name + "': characteristic slice has " +
                              std::to_string(characteristic->images.size()) + " images, the grid needs " +
                              std::to_string(n));
        if (!characteristic->actual.empty() && characteristic->actual.size() != n)
            throw FormatError("coating '" + name + "': characteristic slice has a partial list of actual angles");
        for (std::size_t i = 0; i < n; ++i)
            checkImage(characteristic->images[i], tileWidthPx, tileHeightPx,
                       "coating '" + name + "' characteristic image " + std::to_string(i));
    }
    if (anisotropic) {
        const std::size_t n = grid.nTheta_h() * grid.nPhi_h();
        if (anisotropic->values.size() != n)
            throw FormatError("coating '" + name + "': anisotropic slice has " +
                              std::to_string(anisotropic->values.size()) + " values, the grid needs " +
                              std::to_string(n));
        if (!anisotropic->actual.empty() && anisotropic->actual.size() != n)
            throw FormatError("coating '" + name + "': anisotropic slice has a partial list of actual angles");
        for (std::size_t i = 0; i < n; ++i)
            if (!std::isfinite(anisotropic->values[i]) || anisotropic->values[i] < 0.0)
                throw FormatError("coating '" + name + "': anisotropic slice value " + std::to_string(i) +
                                  " is negative, NaN or infinite");
    }
    if (full) {
        const std::size_t n = grid.nTheta_h() * grid.nTheta_d() * grid.nPhi_h();
        if (full->images.size() != n)
            throw FormatError("coating '" + name + "': full set has " + std::to_string(full->images.size()) +
                              " images, the grid needs " + std::to_string(n));
        for (std::size_t i = 0; i < n; ++i)
            checkImage(full->images[i], tileWidthPx, tileHeightPx,
                       "coating '" + name + "' full-set image " + std::to_string(i));
    }
}

}  // namespace anicoat
