#include "anicoat/device/instrument.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "anicoat/core/geometry/angles.h"
#include "anicoat/core/util/error.h"
#include "anicoat/core/util/json_limits.h"
#include "anicoat/device/kinematics.h"

namespace anicoat::device {

namespace detail {
extern const char* const kDefaultInstrumentJson;  // generated from instruments/default.json
}

AxisPositions InstrumentSpec::home() const {
    AxisPositions p(axes.size());
    for (std::size_t i = 0; i < axes.size(); ++i) p[i] = axes[i].home;
    return p;
}

void InstrumentSpec::validate() const {
    if (!kinematics) throw ValueError("instrument '" + name + "': no kinematics");
    if (axes.size() != kinematics->axisCount())
        throw ValueError("instrument '" + name + "': " + std::to_string(axes.size()) + " axes, its kinematics '" +
                         std::string(kinematics->kind()) + "' has " + std::to_string(kinematics->axisCount()));
    for (std::size_t i = 0; i < axes.size(); ++i) {
        const AxisSpec& a = axes[i];
        const std::string n = "instrument '" + name + "': axis " + std::string(kinematics->axisNames()[i]);
        if (!(a.min < a.max)) throw ValueError(n + ": min_deg must be below max_deg");
        if (a.home < a.min || a.home > a.max) throw ValueError(n + ": home_deg is outside its limits");
        if (!(a.speed > 0.0)) throw ValueError(n + ": speed_deg_s must be positive");
        if (!(a.accel > 0.0)) throw ValueError(n + ": accel_deg_s2 must be positive");
        if (!(a.settleS >= 0.0)) throw ValueError(n + ": settle_s must not be negative");
    }
    if (const std::string problem = kinematics->checkAxes(axes); !problem.empty())
        throw ValueError("instrument '" + name + "': " + problem);
    if (!(minLightCamera >= 0.0 && minLightCamera < degToRad(90.0)))
        throw ValueError("instrument '" + name + "': min_light_camera_deg must be in [0, 90)");
    if (!(positionTolerance > 0.0))
        throw ValueError("instrument '" + name + "': position_tolerance_deg must be positive");
    if (camera.bits < 8 || camera.bits > 16) throw ValueError("instrument '" + name + "': camera.bits must be 8..16");
    if (!(camera.dnPerRadianceMs > 0.0))
        throw ValueError("instrument '" + name + "': camera.dn_per_radiance_ms must be positive");
    if (!(camera.blackLevelDn >= 0.0 && camera.blackLevelDn < camera.fullScaleDn() / 2))
        throw ValueError("instrument '" + name + "': camera.black_level_dn is out of range");
    if (!(camera.saturationFraction > 0.5 && camera.saturationFraction <= 1.0))
        throw ValueError("instrument '" + name + "': camera.saturation_fraction must be in (0.5, 1]");
    for (const auto* b : {&camera.imageBracketMs, &camera.valueBracketMs}) {
        if (b->empty()) throw ValueError("instrument '" + name + "': camera brackets must not be empty");
        for (double t : *b)
            if (!(t > 0.0 && t < 1e6)) throw ValueError("instrument '" + name + "': bracket exposure out of range");
        if (!std::is_sorted(b->begin(), b->end()))
            throw ValueError("instrument '" + name + "': bracket exposures must be increasing");
    }
}

namespace {

double number(const nlohmann::json& j, const char* key, const std::string& where) {
    if (!j.contains(key) || !j[key].is_number()) throw FormatError(where + ": missing number '" + key + "'");
    return j[key].get<double>();
}

std::uint16_t hexId(const nlohmann::json& j, const char* key, const std::string& where) {
    if (!j.contains(key) || !j[key].is_string()) throw FormatError(where + ": missing hex string '" + key + "'");
    const std::string s = j[key].get<std::string>();
    std::size_t used = 0;
    unsigned long v = 0;
    try {
        v = std::stoul(s, &used, 16);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used != s.size() || s.empty() || v > 0xFFFF)
        throw FormatError(where + ": '" + key + "' is not a 16-bit hex id: " + s);
    return static_cast<std::uint16_t>(v);
}

std::vector<double> msList(const nlohmann::json& j, const char* key, const std::string& where) {
    if (!j.contains(key) || !j[key].is_array()) throw FormatError(where + ": missing array '" + key + "'");
    std::vector<double> v;
    for (const auto& e : j[key]) {
        if (!e.is_number()) throw FormatError(where + ": '" + key + "' holds a non-number");
        v.push_back(e.get<double>());
    }
    return v;
}

}  // namespace

InstrumentSource::InstrumentSource() : m_json(std::make_shared<const nlohmann::json>()) {}
InstrumentSource::InstrumentSource(const nlohmann::json& j) : m_json(std::make_shared<const nlohmann::json>(j)) {}
const nlohmann::json& InstrumentSource::json() const { return *m_json; }
bool InstrumentSource::operator==(const InstrumentSource& other) const { return *m_json == *other.m_json; }

InstrumentSpec parseInstrument(const nlohmann::json& j, const std::string& origin) {
    if (!j.is_object()) throw FormatError(origin + ": the instrument must be a JSON object");
    InstrumentSpec s;
    s.source = InstrumentSource(j);
    s.name = j.value("name", std::string("unnamed instrument"));
    if (j.contains("usb")) {
        s.usbVendorId = hexId(j["usb"], "vendor_id", origin + " usb");
        s.usbProductId = hexId(j["usb"], "product_id", origin + " usb");
    }
    s.baud = j.value("baud", 115200);
    std::string kind(kDefaultKinematicsKind);
    if (j.contains("kinematics")) {
        if (!j["kinematics"].is_string())
            throw FormatError(origin + ": field 'kinematics' must be a string, is " +
                              std::string(j["kinematics"].type_name()));
        kind = j["kinematics"].get<std::string>();
    }
    s.kinematics = findKinematics(kind);
    if (!s.kinematics) {
        std::string known;
        for (const std::string& k : kinematicsKinds()) known += (known.empty() ? "" : ", ") + k;
        throw FormatError(origin + ": field 'kinematics' = '" + kind + "' is not a known kinematics (known: " + known +
                          ")");
    }
    const auto names = s.kinematics->axisNames();
    const std::size_t n = names.size();
    s.minLightCamera = degToRad(number(j, "min_light_camera_deg", origin));
    s.positionTolerance = degToRad(j.value("position_tolerance_deg", 0.05));
    if (!j.contains("axes") || !j["axes"].is_array() || j["axes"].size() != n) {
        std::string list;
        for (std::string_view name : names) list += (list.empty() ? "" : ", ") + std::string(name);
        throw FormatError(origin + ": 'axes' must list exactly " + std::to_string(n) + " axes: " + list);
    }
    s.axes.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const auto& a = j["axes"][i];
        const std::string where = origin + " axis " + std::to_string(i);
        const std::string name(names[i]);
        if (!a.is_object() || a.value("name", std::string()) != name)
            throw FormatError(where + ": expected name '" + name + "'");
        AxisSpec& ax = s.axes[i];
        ax.name = name;
        ax.min = degToRad(number(a, "min_deg", where));
        ax.max = degToRad(number(a, "max_deg", where));
        ax.home = degToRad(number(a, "home_deg", where));
        ax.speed = degToRad(number(a, "speed_deg_s", where));
        ax.accel = degToRad(number(a, "accel_deg_s2", where));
        ax.settleS = number(a, "settle_s", where);
    }
    if (!j.contains("camera") || !j["camera"].is_object()) throw FormatError(origin + ": missing object 'camera'");
    const auto& c = j["camera"];
    const std::string where = origin + " camera";
    s.camera.bits = static_cast<int>(number(c, "bits", where));
    s.camera.blackLevelDn = number(c, "black_level_dn", where);
    s.camera.saturationFraction = number(c, "saturation_fraction", where);
    s.camera.dnPerRadianceMs = number(c, "dn_per_radiance_ms", where);
    s.camera.pixelPitchUm = number(c, "pixel_pitch_um", where);
    s.camera.readoutMs = number(c, "readout_ms", where);
    s.camera.imageBracketMs = msList(c, "image_bracket_ms", where);
    s.camera.valueBracketMs = msList(c, "value_bracket_ms", where);
    try {
        s.validate();
    } catch (const ValueError& e) {
        throw FormatError(origin + ": " + e.what());
    }
    return s;
}

