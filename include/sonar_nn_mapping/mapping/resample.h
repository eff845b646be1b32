// The paper's Eq. 4 (local map -> global grid) and Bayes fusion in log-odds.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "sonar_nn_mapping/sensor/local_map.h"

namespace sonar_nn {

/// Eq. 4: the inverse-distance weighted mean of the four local cells whose centres are
/// nearest to `local_point` (robot frame). A point that coincides with a cell centre takes
/// that cell's value. Returns false (and leaves `p_occ` alone) when the four cells are not
/// all inside the local map.
inline bool resampleEq4(const LocalMap& map, const Vec2& local_point, double& p_occ);

/// Log-odds of a probability, clamped to keep it finite.
double logOdds(double p);
/// logOdds through a table with linear interpolation (within 1e-5 of logOdds for p in
/// [1e-4, 1 - 1e-4], exact outside): the hot path of the Bayes update.
double fastLogOdds(double p);
/// Probability of a log-odds value.
double fromLogOdds(double l);

/// One Bayes update of a cell's occupancy log-odds with an observation p (prior p0 = 0.5
/// unless given): l += log(p / (1 - p)) - log(p0 / (1 - p0)). p = p0 leaves l unchanged.
inline double bayesUpdate(double l, double p, double p0 = 0.5) {
  return p0 == 0.5 ? l + fastLogOdds(p) : l + fastLogOdds(p) - fastLogOdds(p0);
}

// Inline: it runs for every global cell under every local map.
inline bool resampleEq4(const LocalMap& map, const Vec2& local_point, double& p_occ) {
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

}  // namespace sonar_nn
