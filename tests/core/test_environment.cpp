// Environment maps: the Mitsuba 3 mapping, loading and its errors, the median-cut lights, the
// clear coat's Fresnel, and the CPU reference under an environment (white furnace, mapping).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/shading/cpu_render.h"
#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/shading/environment.h"
#include "anicoat/core/util/error.h"
#include "support/error_message.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/geometry/mesh.h"
#include "anicoat/core/synth/synth.h"
#include "support/test_coating.h"

using namespace anicoat;

namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("anicoat_env_test_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d / name;
}

Image constantImage(int w, int h, float v) { return Image(w, h, 3, v); }

// The analytic test coating with every texel set to one value: a constant BRDF.
Coating constantCoating(float brdf) {
    Coating c = test::analyticCoating(8, 0.0);
    auto fill = [&](std::vector<Image>& images) {
        for (Image& im : images)
            for (float& v : im.values()) v = brdf;
    };
    if (c.full) fill(c.full->images);
    if (c.characteristic) fill(c.characteristic->images);
    if (c.anisotropic)
        for (double& v : c.anisotropic->values) v = brdf;
    return c;
}

// The scene of the CPU checks: the unit sphere seen from +z.
ShadingSettings sphereScene() {
    ShadingSettings s;
    s.camera.eye = {0.0, 0.0, 4.2};
    s.camera.fovYDeg = 32.0;
    s.light.intensity = 0.0;
    s.metresPerUnit = 0.005;
    return s;
}

}  // namespace

TEST_CASE("The environment mapping is Mitsuba 3's envmap mapping", "[environment]") {
    // The worked example of docs/renderer.md: −z is u = 0 (the left edge), +x u = 1/4, +z the
    // centre column u = 1/2, −x u = 3/4; straight up v = 0 (the top row), the horizon v = 1/2.
    CHECK(envDirectionToUv({0, 0, -1}).x == Approx(0.0).margin(1e-12));
    CHECK(envDirectionToUv({1, 0, 0}).x == Approx(0.25));
    CHECK(envDirectionToUv({0, 0, 1}).x == Approx(0.5));
    CHECK(envDirectionToUv({-1, 0, 0}).x == Approx(0.75));
    CHECK(envDirectionToUv({1, 0, 0}).y == Approx(0.5));
    CHECK(envDirectionToUv({0, 1, 0}).y == Approx(0.0).margin(1e-12));
    CHECK(envDirectionToUv({0, -1, 0}).y == Approx(1.0));
    const glm::dvec3 d = glm::normalize(glm::dvec3(0.3, 0.5, -0.8));
    const glm::dvec3 back = envUvToDirection(envDirectionToUv(d));
    CHECK(glm::length(back - d) < 1e-12);
    // A rotation of 90° about +y turns the map's −z (u = 0) to the world's −x.
    CHECK(glm::length(envToWorld({0, 0, -1}, degToRad(90.0)) - glm::dvec3(-1, 0, 0)) < 1e-12);
    CHECK(glm::length(envToLocal(envToWorld(d, 0.7), 0.7) - d) < 1e-12);
}

TEST_CASE("Bad environment files give one clear line naming the file", "[environment]") {
    const fs::path missing = scratch("missing.exr");
    std::string m = test::errorMessageOf([&] { loadEnvironment(missing.string()); });
    CHECK(m.find(missing.string()) != std::string::npos);
    const fs::path broken = scratch("broken.exr");
    std::ofstream(broken) << "not an image";
    m = test::errorMessageOf([&] { loadEnvironment(broken.string()); });
    INFO(m);
    CHECK(m.find(broken.string()) != std::string::npos);
    const fs::path square = scratch("square.exr");
    writeExr(square, constantImage(64, 64, 1.0f), PixelStorage::Float);
    m = test::errorMessageOf([&] { loadEnvironment(square.string()); });
    CHECK(m.find(square.string()) != std::string::npos);
    CHECK(m.find("2:1") != std::string::npos);
    Image bad = constantImage(64, 32, 1.0f);
    bad.at(5, 7, 1) = std::nanf("");
    const fs::path nan = scratch("nan.exr");
    writeExr(nan, bad, PixelStorage::Float);
    m = test::errorMessageOf([&] { loadEnvironment(nan.string()); });
    CHECK(m.find(nan.string()) != std::string::npos);
    CHECK(m.find("NaN") != std::string::npos);
    bad.at(5, 7, 1) = -0.5f;
    const fs::path neg = scratch("negative.exr");
    writeExr(neg, bad, PixelStorage::Float);
    m = test::errorMessageOf([&] { loadEnvironment(neg.string()); });
    CHECK(m.find(neg.string()) != std::string::npos);
    CHECK(m.find("negative") != std::string::npos);
    for (const std::string& s : {m}) CHECK(s.find('\n') == std::string::npos);
    m = test::errorMessageOf([&] { loadEnvironment("no-such-name"); });
    CHECK(m.find("no-such-name") != std::string::npos);
    CHECK(m.find("studio") != std::string::npos);  // lists the names
    fs::remove_all(scratch("").parent_path());
}

