// The oracle: what an ideal range sensor with the sonars' beams would show from the ring's
// pose, ray-cast in the plant's exact geometry (no specular errors, no noise).
#pragma once

#include "sonar_nn_mapping/mapping/inverse_model.h"
#include "sonar_nn_mapping/sensor/robot_config.h"
#include "sonar_nn_mapping/world/raycast.h"

namespace sonar_nn {

class OracleInverseModel : public InverseSensorModel {
 public:
  /// `p_occ` / `p_free`: what a cell at / before the true surface along a beam gets.
  OracleInverseModel(const Plant& plant, const RobotConfig& robot, const LocalMapGeometry& geometry = {},
                     double p_occ = 0.7, double p_free = 0.3, double thickness_m = 0.15);
  std::string name() const override { return "oracle"; }
  const LocalMapGeometry& geometry() const override { return geometry_; }
  /// Ignores the ring's ranges; uses its pose.
  void fillLocalMap(const SonarRing& ring, LocalMap& out) const override;

 private:
  RayCaster caster_;
  RobotConfig robot_;
  LocalMapGeometry geometry_;
  double p_occ_, p_free_, thickness_m_;
};

}  // namespace sonar_nn
