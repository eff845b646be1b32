#include "sonar_nn_mapping/nn/features.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "sonar_nn_mapping/common/error.h"

namespace sonar_nn {

std::string encodingName(FeatureEncoding e) {
  return e == FeatureEncoding::kMirrored ? "nearest4-mirrored-v1" : "nearest4-ordered-v1";
}

FeatureEncoding parseEncoding(const std::string& name) {
  if (name == "nearest4-mirrored-v1" || name == "mirrored") return FeatureEncoding::kMirrored;
  if (name == "nearest4-ordered-v1" || name == "ordered") return FeatureEncoding::kSignedOrder;
  throw InputError("unknown feature encoding '" + name + "' (known: nearest4-mirrored-v1, nearest4-ordered-v1)");
}

PointFeatures describePoint(const Vec2& point, const std::vector<SonarMount>& sonars, FeatureEncoding encoding) {
  const double bearing = std::atan2(point.y(), point.x());
  std::vector<int> order(sonars.size());
  std::iota(order.begin(), order.end(), 0);
  std::vector<double> diff(sonars.size());
  for (size_t i = 0; i < sonars.size(); ++i) diff[i] = wrapPi(bearing - sonars[i].yaw_rad);
  const size_t k = std::min<size_t>(4, sonars.size());
  std::partial_sort(order.begin(), order.begin() + k, order.end(), [&](int a, int b) {
    const double da = std::abs(diff[a]), db = std::abs(diff[b]);
    return da != db ? da < db : a < b;
  });
  PointFeatures f;
  f.rho_m = point.norm();
  std::array<int, 4> chosen{};
  for (size_t i = 0; i < 4; ++i) chosen[i] = order[std::min(i, k - 1)];
  if (encoding == FeatureEncoding::kMirrored) {
    const double side = diff[chosen[0]] >= 0.0 ? 1.0 : -1.0;
    for (int i = 0; i < 4; ++i) {
      f.sensors[i] = chosen[i];
      f.angles_rad[i] = side * diff[chosen[i]];
    }
  } else {
    // Counter-clockwise order: by decreasing bearing-minus-axis.
    std::sort(chosen.begin(), chosen.end(), [&](int a, int b) { return diff[a] > diff[b]; });
    for (int i = 0; i < 4; ++i) {
      f.sensors[i] = chosen[i];
      f.angles_rad[i] = diff[chosen[i]];
    }
  }
  return f;
}

}  // namespace sonar_nn
