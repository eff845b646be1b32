#include "sonar_nn_mapping/mapping/replay.h"

#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationRange.h>

#include <limits>

namespace sonar_nn {

PoseExtent odometryExtent(const std::vector<mrpt::obs::CObservation::Ptr>& observations, double margin_m) {
  PoseExtent e;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  e.lo = Vec2(kInf, kInf);
  e.hi = Vec2(-kInf, -kInf);
  for (const auto& o : observations) {
    if (const auto* odo = dynamic_cast<const mrpt::obs::CObservationOdometry*>(o.get())) {
      const Vec2 p(odo->odometry.x(), odo->odometry.y());
      e.lo = e.lo.cwiseMin(p);
      e.hi = e.hi.cwiseMax(p);
      ++e.poses;
    }
  }
  if (e.poses == 0) return PoseExtent{};
  e.lo -= Vec2(margin_m, margin_m);
  e.hi += Vec2(margin_m, margin_m);
  return e;
}

void replayObservations(const std::vector<mrpt::obs::CObservation::Ptr>& observations, SonarGridMap& map,
                        const std::function<void(double)>& progress) {
  std::optional<mrpt::poses::CPose3D> pose;
  int last_decile = -1;
  for (size_t i = 0; i < observations.size(); ++i) {
    const auto& o = observations[i];
    if (const auto* odo = dynamic_cast<const mrpt::obs::CObservationOdometry*>(o.get())) {
      pose = mrpt::poses::CPose3D(odo->odometry);
    } else if (const auto* range = dynamic_cast<const mrpt::obs::CObservationRange*>(o.get())) {
      if (!pose) map.stats().skipped["no pose available"] += range->sensedData.size();
      else map.insertObservation(*range, *pose);
    } else {
      map.insertObservation(*o, pose);
    }
    const int decile = static_cast<int>(10.0 * (i + 1) / observations.size());
    if (progress && decile != last_decile) progress(decile / 10.0);
    last_decile = decile;
  }
}

}  // namespace sonar_nn
