// The lobe of the parametric anisotropy model as an open set: a lobe is a trait type (the `Lobe`
// concept), a LobeType is a handle to its compiled profile, and a LobeList is the one list that
// the params file, the CLI, the viewer and the fit iterate. There is no switch over lobes: a new
// one is a struct that satisfies the concept plus its entry in a list (lobes.h, docs/development.md).
#pragma once

#include <array>
#include <concepts>
#include <cstddef>
#include <type_traits>
#include <span>
#include <string>
#include <string_view>

namespace anicoat {

// What a lobe provides. L(r²) is the profile with L(0) = 1, r² = u² + v² in units of the lobe's σ
// (Filip et al. 2021, Eq. (1) for the Gaussian); ν is the Student-t degrees of freedom, passed to
// every lobe and ignored by those with kUsesNu = false.
//   kName      the params file and CLI word (a string literal: it is handed out as a C string)
//   kUsesNu    whether ν changes the shape (the viewer shows ν, the fit passes it)
//   eval<T>    L(r²) on any scalar (double, automatic-differentiation jets, the tests' duals)
//   slope      dL/d(r²) at r², given value = L(r²) (the fit's hand-written Jacobian)
//   inverse    r² with L(r²) = q for q in (0, 1) (the fit's data guess)
//   halfWidth  half width at half maximum in units of σ, the r with L(r²) = 1/2
// Optional: kAliases, further words the parser accepts.
template <class L>
concept Lobe = requires(double r2, double value, double q, double nu) {
    { L::kName } -> std::convertible_to<std::string_view>;
    { L::kUsesNu } -> std::convertible_to<bool>;
    { L::template eval<double>(r2, nu) } -> std::same_as<double>;
    { L::slope(r2, value, nu) } -> std::same_as<double>;
    { L::inverse(q, nu) } -> std::same_as<double>;
    { L::halfWidth(nu) } -> std::same_as<double>;
};

// A lobe's functions on doubles, compiled once per trait (makeLobeProfile).
struct LobeProfile {
    const char* name;
    std::span<const std::string_view> aliases;
    bool usesNu;
    double (*value)(double r2, double nu);
    // L and dL/d(r²) of n values at once: the fit's inner loop makes one indirect call per row.
    void (*valuesAndSlopes)(const double* r2, std::size_t n, double nu, double* value, double* slope);
    double (*inverse)(double q, double nu);
    double (*halfWidth)(double nu);
};

namespace detail {

template <Lobe L>
constexpr std::span<const std::string_view> lobeAliases() {
    if constexpr (requires { L::kAliases; }) return std::span<const std::string_view>(L::kAliases);
    else return {};
}

template <Lobe L>
constexpr LobeProfile makeLobeProfile() {
    return LobeProfile{
        L::kName.data(),
        lobeAliases<L>(),
        L::kUsesNu,
        [](double r2, double nu) { return L::template eval<double>(r2, nu); },
        [](const double* r2, std::size_t n, double nu, double* value, double* slope) {
            for (std::size_t i = 0; i < n; ++i) {
                value[i] = L::template eval<double>(r2[i], nu);
                slope[i] = L::slope(r2[i], value[i], nu);
            }
        },
        [](double q, double nu) { return L::inverse(q, nu); },
        [](double nu) { return L::halfWidth(nu); },
    };
}

// One profile per trait for the whole program (an inline variable: one address in every unit).
template <Lobe L>
inline constexpr LobeProfile kLobeProfile = makeLobeProfile<L>();

}  // namespace detail

// Which lobe a model uses: a handle to the lobe's profile, compared by identity. Made from a
// trait with lobeType<L>() or from a name with lobeTypeFromName.
class LobeType {
public:
    constexpr const LobeProfile& profile() const { return *m_profile; }
    constexpr const char* name() const { return m_profile->name; }
    constexpr bool usesNu() const { return m_profile->usesNu; }
    constexpr bool operator==(const LobeType& o) const { return m_profile == o.m_profile; }

    template <Lobe L>
    friend constexpr LobeType lobeType();

private:
    constexpr explicit LobeType(const LobeProfile* p) : m_profile(p) {}
    const LobeProfile* m_profile;
};

template <Lobe L>
constexpr LobeType lobeType() {
    return LobeType(&detail::kLobeProfile<L>);
}

// A list of lobe traits: kTypes is what the parser, the CLI help, the viewer and fitBestLobe
// iterate. Every entry must satisfy Lobe (a trait that lacks a function does not compile) and the
// names must differ.
template <class... Ls>
struct LobeList {
    // Fails with this message, the compiler's note naming the function the trait lacks (ctest
    // core.lobe_concept.forgotten_function_fails keeps it so).
    static_assert((Lobe<Ls> && ...), "every entry of a lobe list must satisfy the Lobe concept (lobe.h)");
    static constexpr std::size_t kCount = sizeof...(Ls);
    static constexpr std::array<LobeType, kCount> kTypes = {lobeType<Ls>()...};
    static constexpr std::array<std::string_view, kCount> kNames = {std::string_view(Ls::kName)...};
    template <class... More>
    using With = LobeList<Ls..., More...>;

    static constexpr bool namesDistinct() {
        for (std::size_t i = 0; i < kCount; ++i)
            for (std::size_t j = i + 1; j < kCount; ++j)
                if (kNames[i] == kNames[j]) return false;
        return true;
    }
    static_assert(kCount > 0, "a lobe list needs at least one lobe");
    static_assert(namesDistinct(), "two lobes of the list share a name");
};

const char* lobeTypeName(LobeType lobe);
// The lobe of `lobes` named `name` (or one of its aliases); ValueError naming the accepted names.
LobeType lobeTypeFromName(std::string_view name, std::span<const LobeType> lobes);
// "gaussian, cauchy, student-t": the names of `lobes`, for help texts and messages.
std::string lobeNames(std::span<const LobeType> lobes, std::string_view separator = ", ");

// The value part of a scalar: itself for double, the `a` member for an automatic-differentiation
// jet (ceres::Jet), found without including Ceres.
inline double scalarPart(double x) { return x; }
template <class J>
auto scalarPart(const J& j) -> decltype(double(j.a)) {
    return j.a;
}

// L(r²) of a lobe chosen at run time. On doubles exactly the trait's eval; on a first-order
// automatic-differentiation jet (ceres::Jet) its value and dL/d(r²) chained onto r²'s
// derivatives (each trait's slope is checked against its eval<T> in the model's tests).
template <class T>
T evalLobe(LobeType lobe, const T& r2, double nu) {
    if constexpr (std::is_same_v<T, double>) {
        return lobe.profile().value(r2, nu);
    } else {
        const double x = scalarPart(r2);
        double value = 0.0, slope = 0.0;
        lobe.profile().valuesAndSlopes(&x, 1, nu, &value, &slope);
        return T(value) + slope * (r2 - T(x));
    }
}

}  // namespace anicoat
