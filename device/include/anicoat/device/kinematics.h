// Instrument kinematics: the interface an axis arrangement implements (axis names, forward and
// inverse kinematics between axis positions and the sample-frame directions ωi, ωo), the list of
// known arrangements that the instrument file's "kinematics" field picks from, and what the
// planner builds on them: half/difference angles (Rusinkiewicz 1998) <-> axis positions and the
// nearest reachable geometry when the arms can't reach the nominal one (θd = 0 needs light and
// camera to coincide).
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anicoat/core/geometry/halfdiff.h"
#include "anicoat/device/axes.h"
#include "anicoat/device/instrument.h"

namespace anicoat::device {

// One axis arrangement. Implementations are stateless: the limits, speeds and home positions are
// the instrument file's (InstrumentSpec::axes), handed in where they matter.
class Kinematics {
public:
    virtual ~Kinematics() = default;

    // The value of the instrument file's "kinematics" field that selects this arrangement.
    virtual std::string_view kind() const = 0;
    // The axes in their order: the instrument file lists them in this order under these names,
    // MOVE and POS carry positions in it, journals and plans record it.
    virtual std::span<const std::string_view> axisNames() const = 0;
    std::size_t axisCount() const { return axisNames().size(); }

    // What the arrangement requires of the file's limits beyond min < home < max (elevations as
    // zenith angles in [0°, 90°), say): empty when they are fine, else the problem in a few words.
    virtual std::string checkAxes(std::span<const AxisSpec> axes) const = 0;

    // Sample-frame directions (wi towards the light, wo towards the camera) at these positions.
    virtual DirectionPair forward(const AxisPositions& positions) const = 0;

    // Positions that realise the unit directions, chosen within `axes`' limits where the
    // arrangement has a choice (an azimuth ±2π, an axis left at home when it does not matter).
    // The caller checks the limits and the light–camera separation afterwards; nullopt (with
    // `why`) only for directions the arrangement cannot produce at all.
    virtual std::optional<AxisPositions> inverse(const DirectionPair& dirs, std::span<const AxisSpec> axes,
                                                 std::string* why) const = 0;
};

// The kind an instrument file without a "kinematics" field has: the four-axis gonioreflectometer
// (gonio_kinematics.h).
inline constexpr std::string_view kDefaultKinematicsKind = "four-axis-gonio";

// The arrangement of that kind, built in or registered; nullptr when none is.
std::shared_ptr<const Kinematics> findKinematics(std::string_view kind);
// Every known kind, built-in ones first (for messages and help).
std::vector<std::string> kinematicsKinds();
// Adds an arrangement that instrument files can then name; throws ValueError when its kind is
// taken or it has no or more than kMaxAxes axes.
void registerKinematics(std::shared_ptr<const Kinematics> kinematics);

// The instrument's forward kinematics (spec.kinematics->forward).
DirectionPair forwardKinematics(const InstrumentSpec& spec, const AxisPositions& axes);

// Axis positions that realise the sample-frame directions, or nullopt with `why` filled when the
// arrangement, an axis limit or the minimum light–camera angle forbids them.
std::optional<AxisPositions> inverseKinematics(const InstrumentSpec& spec, const DirectionPair& dirs,
                                               std::string* why = nullptr);

// toHalfDiff of realised directions, with the pole convention of the nominal geometry: at
// θh = 0 only φh + φd is defined (Rusinkiewicz 1998), so φh is kept nominal and φd carries the
// rest, instead of an azimuth computed from rounding noise.
HalfDiff actualAngles(const DirectionPair& dirs, const HalfDiff& nominal);

// A nominal geometry and what the instrument does with it.
struct RealisedGeometry {
    HalfDiff nominal;
    HalfDiff actual;     // toHalfDiff of the realised directions
    DirectionPair dirs;  // realised sample-frame directions (wi light, wo camera)
    AxisPositions axes{};
    bool reachable = false;
    bool adjusted = false;  // θd was raised to the smallest reachable separation
    std::string why;        // when not reachable
};

// Realises a nominal (θh, φh, θd, φd): when 2θd is below the minimum light–camera angle, θd is
// raised to half that angle (φd kept), the nearest reachable separation.
RealisedGeometry realise(const InstrumentSpec& spec, const HalfDiff& nominal);

}  // namespace anicoat::device
