#include "sonar_nn_mapping/world/raycast.h"

#include <cmath>

namespace sonar_nn {
namespace {

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

RayCaster::RayCaster(const Plant& plant) : segments_(plant.allSegments()), cylinders_(plant.cylinders) {}

std::optional<RayHit> RayCaster::cast(const Vec2& origin, const Vec2& direction, double max_m, double min_m) const {
  std::optional<RayHit> best;
  double best_t = max_m;
  for (const auto& w : segments_) {
    const Vec2 e = w.b - w.a;
    const double denom = cross(direction, e);
    if (std::abs(denom) < 1e-12) continue;  // parallel
    const Vec2 d = w.a - origin;
    const double t = cross(d, e) / denom;
    const double s = cross(d, direction) / denom;
    if (t < min_m || t > best_t || s < 0.0 || s > 1.0) continue;
    best_t = t;
    Vec2 n(-e.y(), e.x());
    n.normalize();
    if (n.dot(direction) > 0.0) n = -n;
    best = RayHit{t, origin + t * direction, n, w.surface.roughness, std::acos(std::min(1.0, -n.dot(direction)))};
  }
  for (const auto& c : cylinders_) {
    const Vec2 oc = origin - c.centre;
    const double b = oc.dot(direction);
    const double disc = b * b - (oc.squaredNorm() - c.radius_m * c.radius_m);
    if (disc < 0.0) continue;
    const double t = -b - std::sqrt(disc);  // the near side: rays start outside cylinders
    if (t < min_m || t > best_t) continue;
    best_t = t;
    const Vec2 p = origin + t * direction;
    const Vec2 n = (p - c.centre).normalized();
    best = RayHit{t, p, n, c.surface.roughness, std::acos(std::min(1.0, std::abs(n.dot(direction))))};
  }
  return best;
}

bool RayCaster::clearLine(const Vec2& a, const Vec2& b, double slack_m) const {
  const double len = (b - a).norm();
  if (len <= 2 * slack_m) return true;
  const auto hit = cast(a, (b - a) / len, len - slack_m, slack_m);
  return !hit.has_value();
}

}  // namespace sonar_nn
