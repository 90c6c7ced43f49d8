// Compiled by ctest, never linked: a lobe trait that forgets one of the functions of the Lobe
// concept (here `inverse`, which the fit's data guess needs) must be rejected by the compiler
// when it is put on a lobe list; with ANICOAT_COMPLETE_LOBE the same trait is complete and compiles.
#include <cmath>
#include <string_view>

#include "anicoat/core/model/lobes.h"

struct ForgetfulLobe {
    static constexpr std::string_view kName = "forgetful";
    static constexpr bool kUsesNu = false;
    template <class T>
    static T eval(T r2, double) {
        return T(1.0) / (T(1.0) + r2 * r2);
    }
    static double slope(double r2, double value, double) { return -2.0 * r2 * value * value; }
#ifdef ANICOAT_COMPLETE_LOBE
    static double inverse(double q, double) { return std::sqrt(1.0 / q - 1.0); }
#endif
    static double halfWidth(double) { return 1.0; }
};

using Extended = anicoat::BuiltinLobes::With<ForgetfulLobe>;
static_assert(Extended::kCount == anicoat::BuiltinLobes::kCount + 1);
