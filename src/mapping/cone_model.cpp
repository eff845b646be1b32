#include "sonar_nn_mapping/mapping/cone_model.h"

#include <cmath>

namespace sonar_nn {

ConeInverseModel::ConeInverseModel(const RobotConfig& robot, const LocalMapGeometry& geometry,
                                   const ConeModelOptions& options)
    : geometry_(geometry), options_(options), max_range_m_(robot.range.max_m) {
  beam_.assign(geometry_.count(), -1);
  distance_.assign(geometry_.count(), 0.0);
  for (int j = 0; j < geometry_.cells; ++j) {
    for (int i = 0; i < geometry_.cells; ++i) {
      const Vec2 c = geometry_.cellCentre(i, j);
      double best = robot.beam.main_lobe_half_angle_rad;
      for (size_t s = 0; s < robot.sonars.size(); ++s) {
        const SonarMount& m = robot.sonars[s];
        const Vec2 d = c - Vec2(m.x_m, m.y_m);
        const double off = std::abs(std::remainder(std::atan2(d.y(), d.x()) - m.yaw_rad, 2 * M_PI));
        if (off <= best) {
          best = off;
          beam_[geometry_.index(i, j)] = static_cast<int>(s);
          distance_[geometry_.index(i, j)] = d.norm();
        }
      }
    }
  }
}

void ConeInverseModel::fillLocalMap(const SonarRing& ring, LocalMap& out) const {
  out.geometry = geometry_;
  out.p_occ.assign(geometry_.count(), 0.5);
  for (int j = 0; j < geometry_.cells; ++j) {
    for (int i = 0; i < geometry_.cells; ++i) {
      const int k = geometry_.index(i, j);
      if (geometry_.isFootprint(i, j)) continue;
      if (beam_[k] < 0) continue;
      const double z = ring.range_m[beam_[k]];
      const double r = distance_[k];
      const bool echo = z < max_range_m_;
      if (echo && std::abs(r - z) <= options_.thickness_m / 2) out.p_occ[k] = options_.p_occ;
      else if (r < z) out.p_occ[k] = options_.p_free;
    }
  }
  markFootprintFree(out);
}

}  // namespace sonar_nn
