// The network's inputs for a query point (seed paper §3, after Thrun): the four sonar
// readings whose beam axes are angularly nearest the point, and the point's polar
// coordinates, the angle expressed relative to those four sensors.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "sonar_nn_mapping/sensor/robot_config.h"

namespace sonar_nn {

/// Feature encodings. Both use the same four sensors (nearest beam axes to the point's
/// bearing from the robot centre) and give 9 inputs:
///   [r1, r2, r3, r4, rho, a1, a2, a3, a4]
/// rho is the point's distance from the robot centre, a_k the point's bearing minus sensor
/// k's axis (radians, wrapped).
///  - kMirrored ("nearest4-mirrored-v1", the default): sensors ordered by angular distance
///    (nearest first) and all angles multiplied by the side of the nearest axis the point
///    lies on, so a1 is in [0, half a spacing]: mirror-image sectors give identical inputs.
///  - kSignedOrder ("nearest4-ordered-v1"): the same sensors in counter-clockwise order, raw
///    signed angles (no mirroring): the alternative compared against.
enum class FeatureEncoding { kMirrored, kSignedOrder };
std::string encodingName(FeatureEncoding e);
FeatureEncoding parseEncoding(const std::string& name);  ///< throws InputError

constexpr int kFeatureCount = 9;

/// The point-dependent part of the features, fixed for a point in the robot frame.
struct PointFeatures {
  std::array<int, 4> sensors{};  ///< sonar indices in feature order
  double rho_m = 0.0;
  std::array<double, 4> angles_rad{};
};

/// Computes which sensors and angles describe a point (robot frame).
PointFeatures describePoint(const Vec2& point, const std::vector<SonarMount>& sonars, FeatureEncoding encoding);

/// Writes the 9 features for a point into `out` (raw, unscaled), reading `ranges` per sonar.
template <typename Column>
void writeFeatures(const PointFeatures& f, const std::vector<double>& ranges, Column&& out) {
  for (int k = 0; k < 4; ++k) out(k) = ranges[f.sensors[k]];
  out(4) = f.rho_m;
  for (int k = 0; k < 4; ++k) out(5 + k) = f.angles_rad[k];
}

}  // namespace sonar_nn
