// The parametric anisotropy model: remapping and its inverse, Eq. (1), the params file and its
// validation, edits and anisotropy transfer.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "anicoat/core/model/aniso_model.h"
#include "anicoat/core/framework/characteristic.h"
#include "anicoat/core/util/error.h"
#include "support/temp_dir.h"

using namespace anicoat;
using Catch::Matchers::Contains;

namespace {

AnisoModelParams sampleParams() {
    AnisoModelParams p;
    p.a1 = 3.0;
    p.sigmaTheta1 = degToRad(8.0);
    p.muPhi1 = degToRad(20.0);
    p.sigmaPhi1 = degToRad(70.0);
    p.a2 = 1.5;
    p.muTheta2 = degToRad(30.0);
    p.sigmaTheta2 = degToRad(10.0);
    p.muPhi2 = degToRad(60.0);
    p.sigmaPhi2 = degToRad(20.0);
    p.c = 2.0;
    p.w = -4.0;
    p.rhoRef = 0.02;
    return p;
}

// 1° azimuth steps: fine enough to locate peaks and widths to a fraction of a degree.
AngularGrid fineGrid() { return AngularGrid::uniformDeg(18, 5.0, 1, 15.0, 360, 1.0, 90.0); }

std::vector<double> azimuthalProfile(const AnisoModelParams& p, const AngularGrid& g, double theta_h) {
    std::vector<double> out;
    for (double phi : g.phi_h) out.push_back(evalAnisoModel(p, theta_h, phi));
    return out;
}

// Azimuth of the profile's maximum, refined by a parabola through the three top samples.
double peakAzimuth(const std::vector<double>& prof, const AngularGrid& g) {
    std::size_t j = 0;
    for (std::size_t k = 1; k < prof.size(); ++k)
        if (prof[k] > prof[j]) j = k;
    const std::size_t n = prof.size();
    const double a = prof[(j + n - 1) % n], b = prof[j], c = prof[(j + 1) % n];
    const double step = 2.0 * kPi / double(n);
    const double den = a - 2 * b + c;
    return wrapAzimuth(g.phi_h[j] + (den != 0 ? 0.5 * (a - c) / den : 0.0) * step);
}

// Full width at half maximum of the profile's excess over its minimum, in radians.
double fwhm(const std::vector<double>& prof) {
    const double lo = *std::min_element(prof.begin(), prof.end());
    const double hi = *std::max_element(prof.begin(), prof.end());
    const double half = 0.5 * (lo + hi);
    std::size_t above = 0;
    for (double v : prof) above += v >= half;
    return double(above) * 2.0 * kPi / double(prof.size());
}

Coating isotropicTarget() {
    Coating c;
    c.name = "iso";
    c.grid = AngularGrid::uniformDeg(18, 5.0, 3, 15.0, 24, 15.0, 90.0);
    c.tileWidthPx = c.tileHeightPx = 4;
    CharacteristicSlice ch;
    ch.phi_h = degToRad(135.0);
    for (std::size_t ih = 0; ih < c.grid.nTheta_h(); ++ih)
        for (std::size_t id = 0; id < c.grid.nTheta_d(); ++id) {
            const float v = float(0.05 + 20.0 * std::exp(-c.grid.theta_h[ih] * 6.0) / (1.0 + double(id)));
            Image img(4, 4, 3, v);
            img.at(1, 2, 0) = 2.0f * v;  // some texture, so that "untouched" is a real check
            ch.images.push_back(img);
        }
    c.characteristic = ch;
    return c;
}

}  // namespace

TEST_CASE("remap and unremap are exact inverses, the cosine clamp included", "[aniso_model]") {
    for (double thDeg : {0.0, 20.0, 60.0, 84.0, 85.0, 89.0})
        for (double rho : {0.0, 1e-4, 0.02, 1.0, 350.0})
            for (double ref : {0.0, 0.01, 2.0}) {
                const double th = degToRad(thDeg);
                const double v = remap(rho, th, ref);
                CHECK(unremap(v, th, ref) == Approx(rho).margin(1e-12).epsilon(1e-12));
            }
    // ρ = ρ_ref maps to 0; at θh = 85° cos²θh = 0.0076 is clamped to 0.01 (Nielsen et al. 2015).
    CHECK(remap(0.3, degToRad(40.0), 0.3) == Approx(0.0).margin(1e-15));
    CHECK(remapCosFactor(degToRad(85.0)) == 0.01);
    CHECK(remap(1.0, 0.0, 0.0) == Approx(std::log((1.0 + 1e-3) / 1e-3)));
}

