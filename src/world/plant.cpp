#include "sonar_nn_mapping/world/plant.h"

#include <algorithm>
#include <limits>

namespace sonar_nn {

std::vector<Wall> Plant::allSegments() const {
  std::vector<Wall> segments;
  forEachSegment([&](const Vec2& a, const Vec2& b, const Surface& s) { segments.push_back(Wall{a, b, s}); });
  return segments;
}

std::pair<Vec2, Vec2> Plant::bounds() const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Vec2 lo(kInf, kInf);
  Vec2 hi(-kInf, -kInf);
  auto grow = [&](const Vec2& p, double r) {
    lo = lo.cwiseMin(p - Vec2(r, r));
    hi = hi.cwiseMax(p + Vec2(r, r));
  };
  forEachSegment([&](const Vec2& a, const Vec2& b, const Surface&) {
    grow(a, 0.0);
    grow(b, 0.0);
  });
  for (const auto& c : cylinders) grow(c.centre, c.radius_m);
  for (const auto& s : solids) {
    for (const auto& v : s.outline) grow(v, 0.0);
  }
  if (lo.x() > hi.x()) return {Vec2::Zero(), Vec2::Zero()};
  return {lo, hi};
}

double distanceToSegment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 <= 0.0) return (p - a).norm();
  const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

bool pointInPolygon(const Vec2& p, const std::vector<Vec2>& vertices) {
  bool inside = false;
  const size_t n = vertices.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& vi = vertices[i];
    const Vec2& vj = vertices[j];
    if ((vi.y() > p.y()) != (vj.y() > p.y())) {
      const double x_cross = vj.x() + (p.y() - vj.y()) * (vi.x() - vj.x()) / (vi.y() - vj.y());
      if (p.x() < x_cross) inside = !inside;
    }
  }
  return inside;
}

bool SolidRegion::contains(const Vec2& p) const {
  if (!pointInPolygon(p, outline)) return false;
  return std::none_of(holes.begin(), holes.end(), [&](const auto& hole) { return pointInPolygon(p, hole); });
}

double distanceToNearestSurface(const Plant& plant, const Vec2& p) {
  double best = std::numeric_limits<double>::infinity();
  // Called for every cell of every labelled view: no list is built here.
  plant.forEachSegment([&](const Vec2& a, const Vec2& b, const Surface&) { best = std::min(best, distanceToSegment(p, a, b)); });
  for (const auto& c : plant.cylinders) {
    best = std::min(best, std::abs((p - c.centre).norm() - c.radius_m));
  }
  return best;
}

bool insideObstacle(const Plant& plant, const Vec2& p) {
  for (const auto& c : plant.cylinders) {
    if ((p - c.centre).norm() < c.radius_m) return true;
  }
  for (const auto& poly : plant.polygons) {
    if (pointInPolygon(p, poly.vertices)) return true;
  }
  return std::any_of(plant.solids.begin(), plant.solids.end(), [&](const SolidRegion& s) { return s.contains(p); });
}

}  // namespace sonar_nn
