// The lobes of the parametric anisotropy model as an open set: every lobe of the list (and one
// defined in the tests, tests/support/test_lobe.h) meets the Lobe contract, and the test lobe
// works through the model's evaluation and the params file with no edit to the library.
#include <catch2/catch.hpp>

#include <cmath>
#include <tuple>

#include <nlohmann/json.hpp>

#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/util/error.h"
#include "support/temp_dir.h"
#include "support/test_lobe.h"

using namespace anicoat;
using Catch::Matchers::Contains;

namespace {

// A first-order dual number: enough of a scalar for every lobe's eval<T>, whose derivative
// checks the trait's hand-written slope.
struct Dual {
    double a = 0.0, v = 0.0;
    Dual() = default;
    Dual(double x) : a(x) {}  // NOLINT: a constant, as T(1.0) in the traits
    Dual(double x, double dx) : a(x), v(dx) {}
};
Dual operator+(Dual x, Dual y) { return {x.a + y.a, x.v + y.v}; }
Dual operator*(Dual x, Dual y) { return {x.a * y.a, x.v * y.a + x.a * y.v}; }
Dual operator/(Dual x, Dual y) { return {x.a / y.a, (x.v * y.a - x.a * y.v) / (y.a * y.a)}; }
Dual exp(Dual x) { return {std::exp(x.a), std::exp(x.a) * x.v}; }
Dual pow(Dual x, double e) { return {std::pow(x.a, e), e * std::pow(x.a, e - 1.0) * x.v}; }

// The Lobe contract of one trait, at several ν: L(0) = 1, decreasing, slope = dL/d(r²) of eval,
// inverse inverts eval, L(halfWidth²) = 1/2, and the compiled profile is the trait.
template <Lobe L>
void checkLobeContract() {
    INFO(L::kName);
    const LobeProfile& prof = lobeType<L>().profile();
    CHECK(std::string_view(prof.name) == L::kName);
    for (double nu : {1.5, 4.0, 30.0}) {
        INFO("nu " << nu);
        CHECK(L::template eval<double>(0.0, nu) == 1.0);
        double prev = 1.0;
        for (double r2 : {0.01, 0.3, 1.0, 2.5, 7.0, 30.0}) {
            const double value = L::template eval<double>(r2, nu);
            CHECK(value < prev);
            prev = value;
            const Dual d = L::template eval<Dual>(Dual(r2, 1.0), nu);
            CHECK(d.a == Approx(value).epsilon(1e-14));
            CHECK(L::slope(r2, value, nu) == Approx(d.v).epsilon(1e-12));
            CHECK(L::inverse(value, nu) == Approx(r2).epsilon(1e-9));
            double v = 0, s = 0;
            prof.valuesAndSlopes(&r2, 1, nu, &v, &s);
            CHECK(v == value);
            CHECK(s == L::slope(r2, value, nu));
            CHECK(prof.value(r2, nu) == value);
            CHECK(evalLobe(lobeType<L>(), r2, nu) == value);
        }
        const double h = L::halfWidth(nu);
        CHECK(L::template eval<double>(h * h, nu) == Approx(0.5).epsilon(1e-12));
        if (!L::kUsesNu) CHECK(L::template eval<double>(2.0, nu) == L::template eval<double>(2.0, 4.0));
    }
}

template <class... Ls>
void checkList(LobeList<Ls...>) {
    (checkLobeContract<Ls>(), ...);
}

AnisoModelParams sampleParams(LobeType lobe) {
    AnisoModelParams p;
    p.lobe = lobe;
    p.muPhi1 = degToRad(20.0);
    p.muPhi2 = degToRad(60.0);
    p.rhoRef = 0.02;
    return p;
}

}  // namespace

TEST_CASE("every lobe of the list and the test lobe meet the lobe contract", "[aniso_model][lobes]") {
    checkList(test::TestLobes{});
    CHECK(test::TestLobes::kCount == BuiltinLobes::kCount + 1);
}

TEST_CASE("lobe names come from the list: parser, aliases, messages", "[aniso_model][lobes]") {
    CHECK(lobeNames(kLobes) == "gaussian, cauchy, student-t");
    for (LobeType l : kLobes) CHECK(lobeTypeFromName(l.name()) == l);
    CHECK(lobeTypeFromName("t") == lobeType<StudentTLobe>());
    CHECK(lobeType<GaussianLobe>() != lobeType<CauchyLobe>());
    CHECK_THROWS_WITH(lobeTypeFromName("cauchy-squared"),
                      Contains("'cauchy-squared'") && Contains("gaussian, cauchy, student-t"));
    CHECK(lobeTypeFromName("cauchy-squared", test::TestLobes::kTypes) == lobeType<test::CauchySquaredLobe>());
}

TEST_CASE("a lobe defined outside the library evaluates Eq. (1) and survives the params file", "[aniso_model][lobes]") {
    const LobeType lobe = lobeType<test::CauchySquaredLobe>();
    const AnisoModelParams p = sampleParams(lobe);
    // Eq. (1) written out with the squared Cauchy profile.
    auto L = [](double r2) { return 1.0 / ((1.0 + r2) * (1.0 + r2)); };
    for (double thDeg : {0.0, 12.0, 30.0, 55.0})
        for (double phDeg : {0.0, 45.0, 200.0}) {
            const double th = degToRad(thDeg), ph = degToRad(phDeg);
            const double u1 = th / p.sigmaTheta1, d1 = azimuthDifference(ph, p.muPhi1) / p.sigmaPhi1;
            const double u2 = (th - p.muTheta2) / p.sigmaTheta2, d2 = azimuthDifference(ph, p.muPhi2) / p.sigmaPhi2;
            const double expect = p.a1 * L(u1 * u1 + d1 * d1) + p.a2 * L(u2 * u2 + d2 * d2) + p.c * std::exp(p.w * th);
            CHECK(evalAnisoModel(p, th, ph) == Approx(expect).epsilon(1e-12));
        }
    // The params file: written by name, read back with the list that holds the lobe; the built-in
    // list alone rejects it, naming the field and the value.
    test::TempDir dir("testlobe");
    saveParams(dir / "p.json", p);
    const AnisoModelParams back = loadParams(dir / "p.json", test::TestLobes::kTypes);
    CHECK(back == p);
    CHECK(paramsToJson(p).at("lobe") == "cauchy-squared");
    CHECK_THROWS_WITH(loadParams(dir / "p.json"),
                      Contains("p.json") && Contains("'lobe'") && Contains("cauchy-squared"));
}
