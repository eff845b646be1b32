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

/// a (+) b: pose b, given in a's frame, expressed in a's parent frame.
inline Pose2 compose(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.phi), s = std::sin(a.phi);
  return Pose2{a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, wrapPi(a.phi + b.phi)};
}

/// The inverse pose: compose(a, inverse(a)) is the identity.
inline Pose2 inverse(const Pose2& a) {
  const double c = std::cos(a.phi), s = std::sin(a.phi);
  return Pose2{-c * a.x - s * a.y, s * a.x - c * a.y, wrapPi(-a.phi)};
}

/// b seen from a: compose(a, between(a, b)) == b.
inline Pose2 between(const Pose2& a, const Pose2& b) { return compose(inverse(a), b); }

}  // namespace sonar_nn
