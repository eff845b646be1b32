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

/// Feeds the observations in order: each CObservationOdometry sets the robot pose, each
/// CObservationRange is inserted at the latest pose (before any odometry: skipped and
/// counted as 'no pose available'), other observations go to MRPT's own insertion.
/// `progress` gets the fraction done.
void replayObservations(const std::vector<mrpt::obs::CObservation::Ptr>& observations, SonarGridMap& map,
                        const std::function<void(double)>& progress = {});

}  // namespace sonar_nn