TEST_CASE("The studio and a good file load with a full mip chain", "[environment]") {
    const auto studio = loadEnvironment("studio");
    CHECK(studio->width() == 2 * studio->height());
    CHECK(studio->levels.back().height() == 1);
    // Every level keeps the mean (area averages).
    double m0 = 0.0, mL = 0.0;
    for (float v : studio->levels[0].values()) m0 += v;
    for (float v : studio->levels.back().values()) mL += v;
    m0 /= static_cast<double>(studio->levels[0].values().size());
    mL /= static_cast<double>(studio->levels.back().values().size());
    CHECK(mL == Approx(m0).epsilon(1e-4));
    const fs::path file = scratch("grey.hdr");
    writeExr(file.parent_path() / "grey.exr", constantImage(32, 16, 0.5f), PixelStorage::Float);
    const auto env = loadEnvironment((file.parent_path() / "grey.exr").string());
    CHECK(env->radiance({0.3, 0.4, 0.5}, 0.0).y == Approx(0.5));
    fs::remove_all(file.parent_path());
}

TEST_CASE("Median cut lights hold the map's energy, deterministically, and rotate with it", "[environment]") {
    const auto env = makeEnvironment(constantImage(128, 64, 1.0f), "constant");
    for (int n : {1, 16, 100, 256}) {
        const auto lights = environmentLights(*env, n, 0.0, 1.0);
        REQUIRE(static_cast<int>(lights.size()) == n);
        glm::dvec3 sum(0.0);
        for (const auto& l : lights) sum += l.irradiance;
        CHECK(sum.x == Approx(4.0 * kPi).epsilon(1e-9));  // ∫ 1 dω over the sphere
    }
    const auto studio = studioEnvironment();
    const auto a = environmentLights(*studio, 64, 0.0, 2.0), b = environmentLights(*studio, 64, 0.0, 2.0);
    const auto full = environmentLights(*studio, 64, 2.0 * kPi, 2.0);
    const auto half = environmentLights(*studio, 64, kPi, 2.0);
    double same = 0.0, moved = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        CHECK(a[i].direction == b[i].direction);
        CHECK(a[i].irradiance == b[i].irradiance);
        same = std::max(same, glm::length(full[i].direction - a[i].direction));
        moved = std::max(moved, glm::length(half[i].direction - a[i].direction));
        CHECK(half[i].irradiance == a[i].irradiance);
    }
    CHECK(same < 1e-12);
    CHECK(moved > 0.5);
}

TEST_CASE("Fresnel of the clear coat is exact for a dielectric", "[environment]") {
    // Normal incidence: ((n − 1) / (n + 1))² = 0.04 for n = 1.5; grazing: 1.
    CHECK(fresnelDielectric(1.0, 1.5) == Approx(0.04));
    CHECK(fresnelDielectric(0.0, 1.5) == Approx(1.0));
    // Brewster's angle (tan θB = n): the p term vanishes, F = rs² / 2.
    const double tb = std::atan(1.5), ct = std::cos(std::asin(std::sin(tb) / 1.5));
    const double rs = (std::cos(tb) - 1.5 * ct) / (std::cos(tb) + 1.5 * ct);
    CHECK(fresnelDielectric(std::cos(tb), 1.5) == Approx(0.5 * rs * rs));
}

