// The four-axis gonioreflectometer (Filip et al. 2021, Sec. 4, after Filip et al. 2013): a light
// arm with elevation and azimuth, a camera arm with elevation only, and a sample turntable. The
// instrument files' default kinematics ("four-axis-gonio").
#pragma once

#include <array>

#include "anicoat/device/kinematics.h"

namespace anicoat::device {

// Instrument frame: z the sample normal, the camera arm moves in the x–z plane (azimuth 0).
// The turntable angle τ rotates the sample about z, so a direction d in the sample frame is
// Rz(τ)·d in the instrument frame. Elevations are zenith angles from the sample normal.
class FourAxisGonio final : public Kinematics {
public:
    // Axis order (protocol, plans, journals).
    enum class Axis { LightElevation = 0, LightAzimuth = 1, CameraElevation = 2, Turntable = 3 };
    static constexpr std::array<std::string_view, 4> kAxisNames = {"light_elevation", "light_azimuth",
                                                                   "camera_elevation", "turntable"};

    std::string_view kind() const override { return kDefaultKinematicsKind; }
    std::span<const std::string_view> axisNames() const override { return kAxisNames; }
    std::string checkAxes(std::span<const AxisSpec> axes) const override;
    DirectionPair forward(const AxisPositions& positions) const override;
    std::optional<AxisPositions> inverse(const DirectionPair& dirs, std::span<const AxisSpec> axes,
                                         std::string* why) const override;
};

}  // namespace anicoat::device