TEST_CASE("the model is Eq. (1): Gaussian reference value, symmetry, heavy tails", "[aniso_model]") {
    AnisoModelParams p = sampleParams();
    const double th = degToRad(25.0), ph = degToRad(40.0);
    const double d1 = azimuthDifference(ph, p.muPhi1), d2 = azimuthDifference(ph, p.muPhi2);
    const double expected =
        p.a1 * std::exp(-th * th / (2 * p.sigmaTheta1 * p.sigmaTheta1) - d1 * d1 / (2 * p.sigmaPhi1 * p.sigmaPhi1)) +
        p.a2 * std::exp(-std::pow(th - p.muTheta2, 2) / (2 * p.sigmaTheta2 * p.sigmaTheta2) -
                        d2 * d2 / (2 * p.sigmaPhi2 * p.sigmaPhi2)) +
        p.c * std::exp(p.w * th);
    CHECK(evalAnisoModel(p, th, ph) == Approx(expected).epsilon(1e-13));
    // The azimuth difference wraps: φ and φ + 360° agree.
    CHECK(evalAnisoModel(p, th, ph + 2 * kPi) == Approx(evalAnisoModel(p, th, ph)).epsilon(1e-12));
    CHECK(evalAnisoModel(p, th, ph) != Approx(evalAnisoModel(p, th, ph + kPi)));

    p.symmetric = true;
    for (double phDeg = 0; phDeg < 360; phDeg += 7.5)
        CHECK(evalAnisoModel(p, th, degToRad(phDeg)) == Approx(evalAnisoModel(p, th, degToRad(phDeg + 180))));

    // Heavier tails: far from the lobe centre Cauchy > Student-t(4) > Gaussian, equal at the centre.
    AnisoModelParams g = sampleParams();
    g.c = 0.0;
    g.a1 = 0.0;
    AnisoModelParams cauchy = g, student = g;
    cauchy.lobe = lobeType<CauchyLobe>();
    student.lobe = lobeType<StudentTLobe>();
    const double far = g.muPhi2 + 4 * g.sigmaPhi2;
    CHECK(evalAnisoModel(cauchy, g.muTheta2, far) > evalAnisoModel(student, g.muTheta2, far));
    CHECK(evalAnisoModel(student, g.muTheta2, far) > 10 * evalAnisoModel(g, g.muTheta2, far));
    CHECK(evalAnisoModel(cauchy, g.muTheta2, g.muPhi2) == Approx(g.a2));
    CHECK(evalAnisoModel(student, g.muTheta2, g.muPhi2) == Approx(g.a2));
}

TEST_CASE("evaluateSlice is the unremapped model in anisoIndex layout", "[aniso_model]") {
    const AnisoModelParams p = sampleParams();
    const AngularGrid g = AngularGrid::paperDefault();
    const std::vector<double> s = evaluateSlice(p, g);
    REQUIRE(s.size() == g.nTheta_h() * g.nPhi_h());
    for (std::size_t ih = 0; ih < g.nTheta_h(); ih += 3)
        for (std::size_t ip = 0; ip < g.nPhi_h(); ip += 5) {
            const double v = s[g.anisoIndex(ih, ip)];
            CHECK(v >= p.rhoRef);  // all terms are >= 0, so the slice never drops below ρ_ref
            CHECK(remap(v, g.theta_h[ih], p.rhoRef) ==
                  Approx(evalAnisoModel(p, g.theta_h[ih], g.phi_h[ip])).epsilon(1e-10));
        }
}

TEST_CASE("params JSON round trip and atomic save", "[aniso_model]") {
    AnisoModelParams p = sampleParams();
    p.lobe = lobeType<StudentTLobe>();
    p.symmetric = true;
    p.nu = 6.0;
    FitSummary fs;
    fs.cost = 0.5;
    fs.rmseRemapped = 0.02;
    fs.iterations = 7;
    fs.starts = 8;
    const nlohmann::json j = paramsToJson(p, &fs);
    CHECK(j.at("version") == kAnisoParamsVersion);
    CHECK(j.at("params").at("muPhi2Deg").get<double>() == Approx(60.0));
    const AnisoModelParams q = paramsFromJson(j);
    CHECK(q.lobe == lobeType<StudentTLobe>());
    CHECK(q.symmetric);
    const AnisoParamBlock a = toBlock(p), b = toBlock(q);
    for (std::size_t i = 0; i < kAnisoParamCount; ++i) CHECK(b[i] == Approx(a[i]).epsilon(1e-14));
    FitSummary back;
    REQUIRE(fitSummaryFromJson(j, back));
    CHECK(back.iterations == 7);

    test::TempDir dir("params");
    saveParams(dir / "p.json", p, &fs);
    const AnisoModelParams r = loadParams(dir / "p.json");
    CHECK(toBlock(r)[kSigmaPhi2] == Approx(p.sigmaPhi2));
    std::size_t files = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir.path())) files += e.is_regular_file();
    CHECK(files == 1);  // no temporary left behind
}