TEST_CASE("White furnace on the CPU reference", "[environment]") {
    // A constant environment of radiance 1 and a constant BRDF 1/π: every lit pixel reflects 1.
    const Coating coating = constantCoating(static_cast<float>(1.0 / kPi));
    const CpuShadingData data(coating, referenceTable(coating.grid));
    ShadingSettings s = sphereScene();
    s.environment = makeEnvironment(constantImage(256, 128, 1.0f), "furnace");
    const int size = 96;
    for (int n : {64, 256, 1024}) {
        s.lights = environmentLights(*s.environment, n, 0.0, 1.0);
        s.coat.enabled = false;
        std::vector<unsigned char> cov;
        const Image img = renderSphereCpu(data, s, size, size, &cov);
        double sum = 0.0, worst = 0.0;
        int count = 0;
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x)
                if (cov[y * size + x]) {
                    const double v = img.at(x, y, 1);
                    sum += v;
                    worst = std::max(worst, std::fabs(v - 1.0));
                    ++count;
                }
        WARN("furnace, " << n << " lights: mean " << sum / count << ", worst |L - 1| " << worst);
        CHECK(sum / count == Approx(1.0).margin(n >= 256 ? 0.002 : 0.005));
        CHECK(worst < (n >= 256 ? 0.01 : 0.04));
        // With the coat: reflected F + transmitted (1 − F) ∫ (1 − F_i) f cos stays ≤ 1.
        s.coat.enabled = true;
        const Image coated = renderSphereCpu(data, s, size, size, &cov);
        double most = 0.0;
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x)
                if (cov[y * size + x]) most = std::max(most, static_cast<double>(coated.at(x, y, 1)));
        WARN("furnace with coat, " << n << " lights: brightest " << most);
        CHECK(most <= 1.0 + worst);
        CHECK(most > 0.5);
    }
}

TEST_CASE("The coat reflects a bright patch where the mapping says (CPU)", "[environment]") {
    const Coating coating = constantCoating(0.0f);
    const CpuShadingData data(coating, referenceTable(coating.grid));
    for (double rotDeg : {0.0, -60.0}) {
        ShadingSettings s = sphereScene();
        Image map = constantImage(256, 128, 0.0f);
        // The patch around u = 0.30, v = 0.40: direction (sinθ sinφ, cosθ, −sinθ cosφ).
        for (int y = 50; y < 53; ++y)
            for (int x = 76; x < 79; ++x)
                for (int c = 0; c < 3; ++c) map.at(x, y, c) = 1000.0f;
        s.environment = makeEnvironment(map, "patch");
        s.environmentRotationDeg = rotDeg;
        s.coat.enabled = true;
        s.coat.roughness = 0.0;
        const glm::dvec3 d = envToWorld(envUvToDirection({77.5 / 256, 51.5 / 128}), degToRad(rotDeg));
        // The sphere point that mirrors the eye into d: n = normalize(ωo + d), p = n.
        glm::dvec3 n = glm::normalize(s.camera.eye);
        for (int i = 0; i < 100; ++i) n = glm::normalize(glm::normalize(s.camera.eye - n) + d);
        const int size = 128;
        const glm::dvec3 fwd = glm::normalize(s.camera.target - s.camera.eye);
        const glm::dvec3 right = glm::normalize(glm::cross(fwd, s.camera.up)), up = glm::cross(right, fwd);
        const double ty = std::tan(degToRad(s.camera.fovYDeg) * 0.5);
        const glm::dvec3 rel = n - s.camera.eye;
        const double ex = (glm::dot(rel, right) / (glm::dot(rel, fwd) * ty) + 1.0) * 0.5 * size;
        const double ey = (1.0 - glm::dot(rel, up) / (glm::dot(rel, fwd) * ty)) * 0.5 * size;
        const Image img = renderSphereCpu(data, s, size, size);
        int bx = 0, by = 0;
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x)
                if (img.at(x, y, 1) > img.at(bx, by, 1)) bx = x, by = y;
        WARN("rotation " << rotDeg << ": patch reflection expected at (" << ex << ", " << ey << "), brightest pixel ("
                         << bx + 0.5 << ", " << by + 0.5 << ")");
        CHECK(img.at(bx, by, 1) > 1.0);
        CHECK(std::hypot(bx + 0.5 - ex, by + 0.5 - ey) < 2.5);
    }
}

