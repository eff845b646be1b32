// Mapping one log with several sensor models and scoring each on the same cells.
#pragma once

#include <mrpt/obs/CObservation.h>

#include <string>
#include <vector>

#include "sonar_nn_mapping/eval/map_score.h"
#include "sonar_nn_mapping/mapping/sensor_model_registry.h"
#include "sonar_nn_mapping/mapping/sonar_grid_map.h"

namespace sonar_nn {

/// Every model `sonar_nn compare` runs, in table order: all of sensorModels().
std::vector<std::string> comparedModels();

struct ModelRun {
  std::string model;
  MapScore score;
  Raster<double> p_occ;
  double seconds = 0.0;  ///< replay wall-clock time
  size_t rings = 0;
};

/// Maps the observations with one model (a fresh grid sized to the odometry's extent plus
/// `margin_m`) and scores it against the truth near the path.
ModelRun mapAndScore(const std::vector<mrpt::obs::CObservation::Ptr>& observations, const std::string& model,
                     const RobotConfig& robot, const std::string& nn_model_file, const Plant* plant, const TruthGrid& truth,
                     const std::vector<Vec2>& path, double resolution_m = 0.05, double margin_m = 3.0,
                     const ModelSettings& settings = {});

/// The same with a given inserter (for tuning MRPT's options).
ModelRun mapAndScoreWith(const std::vector<mrpt::obs::CObservation::Ptr>& observations, std::shared_ptr<RingInserter> inserter,
                         const RobotConfig& robot, const TruthGrid& truth, const std::vector<Vec2>& path,
                         double resolution_m = 0.05, double margin_m = 3.0);

}  // namespace sonar_nn
