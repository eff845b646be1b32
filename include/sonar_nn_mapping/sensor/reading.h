// What one sonar reading means (REP 117), and why a reading offered to the map is not used:
// one interpretation for the MRPT plugin, the command line and the ROS node.
#pragma once

#include <array>
#include <cstddef>
#include <string>

namespace sonar_nn {

enum class ReadingKind {
  kEcho,      ///< a range within [min, max): used as it is
  kNoEcho,    ///< +Inf, or at or beyond the maximum range: used as "nothing within max range"
  kTooClose,  ///< -Inf, or a finite value below the minimum range: used as the minimum range
  kInvalid,   ///< NaN or a negative finite value: not used
};

struct InterpretedReading {
  ReadingKind kind = ReadingKind::kInvalid;
  double range_m = 0.0;  ///< the range to use (max for no echo, min for too close)
};

/// REP 117 for sonar: +Inf no echo within range, -Inf too close, NaN invalid; finite values
/// at or beyond `max_m` are no echo, below `min_m` too close (a sonar's blanking), negative
/// ones invalid.
InterpretedReading interpretReading(double range_m, double min_m, double max_m);

/// Why a reading offered to the map was not used; each has one name in summary.json and the
/// node's statistics.
enum class SkipReason : std::size_t {
  kUnknownSensor,  ///< its sensor id or frame matches no sonar of the robot config
  kNaNRange,       ///< NaN: invalid under REP 117
  kNegativeRange,  ///< a negative finite range
  kNoPose,         ///< no robot pose for it (before the first odometry, or no TF at its stamp)
  kBadPose,        ///< a robot pose that is not finite or lies further than kMaxPoseDistance_m out
  kCount
};

const char* skipReasonName(SkipReason reason);

/// Further from the odometry origin than this no indoor robot drives (100 km): a pose out
/// there is a corrupt message or transform, and a grid stretched to it would not fit memory.
constexpr double kMaxPoseDistance_m = 1e5;

/// Whether a robot pose can be mapped at: finite, within kMaxPoseDistance_m of the origin.
bool usablePose(double x, double y, double phi);

/// Counts per skip reason.
struct SkipCounts {
  std::array<std::size_t, static_cast<std::size_t>(SkipReason::kCount)> counts{};
  std::size_t& operator[](SkipReason r) { return counts[static_cast<std::size_t>(r)]; }
  std::size_t operator[](SkipReason r) const { return counts[static_cast<std::size_t>(r)]; }
  std::size_t total() const;
};

}  // namespace sonar_nn
