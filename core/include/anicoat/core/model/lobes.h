// The built-in lobes of the parametric anisotropy model and their list. Gaussian is the paper's;
// Cauchy and Student-t are the heavier-tailed alternatives the paper proposes in Sec. 8.2 for
// specular tails its Gaussians miss. A new lobe: a struct like these, added to BuiltinLobes.
#pragma once

#include <cmath>
#include <string_view>

#include "anicoat/core/model/lobe.h"

namespace anicoat {

// exp(−r²/2), Filip et al. 2021, Eq. (1).
struct GaussianLobe {
    static constexpr std::string_view kName = "gaussian";
    static constexpr bool kUsesNu = false;
    template <class T>
    static T eval(T r2, double /*nu*/) {
        using std::exp;
        return exp(T(-0.5) * r2);
    }
    static double slope(double /*r2*/, double value, double /*nu*/) { return -0.5 * value; }
    static double inverse(double q, double /*nu*/) { return -2.0 * std::log(q); }
    static double halfWidth(double /*nu*/) { return std::sqrt(2.0 * std::log(2.0)); }
};

// 1/(1 + r²).
struct CauchyLobe {
    static constexpr std::string_view kName = "cauchy";
    static constexpr bool kUsesNu = false;
    template <class T>
    static T eval(T r2, double /*nu*/) {
        return T(1.0) / (T(1.0) + r2);
    }
    static double slope(double /*r2*/, double value, double /*nu*/) { return -value * value; }
    static double inverse(double q, double /*nu*/) { return 1.0 / q - 1.0; }
    static double halfWidth(double /*nu*/) { return 1.0; }
};

// (1 + r²/ν)^(−(ν+1)/2), which tends to the Gaussian as ν → ∞.
struct StudentTLobe {
    static constexpr std::string_view kName = "student-t";
    static constexpr std::string_view kAliases[] = {"studentt", "t"};
    static constexpr bool kUsesNu = true;
    template <class T>
    static T eval(T r2, double nu) {
        using std::pow;
        return pow(T(1.0) + r2 / nu, -(nu + 1.0) * 0.5);
    }
    static double slope(double r2, double value, double nu) {
        const double base = 1.0 + r2 / nu;
        return -(nu + 1.0) / (2.0 * nu) * value / base;
    }
    static double inverse(double q, double nu) { return nu * (std::pow(q, -2.0 / (nu + 1.0)) - 1.0); }
    static double halfWidth(double nu) { return std::sqrt(nu * (std::pow(2.0, 2.0 / (nu + 1.0)) - 1.0)); }
};

// The one list: params file, CLI (`--lobe` and its help), the viewer's lobe combo and
// fitBestLobe all iterate it, in this order.
using BuiltinLobes = LobeList<GaussianLobe, CauchyLobe, StudentTLobe>;
inline constexpr std::span<const LobeType> kLobes = BuiltinLobes::kTypes;

// The built-in lobe named `name` (or one of its aliases); ValueError naming the accepted names.
inline LobeType lobeTypeFromName(std::string_view name) { return lobeTypeFromName(name, kLobes); }

}  // namespace anicoat
