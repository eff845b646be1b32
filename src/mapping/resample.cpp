#include "sonar_nn_mapping/mapping/resample.h"

#include <algorithm>
#include <Eigen/Core>
#include <cmath>

namespace sonar_nn {

bool resampleEq4(const LocalMap& map, const Vec2& local_point, double& p_occ) {
  const LocalMapGeometry& g = map.geometry;
  // Fractional cell index: cell i's centre sits at fx = i.
  const double fx = local_point.x() / g.cell_m + g.cells / 2.0 - 0.5;
  const double fy = local_point.y() / g.cell_m + g.cells / 2.0 - 0.5;
  const int i0 = static_cast<int>(std::floor(fx));
  const int j0 = static_cast<int>(std::floor(fy));
  if (i0 < 0 || j0 < 0 || i0 + 1 >= g.cells || j0 + 1 >= g.cells) return false;
  // The four nearest centres: (i0, j0), (i0+1, j0), (i0, j0+1), (i0+1, j0+1).
  const double u = fx - i0, v = fy - j0;
  const Eigen::Array4d ex(u, u - 1.0, u, u - 1.0), ey(v, v, v - 1.0, v - 1.0);
  const Eigen::Array4d d = (ex.square() + ey.square()).sqrt() * g.cell_m;
  const int k0 = g.index(i0, j0);
  const Eigen::Array4d value(map.p_occ[k0], map.p_occ[k0 + 1], map.p_occ[k0 + g.cells], map.p_occ[k0 + g.cells + 1]);
  Eigen::Index nearest = 0;
  if (d.minCoeff(&nearest) < 1e-9) {
    p_occ = value(nearest);  // a coincident centre: its value, no division by zero
    return true;
  }
  const Eigen::Array4d w = d.inverse();
  p_occ = (w * value).sum() / w.sum();
  return true;
}

namespace {

// logit(p) tabulated on [0, 1] with linear interpolation; the extremes use std::log.
class LogitTable {
 public:
  static constexpr int kBins = 8192;
  LogitTable() {
    for (int i = 0; i <= kBins; ++i) {
      const double p = std::clamp(static_cast<double>(i) / kBins, 1e-6, 1.0 - 1e-6);
      table_[i] = std::log(p / (1.0 - p));
    }
  }
  double operator()(double p) const {
    const double x = p * kBins;
    const int i = static_cast<int>(x);
    if (i < 1 || i >= kBins - 1) {
      const double q = std::clamp(p, 1e-6, 1.0 - 1e-6);
      return std::log(q / (1.0 - q));
    }
    const double t = x - i;
    return table_[i] + t * (table_[i + 1] - table_[i]);
  }

 private:
  double table_[kBins + 1];
};

const LogitTable kLogit;

}  // namespace

double fastLogOdds(double p) { return kLogit(p); }

double logOdds(double p) {
  const double q = std::clamp(p, 1e-6, 1.0 - 1e-6);
  return std::log(q / (1.0 - q));
}

double fromLogOdds(double l) { return 1.0 / (1.0 + std::exp(-l)); }

}  // namespace sonar_nn