TEST_CASE("a bad params file is rejected with a message naming the field", "[aniso_model]") {
    const nlohmann::json good = paramsToJson(sampleParams());
    auto rejects = [](const nlohmann::json& j, const std::string& field) {
        CHECK_THROWS_WITH(paramsFromJson(j), Contains("'" + field + "'"));
        CHECK_THROWS_AS(paramsFromJson(j), FormatError);
    };
    for (const char* key : {"a1", "sigmaTheta1Deg", "muPhi1Deg", "sigmaPhi1Deg", "a2", "muTheta2Deg", "sigmaTheta2Deg",
                            "muPhi2Deg", "sigmaPhi2Deg", "c", "wPerDeg"}) {
        nlohmann::json j = good;
        j["params"].erase(key);
        rejects(j, std::string("params.") + key);
    }
    for (const char* key : {"version", "lobe", "symmetric", "rhoRef", "params"}) {
        nlohmann::json j = good;
        j.erase(key);
        rejects(j, key);
    }
    nlohmann::json j = good;
    j["params"]["sigmaPhi2Deg"] = -5.0;
    rejects(j, "params.sigmaPhi2Deg");
    j = good;
    j["params"]["a2"] = 1000.0;
    rejects(j, "params.a2");
    j = good;
    j["params"]["muTheta2Deg"] = "thirty";
    rejects(j, "params.muTheta2Deg");
    j = good;
    j["version"] = 2;
    rejects(j, "version");
    j = good;
    j["lobe"] = "lorentz";
    rejects(j, "lobe");
    j = good;
    j["nu"] = 0.5;
    rejects(j, "nu");
    j = good;
    j["rhoRef"] = -1.0;
    rejects(j, "rhoRef");

    test::TempDir dir("badparams");
    { std::ofstream(dir / "broken.json") << "{ \"version\": 1, "; }
    CHECK_THROWS_AS(loadParams(dir / "broken.json"), FormatError);
    CHECK_THROWS_WITH(loadParams(dir / "broken.json"), Contains("broken.json"));
    CHECK_THROWS_AS(loadParams(dir / "missing.json"), IoError);
    {
        nlohmann::json k = good;
        k["params"].erase("c");
        std::ofstream(dir / "noc.json") << k.dump();
    }
    CHECK_THROWS_WITH(loadParams(dir / "noc.json"), Contains("noc.json") && Contains("'params.c'"));
}

TEST_CASE("each edit changes what it says", "[aniso_model]") {
    const AngularGrid g = fineGrid();
    AnisoModelParams p = sampleParams();
    p.a1 = 0.5;  // keep the specular lobe out of the azimuthal profile at θh = μθ2
    const double th = p.muTheta2;
    const double peak0 = peakAzimuth(azimuthalProfile(p, g, th), g);
    CHECK(radToDeg(azimuthDifference(peak0, p.muPhi2)) == Approx(0.0).margin(1.0));

    SECTION("moving muPhi2 moves the azimuthal peak by that angle") {
        AnisoModelParams q = p;
        setParam(q, "muPhi2", radToDeg(p.muPhi2) + 50.0);
        const double peak = peakAzimuth(azimuthalProfile(q, g, th), g);
        CHECK(radToDeg(azimuthDifference(peak, peak0)) == Approx(50.0).margin(0.5));
        setParam(q, "muPhi2Deg", 350.0);  // the JSON key works too
        CHECK(radToDeg(q.muPhi2) == Approx(350.0));
    }
    SECTION("scaling sigmaPhi2 widens the azimuthal highlight by that factor") {
        AnisoModelParams q = p;
        q.a1 = 0.0;
        AnisoModelParams wide = q;
        scaleWidth(wide, 1.5);
        CHECK(wide.sigmaPhi2 == Approx(1.5 * q.sigmaPhi2));
        const double w0 = fwhm(azimuthalProfile(q, g, th)), w1 = fwhm(azimuthalProfile(wide, g, th));
        CHECK(w1 / w0 == Approx(1.5).epsilon(0.04));  // ±1 sample of the 1° grid on a ~47° width
    }
    SECTION("scaling the intensity scales the highlight's remapped height") {
        AnisoModelParams q = p;
        scaleIntensity(q, 2.0);
        const auto a = azimuthalProfile(p, g, th), b = azimuthalProfile(q, g, th);
        const double ha = *std::max_element(a.begin(), a.end()) - evalAnisoModel(p, th, p.muPhi2 + kPi);
        const double hb = *std::max_element(b.begin(), b.end()) - evalAnisoModel(q, th, q.muPhi2 + kPi);
        CHECK(hb / ha == Approx(2.0).epsilon(0.01));
        // and the linear slice gets brighter at the peak, not elsewhere
        CHECK(unremap(b[60], th, q.rhoRef) > 1.5 * unremap(a[60], th, p.rhoRef));
        CHECK(unremap(b[240], th, q.rhoRef) == Approx(unremap(a[240], th, p.rhoRef)).epsilon(0.01));
    }
    SECTION("rotating moves both lobes") {
        AnisoModelParams q = p;
        rotate(q, degToRad(-90.0));
        CHECK(radToDeg(q.muPhi2) == Approx(330.0));
        CHECK(radToDeg(q.muPhi1) == Approx(290.0));
        const double peak = peakAzimuth(azimuthalProfile(q, g, th), g);
        CHECK(radToDeg(azimuthDifference(peak, peak0)) == Approx(-90.0).margin(0.5));
    }
    SECTION("a width edit out of bounds is refused and leaves the params unchanged") {
        AnisoModelParams q = p;
        // 20° × 10^4 = 2·10^5°, past the 10^5° ceiling of a flat lobe.
        CHECK_THROWS_WITH(scaleWidth(q, 1e4), Contains("sigmaPhi2"));
        CHECK(q == p);
        CHECK_THROWS_WITH(setParam(q, "sigmaTheta2", -3.0), Contains("sigmaTheta2"));
        CHECK_THROWS_WITH(setParam(q, "bogus", 1.0), Contains("bogus"));
        CHECK_THROWS_AS(setParam(q, "bogus", 1.0), ValueError);
        CHECK(q == p);
    }
}

