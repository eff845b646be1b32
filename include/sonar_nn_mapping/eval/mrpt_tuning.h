// Tuning MRPT's stock sonar insertion options on training plants: the mrpt-tuned baseline.
#pragma once

#include <mrpt/maps/COccupancyGridMap2D.h>
#include <mrpt/obs/CObservation.h>

#include <functional>
#include <vector>

#include "sonar_nn_mapping/sensor/robot_config.h"
#include "sonar_nn_mapping/world/ground_truth.h"

namespace sonar_nn {

/// One training plant's run: its observations, its ground truth and the true path (not owned).
struct MrptTuningScenario {
  const std::vector<mrpt::obs::CObservation::Ptr>* observations;
  const TruthGrid* truth;
  const std::vector<Vec2>* path;
};

struct MrptTuningResult {
  mrpt::maps::COccupancyGridMap2D::TInsertionOptions options;
  double balanced = 0;    ///< mean balanced accuracy over the scenarios
  double false_free = 0;  ///< mean false-free rate
};

/// Grid-searches maxOccupancyUpdateCertainty, maxFreenessUpdateCertainty,
/// maxDistanceInsertion and considerInvalidRangesAsFreeSpace (120 sets), mapping every
/// scenario with each; returns every set, best first (mean balanced accuracy, ties: the
/// lower false-free rate). `progress(done, total)` is called after each occupancy value.
std::vector<MrptTuningResult> tuneMrptInsertion(const std::vector<MrptTuningScenario>& scenarios, const RobotConfig& robot,
                                                const std::function<void(size_t, size_t)>& progress = {});

}  // namespace sonar_nn