InstrumentSpec loadInstrument(const std::filesystem::path& path) {
    const nlohmann::json j = readJsonFile(path);  // depth- and size-bounded
    return parseInstrument(j, "instrument file " + path.string());
}

InstrumentSpec defaultInstrument() {
    return parseInstrument(nlohmann::json::parse(detail::kDefaultInstrumentJson), "built-in default instrument");
}

double axisTravelS(const AxisSpec& axis, double distance) {
    const double d = std::abs(distance);
    if (d <= 0.0) return 0.0;
    // Trapezoidal profile: accelerate to v, cruise, decelerate; triangular when d < v²/a.
    const double v = axis.speed, a = axis.accel;
    if (d < v * v / a) return 2.0 * std::sqrt(d / a);
    return d / v + v / a;
}

double moveTimeS(const InstrumentSpec& spec, const AxisPositions& from, const AxisPositions& to) {
    ANICOAT_CHECK(from.size() == spec.axes.size() && to.size() == spec.axes.size(),
                  "axis positions do not match the instrument's axes");
    double t = 0.0;
    for (std::size_t i = 0; i < spec.axes.size(); ++i) {
        const double d = to[i] - from[i];
        // 1e-9 rad: below any encoder step, so the axis does not move and does not settle.
        if (std::abs(d) > 1e-9) t = std::max(t, axisTravelS(spec.axes[i], d) + spec.axes[i].settleS);
    }
    return t;
}

double axisPositionAt(const AxisSpec& axis, double a, double b, double t) {
    const double d = std::abs(b - a);
    const double sgn = b >= a ? 1.0 : -1.0;
    const double total = axisTravelS(axis, d);
    if (t <= 0.0) return a;
    if (t >= total) return b;
    const double acc = axis.accel;
    double s;
    if (d < axis.speed * axis.speed / acc) {
        const double th = total / 2.0;
        s = t < th ? 0.5 * acc * t * t : d - 0.5 * acc * (total - t) * (total - t);
    } else {
        const double ta = axis.speed / acc;
        if (t < ta) s = 0.5 * acc * t * t;
        else if (t < total - ta) s = 0.5 * acc * ta * ta + axis.speed * (t - ta);
        else s = d - 0.5 * acc * (total - t) * (total - t);
    }
    return a + sgn * s;
}

}  // namespace anicoat::device
