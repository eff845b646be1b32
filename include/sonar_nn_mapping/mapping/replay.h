// Offline replay of rawlog observations into a SonarGridMap.
#pragma once

#include <mrpt/obs/CObservation.h>

#include <functional>
#include <vector>

#include "sonar_nn_mapping/mapping/sonar_grid_map.h"

namespace sonar_nn {

/// The region the robot's odometry covers, grown by `margin_m` (for sizing a map).
struct PoseExtent {
  Vec2 lo = Vec2::Zero(), hi = Vec2::Zero();
  size_t poses = 0;
};
PoseExtent odometryExtent(const std::vector<mrpt::obs::CObservation::Ptr>& observations, double margin_m);

/// Grows an extent with one observation's odometry (for streaming a rawlog).
void growExtent(PoseExtent& extent, const mrpt::obs::CObservation& observation);
/// Adds the margin to an extent built with growExtent.
PoseExtent withMargin(const PoseExtent& extent, double margin_m);

/// Feeds observations one at a time (the streaming form of replayObservations).
class ObservationReplayer {
 public:
  explicit ObservationReplayer(SonarGridMap& map) : map_(map) {}
  void feed(const mrpt::obs::CObservation& observation);

 private:
  SonarGridMap& map_;
  std::optional<mrpt::poses::CPose3D> pose_;
};

/// Feeds the observations in order: each CObservationOdometry sets the robot pose, each
/// CObservationRange is inserted at the latest pose (before any odometry: skipped and
/// counted as 'no pose available'), other observations go to MRPT's own insertion.
/// `progress` gets the fraction done.
void replayObservations(const std::vector<mrpt::obs::CObservation::Ptr>& observations, SonarGridMap& map,
                        const std::function<void(double)>& progress = {});

}  // namespace sonar_nn
