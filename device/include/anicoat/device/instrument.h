// The instrument description read from a JSON file: its kinematics (the axis arrangement, chosen
// by the file's "kinematics" field; the four-axis gonioreflectometer of Filip et al. 2021, Sec. 4
// when absent), the axes' limits and motion, the camera, and the motion-time model the planner and
// the simulator share.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "anicoat/device/axes.h"

namespace anicoat::device {

class Kinematics;

// The JSON an instrument was read from (a capture folder's capture.json records it, and a resumed
// capture compares against it), held behind a shared, immutable pointer so that this header needs
// only nlohmann/json_fwd.hpp (docs/development.md, "Compile time"). Reads as the JSON it holds.
class InstrumentSource {
public:
    InstrumentSource();  // JSON null
    explicit InstrumentSource(const nlohmann::json& j);

    const nlohmann::json& json() const;
    operator const nlohmann::json&() const { return json(); }
    bool operator==(const InstrumentSource& other) const;

private:
    std::shared_ptr<const nlohmann::json> m_json;  // never null
};

struct CameraSpec {
    int bits = 12;
    double blackLevelDn = 64.0;
    double saturationFraction = 0.95;  // values at or above this fraction of full scale are clipped
    double dnPerRadianceMs = 400.0;    // DN per (BRDF · cosθi) per millisecond (calibration)
    double pixelPitchUm = 42.0;
    double readoutMs = 150.0;
    std::vector<double> imageBracketMs;  // HDR images of the characteristic slice
    std::vector<double> valueBracketMs;  // shorter brackets for BRDF values (anisotropic slice)
    double fullScaleDn() const { return double((1 << bits) - 1); }
};

struct InstrumentSpec {
    std::string name;
    std::uint16_t usbVendorId = 0, usbProductId = 0;
    int baud = 115200;
    double minLightCamera = 0.0;     // radians: the arms can't come closer than this
    double positionTolerance = 0.0;  // radians: a read-back position further away fails
    // The axis arrangement; `axes` lists its axes in its order (kinematics->axisNames()).
    std::shared_ptr<const Kinematics> kinematics;
    std::vector<AxisSpec> axes;
    CameraSpec camera;
    InstrumentSource source;  // the JSON it was read from

    std::size_t axisCount() const { return axes.size(); }
    AxisPositions home() const;
    // Throws ValueError naming the field when something is out of range.
    void validate() const;
};

// Reads and validates an instrument file; throws IoError / FormatError naming the file and field.
InstrumentSpec loadInstrument(const std::filesystem::path& path);
InstrumentSpec parseInstrument(const nlohmann::json& j, const std::string& origin);
// The instrument shipped in device/instruments/default.json (compiled in, so no file lookup).
InstrumentSpec defaultInstrument();

// Time for one axis to travel `distance` radians from rest to rest with a trapezoidal velocity
// profile (triangular when it never reaches full speed), without settling.
double axisTravelS(const AxisSpec& axis, double distance);
// Time of a move in which all axes run at once: the slowest axis including its settle time;
// 0 when nothing moves.
double moveTimeS(const InstrumentSpec& spec, const AxisPositions& from, const AxisPositions& to);
// Position of one axis `t` seconds into a rest-to-rest move from a to b (the same profile).
double axisPositionAt(const AxisSpec& axis, double a, double b, double t);

}  // namespace anicoat::device
