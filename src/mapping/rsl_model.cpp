#include "sonar_nn_mapping/mapping/rsl_model.h"

#include <cmath>

#include "sonar_nn_mapping/mapping/resample.h"

namespace sonar_nn {

RangeSensorLayerModel::RangeSensorLayerModel(const RobotConfig& robot, const LocalMapGeometry& geometry,
                                             const RslModelOptions& options)
    : geometry_(geometry),
      options_(options),
      max_angle_rad_(robot.beam.main_lobe_half_angle_rad),
      max_range_m_(robot.range.max_m) {
  for (int j = 0; j < geometry_.cells; ++j) {
    for (int i = 0; i < geometry_.cells; ++i) {
      if (geometry_.isFootprint(i, j)) continue;
      const Vec2 c = geometry_.cellCentre(i, j);
      for (size_t s = 0; s < robot.sonars.size(); ++s) {
        const SonarMount& m = robot.sonars[s];
        const Vec2 d = c - Vec2(m.x_m, m.y_m);
        const double off = std::abs(std::remainder(std::atan2(d.y(), d.x()) - m.yaw_rad, 2 * M_PI));
        if (off <= max_angle_rad_) covers_.push_back(Cover{geometry_.index(i, j), static_cast<int>(s), d.norm(), off});
      }
    }
  }
}

double RangeSensorLayerModel::cellProbability(double d, double theta, double z) const {
  const double gamma = 1.0 - std::pow(theta / max_angle_rad_, 2);
  const double delta = 1.0 - (1.0 + std::tanh(2.0 * (z - options_.phi_m))) / 2.0;
  const double lambda = std::max(0.0, gamma * delta);
  const double w = std::max(options_.min_peak_m, options_.peak_fraction * z);
  if (d < z - w) return 0.5 * (1.0 - lambda);
  if (d <= z + w) {
    const double u = (d - z) / w;  // -1 .. 1; the peak at the reading
    return 0.5 * (1.0 + lambda * (1.0 - u * u));
  }
  return 0.5;
}

void RangeSensorLayerModel::fillLocalMap(const SonarRing& ring, LocalMap& out) const {
  out.geometry = geometry_;
  std::vector<double> l(geometry_.count(), 0.0);
  for (const auto& c : covers_) {
    const double z = ring.range_m[c.sonar];
    if (z >= max_range_m_ && !options_.clear_on_max_reading) continue;
    l[c.cell] += logOdds(cellProbability(c.distance_m, c.off_axis_rad, z));
  }
  out.p_occ.resize(geometry_.count());
  for (int k = 0; k < geometry_.count(); ++k) out.p_occ[k] = l[k] == 0.0 ? 0.5 : fromLogOdds(l[k]);
  markFootprintFree(out);
}

}  // namespace sonar_nn
