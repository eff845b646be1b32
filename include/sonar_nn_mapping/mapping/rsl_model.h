// The analytic sonar model of ROS costmap's range_sensor_layer (after Ribo & Pinz 2001).
#pragma once

#include "sonar_nn_mapping/mapping/inverse_model.h"
#include "sonar_nn_mapping/sensor/robot_config.h"

namespace sonar_nn {

struct RslModelOptions {
  double phi_m = 1.2;           ///< range at which confidence halves: delta(r) = 1 - (1 + tanh(2 (r - phi))) / 2
  double peak_fraction = 0.05;  ///< half width of the occupied peak, as a fraction of the reading
  double min_peak_m = 0.06;     ///< ... and at least this (one local-map half cell)
  bool clear_on_max_reading = false;  ///< the layer's default: no-echo readings change nothing
};

/// For a cell at distance d and angle theta off a sonar's axis (inside its cone, max_angle =
/// the main lobe half width), with reading z: gamma = 1 - (theta / max_angle)^2,
/// lambda = delta(z) gamma; nearer than the peak P = 0.5 (1 - lambda) (free), within the peak
/// P rises to 0.5 (1 + lambda) at d = z, beyond 0.5. Several cones over a cell combine with
/// Bayes' rule, as the layer's successive updates do.
class RangeSensorLayerModel : public InverseSensorModel {
 public:
  RangeSensorLayerModel(const RobotConfig& robot, const LocalMapGeometry& geometry = {}, const RslModelOptions& options = {});
  std::string name() const override { return "rsl"; }
  const LocalMapGeometry& geometry() const override { return geometry_; }
  void fillLocalMap(const SonarRing& ring, LocalMap& out) const override;

  /// P(occupied) of one cell for one reading (exposed for tests).
  double cellProbability(double distance_m, double off_axis_rad, double reading_m) const;

 private:
  struct Cover {
    int cell, sonar;
    double distance_m, off_axis_rad;
  };
  LocalMapGeometry geometry_;
  RslModelOptions options_;
  double max_angle_rad_, max_range_m_;
  std::vector<Cover> covers_;
};

}  // namespace sonar_nn