TEST_CASE("The manifest says whether the images contain the top-surface reflection", "[environment][dataset][long]") {
    const fs::path dir = scratch("coat");
    saveCoating(test::analyticCoating(8, 0.0), dir);
    CHECK_FALSE(loadCoating(dir).topSurfaceReflection.has_value());  // absent: the default (true)
    const fs::path manifest = dir / "coating.json";
    REQUIRE(fs::is_regular_file(manifest));
    auto edit = [&](const std::string& value) {
        std::ifstream in(manifest);
        nlohmann::json m = nlohmann::json::parse(in);
        m["top_surface_reflection"] = nlohmann::json::parse(value);
        std::ofstream(manifest) << m.dump(2);
    };
    edit("false");
    REQUIRE(loadCoating(dir).topSurfaceReflection.has_value());
    CHECK_FALSE(*loadCoating(dir).topSurfaceReflection);
    edit("true");
    CHECK(*loadCoating(dir).topSurfaceReflection);
    edit("\"yes\"");
    const std::string m = test::errorMessageOf([&] { loadCoating(dir); });
    CHECK(m.find("coating.json") != std::string::npos);
    fs::remove_all(dir.parent_path());
}

TEST_CASE("Coat-free data with the analytic coat matches the simulator's coat-included data", "[environment][synth]") {
    // The same flake coating written both ways (SynthParams::topReflection), its characteristic
    // slice rendered in the isotropic mode under the point light: coat-included data without
    // the renderer's coat against coat-free data with it (same IOR and GGX α).
    SynthOptions o;
    o.sizePx = 24;
    o.seed = 3;
    auto render = [&](const Coating& c, bool coat, double alpha, double ior) {
        const CpuShadingData data(c, modeTable(c, RenderMode::Isotropic));
        ShadingSettings s = sphereScene();
        s.light.position = {2.0, 2.5, 4.0};
        s.light.intensity = 30.0;
        // The tile means (a tile is 1 mm, a pixel 1 cm; no footprint statistics): the check is
        // about the lobes; the sparkle differs between the two runs because each picks its own
        // characteristic azimuth φ* from its anisotropic slice.
        s.metresPerUnit = 0.5;
        s.footprintStatistics = false;
        s.coat.enabled = coat;
        s.coat.roughness = alpha;
        s.coat.ior = ior;
        std::vector<unsigned char> cov;
        Image img = renderSphereCpu(data, s, 96, 96, &cov);
        return std::make_pair(img, cov);
    };
    struct Case {
        const char* what;
        double alpha, slopeDeg, tolerance;
    };
    // α = 0.25 on flat pixels: a lobe the grid resolves. What remains is the linear
    // interpolation of the coat-included images over the 5° θh and 15° θd steps (the lobe and
    // T(θi) T(θo) between samples), which the analytic coat evaluates exactly: 0.73 % per pixel
    // measured, 2 % allowed. α = 0.03 with the preset's 2.5° pixel slopes: the grid cannot hold a
    // 1.7°-wide lobe (5° steps) and the slopes widen the simulator's, so the highlights differ
    // in shape (12 % per pixel) and only the image totals are compared: 1.6 % measured, 3 % allowed.
    for (const Case& k : {Case{"rough coat (alpha 0.25, flat pixels)", 0.25, 0.0, 0.02},
                          Case{"preset coat (alpha 0.03, 2.5 deg slopes), total", 0.03, 2.5, 0.03}}) {
        SynthParams p = synthPreset("silver-fine");
        p.glossRoughness = k.alpha;
        p.surfaceSlopeDeg = k.slopeDeg;
        const Coating included = synthesizeCoating(p, "included", o);
        p.topReflection = false;
        const Coating free = synthesizeCoating(p, "free", o);
        REQUIRE(included.topSurfaceReflection == std::optional<bool>(true));
        REQUIRE(free.topSurfaceReflection == std::optional<bool>(false));
        const auto [a, cov] = render(included, false, k.alpha, p.binderIndex);
        const auto [b, covB] = render(free, true, k.alpha, p.binderIndex);
        const auto [bare, covC] = render(free, false, k.alpha, p.binderIndex);
        double diff = 0.0, sumA = 0.0, sumB = 0.0, sumBare = 0.0;
        for (int y = 0; y < 96; ++y)
            for (int x = 0; x < 96; ++x)
                if (cov[y * 96 + x])
                    for (int c = 0; c < 3; ++c) {
                        diff += std::fabs(a.at(x, y, c) - b.at(x, y, c));
                        sumA += a.at(x, y, c);
                        sumB += b.at(x, y, c);
                        sumBare += bare.at(x, y, c);
                    }
        const double perPixel = diff / sumA, total = std::fabs(sumB - sumA) / sumA;
        WARN(k.what << ": per-pixel " << 100.0 * perPixel << " %, total " << 100.0 * total
                    << " %; coat-free without the coat " << 100.0 * std::fabs(sumBare - sumA) / sumA << " % off");
        if (k.slopeDeg == 0.0) CHECK(perPixel < k.tolerance);
        CHECK(total < k.tolerance);
        // The coat is what closes the gap: the coat-free data alone miss the top reflection.
        CHECK(std::fabs(sumBare - sumA) / sumA > 2.0 * total);
    }
}

