// Plane geometry types every layer shares: points in metres, poses with a heading.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace sonar_nn {

using Vec2 = Eigen::Vector2d;

/// Planar pose: position in metres, heading in radians (counter-clockwise from +x).
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double phi = 0.0;
};

/// An angle wrapped to (-pi, pi].
inline double wrapPi(double a) { return std::atan2(std::sin(a), std::cos(a)); }

}  // namespace sonar_nn
