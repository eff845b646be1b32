// The paper's Eq. 4 (local map -> global grid) and Bayes fusion in log-odds.
#pragma once

#include "sonar_nn_mapping/mapping/local_map.h"

namespace sonar_nn {

/// Eq. 4: the inverse-distance weighted mean of the four local cells whose centres are
/// nearest to `local_point` (robot frame). A point that coincides with a cell centre takes
/// that cell's value. Returns false (and leaves `p_occ` alone) when the four cells are not
/// all inside the local map.
bool resampleEq4(const LocalMap& map, const Vec2& local_point, double& p_occ);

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

}  // namespace sonar_nn