TEST_CASE("The coat-free form is written to and read from the manifest", "[environment][synth][dataset]") {
    SynthOptions o;
    o.sizePx = 8;
    SynthParams p = synthPreset("silver-fine");
    p.topReflection = false;
    const fs::path dir = scratch("coatfree");
    saveCoating(synthesizeCoating(p, "free", o), dir);
    const Coating c = loadCoating(dir);
    REQUIRE(c.topSurfaceReflection.has_value());
    CHECK_FALSE(*c.topSurfaceReflection);
    CHECK_FALSE(SynthParams::fromJson(p.toJson()).topReflection);
    CHECK(test::errorMessageOf([] {
              SynthParams::fromJson(nlohmann::json{{"topReflection", 1}});
          }).find("topReflection") != std::string::npos);
    for (const SynthPresetInfo& info : synthPresets())
        CHECK(info.topReflection == synthPreset(info.name).topReflection);
    fs::remove_all(dir);
}

namespace {

// Σ|a − b| / Σ|b| over the covered pixels.
double relativeError(const Image& a, const Image& b, const std::vector<unsigned char>& cov) {
    double d = 0.0, s = 0.0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x)
            if (cov[static_cast<std::size_t>(y) * a.width() + x])
                for (int c = 0; c < 3; ++c) {
                    d += std::fabs(a.at(x, y, c) - b.at(x, y, c));
                    s += std::fabs(b.at(x, y, c));
                }
    return d / s;
}

}  // namespace

TEST_CASE("The smooth remainder brings few lights closer to the converged render", "[environment]") {
    // The glossy analytic coating on the sphere under the studio and under a smooth gradient sky
    // with a sun: n lights with and without their SH remainder against 1024 lights.
    const Coating coating = test::analyticCoating(16, 0.0);
    const CpuShadingData data(coating, referenceTable(coating.grid));
    Image sky(256, 128, 3);
    for (int y = 0; y < 128; ++y)
        for (int x = 0; x < 256; ++x) {
            const glm::dvec3 d = envUvToDirection({(x + 0.5) / 256, (y + 0.5) / 128});
            const double sun = glm::dot(d, glm::normalize(glm::dvec3(0.6, 0.5, 0.4))) > 0.995 ? 400.0 : 0.0;
            for (int c = 0; c < 3; ++c)
                sky.at(x, y, c) =
                    static_cast<float>(0.2 + 0.8 * std::max(d.y, 0.0) + 0.3 * (c == 2) * std::max(d.y, 0.0) + sun);
        }
    for (const auto& env : {studioEnvironment(), makeEnvironment(sky, "sky")}) {
        ShadingSettings s = sphereScene();
        s.environment = env;
        s.lights = environmentLights(*env, 1024, 0.0, 1.0);
        std::vector<unsigned char> cov;
        const int size = 64;
        const Image ref = renderSphereCpu(data, s, size, size, &cov);
        for (int n : {4, 16, 64}) {
            s.lights = environmentLights(*env, n, 0.0, 1.0);
            s.lightRemainder = {};
            const double plain = relativeError(renderSphereCpu(data, s, size, size), ref, cov);
            s.lightRemainder = environmentRemainder(*env, s.lights, 0.0, 1.0);
            const double rest = relativeError(renderSphereCpu(data, s, size, size), ref, cov);
            WARN(env->name << ", " << n << " lights against 1024: " << 100.0 * plain << " % alone, " << 100.0 * rest
                           << " % with the remainder");
            CHECK(rest < plain);
        }
        s.lightRemainder = {};
    }
}

