#include "sonar_nn_mapping/mapping/oracle_model.h"

#include <cmath>

#include "sonar_nn_mapping/sensor/robot_config.h"

namespace sonar_nn {

OracleInverseModel::OracleInverseModel(const Plant& plant, const RobotConfig& robot, const LocalMapGeometry& geometry,
                                       double p_occ, double p_free, double thickness_m)
    : caster_(plant), robot_(robot), geometry_(geometry), p_occ_(p_occ), p_free_(p_free), thickness_m_(thickness_m) {}

void OracleInverseModel::fillLocalMap(const SonarRing& ring, LocalMap& out) const {
  out.geometry = geometry_;
  out.p_occ.assign(geometry_.count(), 0.5);
  const double c = std::cos(ring.pose.phi), s = std::sin(ring.pose.phi);
  for (int j = 0; j < geometry_.cells; ++j) {
    for (int i = 0; i < geometry_.cells; ++i) {
      const int k = geometry_.index(i, j);
      if (geometry_.isFootprint(i, j)) continue;
      const Vec2 local = geometry_.cellCentre(i, j);
      const Vec2 world(ring.pose.x + c * local.x() - s * local.y(), ring.pose.y + s * local.x() + c * local.y());
      for (const auto& mount : robot_.sonars) {
        const Pose2 sp = sonarWorldPose(ring.pose, mount);
        const Vec2 d = world - Vec2(sp.x, sp.y);
        const double dist = d.norm();
        const double off = std::abs(std::remainder(std::atan2(d.y(), d.x()) - sp.phi, 2 * M_PI));
        if (off > robot_.beam.main_lobe_half_angle_rad || dist < 1e-9) continue;
        const auto hit = caster_.cast(Vec2(sp.x, sp.y), d / dist, robot_.range.max_m);
        const double surface = hit ? hit->distance_m : robot_.range.max_m;
        if (hit && std::abs(dist - surface) <= thickness_m_ / 2) {
          out.p_occ[k] = p_occ_;
          break;
        }
        if (dist < surface) out.p_occ[k] = p_free_;
      }
    }
  }
  markFootprintFree(out);
}

}  // namespace sonar_nn
