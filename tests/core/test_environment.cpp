// Environment maps: the Mitsuba 3 mapping, loading and its errors, the median-cut lights, the
// clear coat's Fresnel, and the CPU reference under an environment (white furnace, mapping).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include <unistd.h>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/shading/cpu_render.h"
#include "anicoat/core/dataset/dataset.h"
#include "anicoat/core/shading/environment.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/dataset/image_io.h"
#include "anicoat/core/geometry/mesh.h"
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

std::string messageOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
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
    std::string m = messageOf([&] { loadEnvironment(missing.string()); });
    CHECK(m.find(missing.string()) != std::string::npos);
    const fs::path broken = scratch("broken.exr");
    std::ofstream(broken) << "not an image";
    m = messageOf([&] { loadEnvironment(broken.string()); });
    INFO(m);
    CHECK(m.find(broken.string()) != std::string::npos);
    const fs::path square = scratch("square.exr");
    writeExr(square, constantImage(64, 64, 1.0f), PixelStorage::Float);
    m = messageOf([&] { loadEnvironment(square.string()); });
    CHECK(m.find(square.string()) != std::string::npos);
    CHECK(m.find("2:1") != std::string::npos);
    Image bad = constantImage(64, 32, 1.0f);
    bad.at(5, 7, 1) = std::nanf("");
    const fs::path nan = scratch("nan.exr");
    writeExr(nan, bad, PixelStorage::Float);
    m = messageOf([&] { loadEnvironment(nan.string()); });
    CHECK(m.find(nan.string()) != std::string::npos);
    CHECK(m.find("NaN") != std::string::npos);
    bad.at(5, 7, 1) = -0.5f;
    const fs::path neg = scratch("negative.exr");
    writeExr(neg, bad, PixelStorage::Float);
    m = messageOf([&] { loadEnvironment(neg.string()); });
    CHECK(m.find(neg.string()) != std::string::npos);
    CHECK(m.find("negative") != std::string::npos);
    for (const std::string& s : {m}) CHECK(s.find('\n') == std::string::npos);
    m = messageOf([&] { loadEnvironment("no-such-name"); });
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

TEST_CASE("The manifest says whether the images contain the top-surface reflection", "[environment][dataset]") {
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
    const std::string m = messageOf([&] { loadCoating(dir); });
    CHECK(m.find("coating.json") != std::string::npos);
    fs::remove_all(dir.parent_path());
}