TEST_CASE("The remainder of all the map's energy as lights has no constant term", "[environment]") {
    const auto env = studioEnvironment();
    const ShCoefficients sh = environmentSh(*env, 0.0, 1.0);
    const ShCoefficients rem = environmentRemainder(*env, environmentLights(*env, 64, 0.0, 1.0), 0.0, 1.0);
    // The lights hold the map's ∫ L dω, so the DC term cancels to the quadrature's accuracy.
    CHECK(std::fabs(rem[0].y) < 0.01 * sh[0].y);
    // A constant map of radiance 1: the irradiance π on every normal.
    const auto one = makeEnvironment(constantImage(64, 32, 1.0f), "one");
    const ShCoefficients c = environmentSh(*one, 0.3, 1.0);
    for (const glm::dvec3& n : {glm::dvec3(0, 1, 0), glm::dvec3(0.6, 0, 0.8), glm::dvec3(0, -1, 0)})
        CHECK(shIrradiance(c, n).x == Approx(kPi).epsilon(1e-3));
}

TEST_CASE("Refinement batches average to the full median cut and each carries the whole map", "[environment]") {
    const auto env = studioEnvironment();
    const auto fine = environmentLights(*env, 256, 0.4, 1.0);
    const auto batches = environmentLightBatches(*env, 16, 256, 0.4, 1.0);
    REQUIRE(batches.size() == 16);
    glm::dvec3 total(0.0);
    for (const auto& l : fine) total += l.irradiance;
    // The mean of the batches' lights, direction by direction, is the fine cut.
    std::vector<glm::dvec3> mean(fine.size(), glm::dvec3(0.0));
    double worstBatch = 0.0;
    for (const auto& b : batches) {
        glm::dvec3 sum(0.0);
        for (const auto& l : b) {
            sum += l.irradiance;
            std::size_t k = 0;
            while (k < fine.size() && glm::length(fine[k].direction - l.direction) > 1e-12) ++k;
            REQUIRE(k < fine.size());
            mean[k] += l.irradiance / static_cast<double>(batches.size());
        }
        worstBatch = std::max(worstBatch, std::fabs(sum.y / total.y - 1.0));
        CHECK(b.size() >= 16);
    }
    for (std::size_t k = 0; k < fine.size(); ++k) CHECK(mean[k].y == Approx(fine[k].irradiance.y).epsilon(1e-9));
    WARN("each batch's total against the map's: worst " << 100.0 * worstBatch << " %");
    CHECK(worstBatch < 0.5);  // median-cut regions hold about equal energy
}

TEST_CASE("The ground is darker on the side away from the key light", "[environment]") {
    ShadingSettings s = sphereScene();
    s.ground.enabled = true;
    s.ground.height = -1.0;
    s.ground.centre = glm::dvec3(0.0);
    s.ground.halfExtent = glm::dvec3(1.0);
    s.light.intensity = 0.0;
    // The key light high up on +x, a weak fill from above.
    s.lights = {{glm::normalize(glm::dvec3(1.0, 1.2, 0.0)), glm::dvec3(3.0)}, {glm::dvec3(0, 1, 0), glm::dvec3(0.3)}};
    auto groundAt = [&](double x) { return backgroundRadiance(s, {x, 0.0 - 0.5, 0.0}, {0.0, -1.0, 0.0}).y; };
    const double away = groundAt(-1.6), toward = groundAt(1.6);
    WARN("ground 1.6 from the centre: away from the key light " << away << ", toward it " << toward);
    CHECK(away < 0.5 * toward);
    // The shadow is soft: it brightens gradually into the light.
    CHECK(groundAt(-1.6) < groundAt(-2.2));
    CHECK(groundAt(-2.2) < groundAt(-3.5));
    CHECK(ellipsoidShadow(s.ground, {-1.6, -1.0, 0.0}, glm::normalize(glm::dvec3(1.0, 1.2, 0.0))) < 0.2);
    CHECK(ellipsoidShadow(s.ground, {1.6, -1.0, 0.0}, glm::normalize(glm::dvec3(1.0, 1.2, 0.0))) == 1.0);
}
