// The learned sensor model as a whole: network, input scaling, encoding, the robot it was
// trained for and where it came from; its self-describing YAML file.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "sonar_nn_mapping/nn/features.h"
#include "sonar_nn_mapping/nn/mlp.h"

namespace sonar_nn {

struct SensorNet {
  Mlp net;
  FeatureEncoding encoding = FeatureEncoding::kMirrored;
  Eigen::VectorXd input_mean;   ///< x_scaled = (x - mean) / scale
  Eigen::VectorXd input_scale;
  std::string robot_name;
  std::vector<double> sensor_yaw_rad;  ///< the sonar axes it was trained for
  /// Provenance: seed, sample counts, validation and test figures, date, command.
  std::vector<std::pair<std::string, std::string>> provenance;

  /// Throws InputError unless the robot has the same sonar count and axes (within 0.5 deg).
  void checkCompatible(const RobotConfig& robot, const std::string& model_source) const;
};

/// Writes the model as YAML (17 significant digits: loading gives the same numbers). Atomic.
void saveSensorNet(const std::string& path, const SensorNet& model);

/// Reads a model file. Truncated or malformed files, NaN / Inf weights and layer sizes that
/// do not chain are refused with InputError naming the file, line and field.
SensorNet loadSensorNet(const std::string& path);

}  // namespace sonar_nn
