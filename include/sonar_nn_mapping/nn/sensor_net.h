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

/// The dead zone `sonar_nn train` writes into new models (chosen on validation plants, seeds
/// 500-506, for the B21 and the P3-DX front array: see docs/RESULTS.md).
inline constexpr double kDefaultOutputDeadZone = 0.15;

struct SensorNet {
  Mlp net;
  FeatureEncoding encoding = FeatureEncoding::kMirrored;
  Eigen::VectorXd input_mean;   ///< x_scaled = (x - mean) / scale
  Eigen::VectorXd input_scale;
  std::string robot_name;
  std::vector<double> sensor_yaw_rad;  ///< the sonar axes it was trained for
  /// Outputs within this distance of 0.5 are taken as 0.5, and those beyond are moved this
  /// much towards it, before they reach the grid: a network taught "unknown" (0.5) for cells
  /// no reading says anything about still answers 0.45 or 0.55 there, and hundreds of rings
  /// of such near-0.5 evidence would add up to free (or occupied) space behind walls. 0: the
  /// seed paper's configuration (every output fused as it is).
  double output_dead_zone = 0.0;
  /// Optional: outputs above 0.5 get a dead zone of their own (the occupied side); below 0:
  /// `output_dead_zone` on both sides. A wider occupied side drops the weak "occupied" an echo
  /// spreads around a rough wall (the thick walls) and lets the free evidence there through.
  double output_dead_zone_occupied = -1.0;
  double occupiedDeadZone() const { return output_dead_zone_occupied >= 0.0 ? output_dead_zone_occupied : output_dead_zone; }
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
