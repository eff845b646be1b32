#include "sonar_nn_mapping/sensor/reading.h"

#include <cmath>
#include <limits>

namespace sonar_nn {

InterpretedReading interpretReading(double range_m, double min_m, double max_m) {
  if (std::isnan(range_m)) return {ReadingKind::kInvalid, 0.0};
  if (range_m == -std::numeric_limits<double>::infinity()) return {ReadingKind::kTooClose, min_m};
  if (range_m < 0.0) return {ReadingKind::kInvalid, 0.0};
  if (range_m >= max_m) return {ReadingKind::kNoEcho, max_m};  // includes +Inf
  if (range_m < min_m) return {ReadingKind::kTooClose, min_m};
  return {ReadingKind::kEcho, range_m};
}

const char* skipReasonName(SkipReason reason) {
  switch (reason) {
    case SkipReason::kUnknownSensor: return "unknown_sensor";
    case SkipReason::kNaNRange: return "nan_range";
    case SkipReason::kNegativeRange: return "negative_range";
    case SkipReason::kNoPose: return "no_pose";
    case SkipReason::kBadPose: return "bad_pose";
    case SkipReason::kCount: break;
  }
  return "?";
}

bool usablePose(double x, double y, double phi) {
  // NaN and infinities fail the distance test too.
  return std::isfinite(phi) && std::abs(x) <= kMaxPoseDistance_m && std::abs(y) <= kMaxPoseDistance_m;
}

std::size_t SkipCounts::total() const {
  std::size_t n = 0;
  for (std::size_t c : counts) n += c;
  return n;
}

}  // namespace sonar_nn