TEST_CASE("transfer makes the isotropic target peak where the source did and keeps its characteristic slice",
          "[aniso_model]") {
    const Coating target = isotropicTarget();
    AnisoModelParams src = sampleParams();  // azimuthal highlight at φ = 60°
    src.a1 = 0.5;

    auto checkResult = [&](const Coating& out, double intensity) {
        REQUIRE(out.anisotropic);
        REQUIRE(out.characteristic);
        // characteristic images bit-identical
        REQUIRE(out.characteristic->images.size() == target.characteristic->images.size());
        for (std::size_t i = 0; i < out.characteristic->images.size(); ++i)
            CHECK(out.characteristic->images[i] == target.characteristic->images[i]);
        CHECK_NOTHROW(out.validate());
        const AngularGrid& g = out.grid;
        const long ih = AngularGrid::findIndex(g.theta_h, degToRad(30.0));
        REQUIRE(ih >= 0);
        std::size_t best = 0;
        for (std::size_t ip = 1; ip < g.nPhi_h(); ++ip)
            if (out.anisotropic->values[g.anisoIndex(ih, ip)] > out.anisotropic->values[g.anisoIndex(ih, best)])
                best = ip;
        CHECK(radToDeg(g.phi_h[best]) == Approx(60.0));
        // At the new characteristic azimuth the slice equals intensity · B_C(θh, θd = 0).
        const long jc = AngularGrid::findIndex(g.phi_h, out.characteristic->phi_h);
        REQUIRE(jc >= 0);
        for (std::size_t i = 0; i < g.nTheta_h(); ++i)
            CHECK(out.anisotropic->values[g.anisoIndex(i, jc)] ==
                  Approx(intensity * meanLuminance(target.characteristic->images[g.charIndex(i, 0)])).epsilon(1e-9));
    };

    SECTION("from params") {
        const Coating out = transferAnisotropy(src, target, 1.0);
        checkResult(out, 1.0);
        const Coating twice = transferAnisotropy(src, target, 2.0);
        checkResult(twice, 2.0);
        for (std::size_t k = 0; k < out.anisotropic->values.size(); ++k)
            CHECK(twice.anisotropic->values[k] == Approx(2.0 * out.anisotropic->values[k]));
    }
    SECTION("from a measured slice on another grid") {
        const AngularGrid sg = AngularGrid::uniformDeg(9, 10.0, 1, 15.0, 36, 10.0, 90.0);
        AnisotropicSlice s;
        s.values = evaluateSlice(src, sg);
        checkResult(transferAnisotropy(sg, s, target, 1.0), 1.0);
    }
    SECTION("bad inputs") {
        Coating none = target;
        none.characteristic.reset();
        CHECK_THROWS_WITH(transferAnisotropy(src, none, 1.0), Contains("characteristic"));
        CHECK_THROWS_WITH(transferAnisotropy(src, target, 0.0), Contains("intensity"));
    }
}
