// The classic inverse sonar model (Elfes / Moravec; Probabilistic Robotics Table 9.2).
#pragma once

#include "sonar_nn_mapping/mapping/inverse_model.h"
#include "sonar_nn_mapping/sensor/robot_config.h"

namespace sonar_nn {

struct ConeModelOptions {
  double p_occ = 0.7;         ///< within thickness / 2 of a reading shorter than max range
  double p_free = 0.3;        ///< nearer than the reading, inside the cone
  double thickness_m = 0.15;  ///< alpha: depth of the occupied arc
};

/// Each cell takes the beam whose axis is angularly nearest to it (as seen from that
/// sonar), if within the main lobe: occupied within alpha/2 of the reading (when the reading
/// is below the maximum range), free nearer, no information beyond or outside every cone.
class ConeInverseModel : public InverseSensorModel {
 public:
  ConeInverseModel(const RobotConfig& robot, const LocalMapGeometry& geometry = {}, const ConeModelOptions& options = {});
  std::string name() const override { return "cone"; }
  const LocalMapGeometry& geometry() const override { return geometry_; }
  void fillLocalMap(const SonarRing& ring, LocalMap& out) const override;

 private:
  LocalMapGeometry geometry_;
  ConeModelOptions options_;
  double max_range_m_;
  std::vector<int> beam_;         ///< per cell: sonar index or -1
  std::vector<double> distance_;  ///< per cell: distance from that sonar
};

}  // namespace sonar_nn
