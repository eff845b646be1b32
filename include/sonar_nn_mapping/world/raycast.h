// Ray casting against a plant's exact geometry.
#pragma once

#include <optional>

#include "sonar_nn_mapping/world/plant.h"

namespace sonar_nn {

/// The first surface a ray meets.
struct RayHit {
  double distance_m = 0.0;
  Vec2 point = Vec2::Zero();
  Vec2 normal = Vec2::Zero();  ///< unit normal of the surface, facing the ray's origin
  double roughness = 0.0;
  /// Angle between the ray and the surface normal (0 = perpendicular incidence), radians.
  double incidence_rad = 0.0;
};

/// Precomputed geometry of a plant for repeated ray casts.
class RayCaster {
 public:
  explicit RayCaster(const Plant& plant);

  /// First hit of the ray from `origin` along unit `direction`, not farther than `max_m`
  /// and not nearer than `min_m` (to leave a surface just hit).
  std::optional<RayHit> cast(const Vec2& origin, const Vec2& direction, double max_m, double min_m = 1e-9) const;

  /// True when the straight segment from a to b crosses no surface (ends excluded by `slack_m`).
  bool clearLine(const Vec2& a, const Vec2& b, double slack_m = 1e-6) const;

  const std::vector<Wall>& segments() const { return segments_; }
  const std::vector<Cylinder>& cylinders() const { return cylinders_; }

 private:
  std::vector<Wall> segments_;
  std::vector<Cylinder> cylinders_;
};

}  // namespace sonar_nn
