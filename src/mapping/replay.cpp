#include "sonar_nn_mapping/mapping/replay.h"

#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationRange.h>

#include <limits>

namespace sonar_nn {

void growExtent(PoseExtent& e, const mrpt::obs::CObservation& o) {
  const auto* odo = dynamic_cast<const mrpt::obs::CObservationOdometry*>(&o);
  if (!odo) return;
  const Vec2 p(odo->odometry.x(), odo->odometry.y());
  e.lo = e.poses ? e.lo.cwiseMin(p) : p;
  e.hi = e.poses ? e.hi.cwiseMax(p) : p;
  ++e.poses;
}

PoseExtent withMargin(const PoseExtent& extent, double margin_m) {
  PoseExtent e = extent;
  if (e.poses == 0) return PoseExtent{};
  e.lo -= Vec2(margin_m, margin_m);
  e.hi += Vec2(margin_m, margin_m);
  return e;
}

PoseExtent odometryExtent(const std::vector<mrpt::obs::CObservation::Ptr>& observations, double margin_m) {
  PoseExtent e;
  for (const auto& o : observations) growExtent(e, *o);
  return withMargin(e, margin_m);
}

void ObservationReplayer::feed(const mrpt::obs::CObservation& o) {
  if (const auto* odo = dynamic_cast<const mrpt::obs::CObservationOdometry*>(&o)) {
    pose_ = mrpt::poses::CPose3D(odo->odometry);
  } else {  // ranges before any odometry reach the map without a pose, which counts them
    map_.insertObservation(o, pose_);
  }
}

void replayObservations(const std::vector<mrpt::obs::CObservation::Ptr>& observations, SonarGridMap& map,
                        const std::function<void(double)>& progress) {
  ObservationReplayer replayer(map);
  int last_decile = -1;
  for (size_t i = 0; i < observations.size(); ++i) {
    replayer.feed(*observations[i]);
    const int decile = static_cast<int>(10.0 * (i + 1) / observations.size());
    if (progress && decile != last_decile) progress(decile / 10.0);
    last_decile = decile;
  }
}

}  // namespace sonar_nn
