// A lobe defined outside the library, as docs/development.md's recipe adds one: the trait and
// the list it joins are the only edits. The model and fit tests use it to show that such a lobe
// works through evaluation, the params file and the fit.
#pragma once

#include <cmath>
#include <string_view>

#include "anicoat/core/model/lobes.h"

namespace anicoat::test {

// The squared Cauchy profile (Pearson VII with exponent 2): 1/(1 + r²)², between the Gaussian
// and the Cauchy lobe in its tails.
struct CauchySquaredLobe {
    static constexpr std::string_view kName = "cauchy-squared";
    static constexpr bool kUsesNu = false;
    template <class T>
    static T eval(T r2, double /*nu*/) {
        const T b = T(1.0) + r2;
        return T(1.0) / (b * b);
    }
    static double slope(double r2, double value, double /*nu*/) { return -2.0 * value / (1.0 + r2); }
    static double inverse(double q, double /*nu*/) { return 1.0 / std::sqrt(q) - 1.0; }
    static double halfWidth(double /*nu*/) { return std::sqrt(std::sqrt(2.0) - 1.0); }
};

// The built-in lobes and the new one: what the parser and fitBestLobe are given.
using TestLobes = BuiltinLobes::With<CauchySquaredLobe>;

}  // namespace anicoat::test
