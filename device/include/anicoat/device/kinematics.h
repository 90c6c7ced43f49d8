// Inverse and forward kinematics of the four-axis gonioreflectometer: half/difference angles
// (Rusinkiewicz 1998) in the sample frame <-> axis positions, and the nearest reachable geometry
// when the arms can't reach the nominal one (θd = 0 needs light and camera to coincide).
#pragma once

#include <optional>
#include <string>

#include "anicoat/core/geometry/halfdiff.h"
#include "anicoat/device/instrument.h"

namespace anicoat::device {

// Instrument frame: z the sample normal, the camera arm moves in the x–z plane (azimuth 0).
// The turntable angle τ rotates the sample about z, so a direction d in the sample frame is
// Rz(τ)·d in the instrument frame.
DirectionPair forwardKinematics(const AxisPositions& axes);

// Axis positions that realise the sample-frame directions, or nullopt with `why` filled when an
// axis limit or the minimum light–camera angle forbids them.
std::optional<AxisPositions> inverseKinematics(const InstrumentSpec& spec, const DirectionPair& dirs,
                                               std::string* why = nullptr);

// toHalfDiff of realised directions, with the pole convention of the nominal geometry: at
// θh = 0 only φh + φd is defined (Rusinkiewicz 1998), so φh is kept nominal and φd carries the
// rest, instead of an azimuth computed from rounding noise.
HalfDiff actualAngles(const DirectionPair& dirs, const HalfDiff& nominal);

// A nominal geometry and what the instrument does with it.
struct RealisedGeometry {
    HalfDiff nominal;
    HalfDiff actual;        // toHalfDiff of the realised directions
    DirectionPair dirs;     // realised sample-frame directions (wi light, wo camera)
    AxisPositions axes{};
    bool reachable = false;
    bool adjusted = false;  // θd was raised to the smallest reachable separation
    std::string why;        // when not reachable
};

// Realises a nominal (θh, φh, θd, φd): when 2θd is below the minimum light–camera angle, θd is
// raised to half that angle (φd kept), the nearest reachable separation.
RealisedGeometry realise(const InstrumentSpec& spec, const HalfDiff& nominal);

}  // namespace anicoat::device
