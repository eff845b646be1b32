#include "sonar_nn_mapping/mapping/resample.h"

#include <algorithm>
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
  double weighted = 0.0, total = 0.0;
  for (int dj = 0; dj <= 1; ++dj) {
    for (int di = 0; di <= 1; ++di) {
      const double d = std::hypot(fx - (i0 + di), fy - (j0 + dj)) * g.cell_m;
      const double value = map.p_occ[g.index(i0 + di, j0 + dj)];
      if (d < 1e-9) {
        p_occ = value;
        return true;
      }
      weighted += value / d;
      total += 1.0 / d;
    }
  }
  p_occ = weighted / total;
  return true;
}

double logOdds(double p) {
  const double q = std::clamp(p, 1e-6, 1.0 - 1e-6);
  return std::log(q / (1.0 - q));
}

double fromLogOdds(double l) { return 1.0 / (1.0 + std::exp(-l)); }

}  // namespace sonar_nn
