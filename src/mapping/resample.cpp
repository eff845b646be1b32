#include "sonar_nn_mapping/mapping/resample.h"

#include <algorithm>
#include <Eigen/Core>
#include <cmath>

namespace sonar_nn {

namespace detail {

LogitTable::LogitTable() {
  for (int i = 0; i <= kBins; ++i) {
    const double p = std::clamp(static_cast<double>(i) / kBins, 1e-6, 1.0 - 1e-6);
    table[i] = std::log(p / (1.0 - p));
  }
}

const LogitTable kLogitTable;

}  // namespace detail

double logOdds(double p) {
  const double q = std::clamp(p, 1e-6, 1.0 - 1e-6);
  return std::log(q / (1.0 - q));
}

double fromLogOdds(double l) { return 1.0 / (1.0 + std::exp(-l)); }

}  // namespace sonar_nn
