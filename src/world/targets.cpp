#include "sonar_nn_mapping/world/targets.h"

#include <algorithm>
#include <cmath>

namespace sonar_nn {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;

double wrapTwoPi(double a) {
  a = std::fmod(a, kTwoPi);
  return a < 0.0 ? a + kTwoPi : a;
}

struct Ray {
  double angle_rad;
  double roughness;
};

// A junction: a point and the directions of the walls leaving it.
struct Junction {
  Vec2 position;
  std::vector<Ray> rays;
};

void addRay(std::vector<Junction>& junctions, const Vec2& p, const Vec2& towards, double roughness,
            double tolerance) {
  const Vec2 d = towards - p;
  const Ray ray{wrapTwoPi(std::atan2(d.y(), d.x())), roughness};
  for (auto& j : junctions) {
    if ((j.position - p).norm() <= tolerance) {
      j.rays.push_back(ray);
      return;
    }
  }
  junctions.push_back(Junction{p, {ray}});
}

}  // namespace

bool PointTarget::visibleFrom(const Vec2& from) const {
  const Vec2 d = from - position;
  if (d.squaredNorm() == 0.0) return false;
  const double rel = wrapTwoPi(std::atan2(d.y(), d.x()) - wedge_start_rad);
  return rel > 0.0 && rel < wedge_width_rad;
}

std::vector<PointTarget> derivePointTargets(const Plant& plant, const TargetOptions& options) {
  const std::vector<Wall> segments = plant.allSegments();
  std::vector<Junction> junctions;
  const double tol = options.junction_tolerance_m;
  for (const auto& w : segments) {
    addRay(junctions, w.a, w.b, w.surface.roughness, tol);
    addRay(junctions, w.b, w.a, w.surface.roughness, tol);
  }
  // T-junctions: a junction lying on the inside of another segment gets both its directions.
  for (auto& j : junctions) {
    for (const auto& w : segments) {
      if ((w.a - j.position).norm() <= tol || (w.b - j.position).norm() <= tol) continue;
      if (distanceToSegment(j.position, w.a, w.b) > tol) continue;
      addRay(junctions, j.position, w.a, w.surface.roughness, tol);
      addRay(junctions, j.position, w.b, w.surface.roughness, tol);
    }
  }

  std::vector<PointTarget> targets;
  for (auto& j : junctions) {
    std::sort(j.rays.begin(), j.rays.end(),
              [](const Ray& l, const Ray& r) { return l.angle_rad < r.angle_rad; });
    const size_t n = j.rays.size();
    for (size_t i = 0; i < n; ++i) {
      const Ray& first = j.rays[i];
      const Ray& second = j.rays[(i + 1) % n];
      double width = n == 1 ? kTwoPi : wrapTwoPi(second.angle_rad - first.angle_rad);
      if (n > 1 && width < 1e-9) continue;  // two walls leaving in the same direction
      if (std::abs(width - M_PI) <= options.straight_tolerance_rad) continue;
      PointTarget t;
      t.kind = width < M_PI ? PointTarget::Kind::kCorner : PointTarget::Kind::kEdge;
      t.position = j.position;
      t.wedge_start_rad = first.angle_rad;
      t.wedge_width_rad = width;
      t.surface.roughness = std::max(first.roughness, second.roughness);
      targets.push_back(t);
    }
  }
  return targets;
}

}  // namespace sonar_nn
