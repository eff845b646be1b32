#include "sonar_nn_mapping/mapping/resample.h"

#include <algorithm>
#include <Eigen/Core>
#include <cmath>

namespace sonar_nn {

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
