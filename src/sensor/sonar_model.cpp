#include "sonar_nn_mapping/sensor/sonar_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sonar_nn {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDiffuseRayStep_rad = 0.5 * M_PI / 180.0;

Vec2 unit(double angle) { return Vec2(std::cos(angle), std::sin(angle)); }

void consider(double range, EchoSource kind, double& best, EchoSource& source) {
  if (range < best) {
    best = range;
    source = kind;
  }
}

}  // namespace

const char* echoSourceName(EchoSource source) {
  switch (source) {
    case EchoSource::kNone: return "none";
    case EchoSource::kPlane: return "plane";
    case EchoSource::kCorner: return "corner";
    case EchoSource::kEdge: return "edge";
    case EchoSource::kCylinder: return "cylinder";
    case EchoSource::kDiffuse: return "diffuse";
    case EchoSource::kSideLobe: return "side-lobe";
    case EchoSource::kMultipath: return "multipath";
  }
  return "none";
}

double angleBetween(const Vec2& a, const Vec2& b) { return std::acos(std::clamp(a.dot(b), -1.0, 1.0)); }

SonarModel::SonarModel(const Plant& plant, const BeamModel& beam, const RangeModel& range)
    : caster_(plant), targets_(derivePointTargets(plant)), beam_(beam), range_(range) {}

void SonarModel::planeEchoes(const Vec2& s, const Vec2& axis, double& best, EchoSource& source) const {
  for (const auto& w : caster_.segments()) {
    const Vec2 e = w.b - w.a;
    const double len = e.norm();
    const Vec2 n = Vec2(-e.y(), e.x()) / len;
    const double signed_d = n.dot(s - w.a);
    const double d = std::abs(signed_d);
    if (d < 1e-9 || d >= best) continue;
    const double along = (s - w.a).dot(e) / (len * len);
    if (along < 0.0 || along > 1.0) continue;  // the perpendicular misses the wall
    const Vec2 bearing = signed_d > 0 ? Vec2(-n) : n;
    const double off_axis = angleBetween(axis, bearing);
    const bool main = off_axis < beam_.plane_visibility_rad;
    const bool side = off_axis < beam_.side_lobe_half_angle_rad && d < beam_.side_lobe_max_range_m;
    if (!main && !side) continue;
    const Vec2 foot = s + d * bearing;
    if (!caster_.clearLine(s, foot, 1e-4)) continue;
    consider(d, main ? EchoSource::kPlane : EchoSource::kSideLobe, best, source);
  }
  for (const auto& c : caster_.cylinders()) {
    const Vec2 to_centre = c.centre - s;
    const double dist = to_centre.norm() - c.radius_m;
    if (dist <= 0.0 || dist >= best) continue;
    const Vec2 bearing = to_centre.normalized();
    const double off_axis = angleBetween(axis, bearing);
    const bool main = off_axis < beam_.plane_visibility_rad;
    const bool side = off_axis < beam_.side_lobe_half_angle_rad && dist < beam_.side_lobe_max_range_m;
    if (!main && !side) continue;
    if (!caster_.clearLine(s, s + dist * bearing, 1e-4)) continue;
    consider(dist, main ? EchoSource::kCylinder : EchoSource::kSideLobe, best, source);
  }
}

void SonarModel::pointEchoes(const Vec2& s, const Vec2& axis, double& best, EchoSource& source) const {
  for (const auto& t : targets_) {
    const Vec2 to_target = t.position - s;
    const double dist = to_target.norm();
    if (dist < 1e-9 || dist >= best || !t.visibleFrom(s)) continue;
    const bool corner = t.kind == PointTarget::Kind::kCorner;
    const double visibility = corner ? beam_.corner_visibility_rad : beam_.edge_visibility_rad;
    if (angleBetween(axis, to_target / dist) >= visibility) continue;
    if (!caster_.clearLine(s, t.position, 1e-3)) continue;
    consider(dist, corner ? EchoSource::kCorner : EchoSource::kEdge, best, source);
  }
}

void SonarModel::diffuseEchoes(const Vec2& s, double axis_rad, double& best, EchoSource& source) const {
  const double half = beam_.main_lobe_half_angle_rad;
  const int steps = std::max(1, static_cast<int>(std::ceil(2.0 * half / kDiffuseRayStep_rad)));
  for (int k = 0; k <= steps; ++k) {
    const double a = axis_rad - half + 2.0 * half * k / steps;
    const auto hit = caster_.cast(s, unit(a), std::min(best, range_.max_m));
    if (!hit || hit->roughness <= 0.0) continue;
    if (hit->incidence_rad < hit->roughness * beam_.diffuse_max_incidence_rad) {
      consider(hit->distance_m, EchoSource::kDiffuse, best, source);
    }
  }
}

double SonarModel::multipathEcho(const Vec2& s, const Vec2& axis) const {
  Vec2 p = s;
  Vec2 dir = axis;
  double path = 0.0;
  const double max_path = 2.0 * range_.max_m;
  for (int bounce = 0; bounce <= beam_.max_bounces; ++bounce) {
    const auto hit = caster_.cast(p, dir, max_path - path, 1e-6);
    if (!hit) return kInf;
    path += hit->distance_m;
    p = hit->point;
    const Vec2 reflected = dir - 2.0 * dir.dot(hit->normal) * hit->normal;
    if (bounce >= 1) {
      // Can the energy scattered here reach the transducer and be received in its main lobe?
      const Vec2 back = s - p;
      const double back_len = back.norm();
      const Vec2 back_dir = back / back_len;
      const bool specular_back = angleBetween(reflected, back_dir) < beam_.plane_visibility_rad;
      const bool diffuse_back = angleBetween(hit->normal, back_dir) < hit->roughness * beam_.diffuse_max_incidence_rad;
      const bool received = angleBetween(axis, -back_dir) < beam_.main_lobe_half_angle_rad;
      if ((specular_back || diffuse_back) && received && caster_.clearLine(p, s, 1e-4)) {
        const double range = (path + back_len) / 2.0;
        return range < range_.max_m ? range : kInf;
      }
    }
    dir = reflected;
    p += 1e-6 * dir;
  }
  return kInf;
}

SonarEcho SonarModel::idealEcho(const Vec2& position, double axis_rad) const {
  const Vec2 axis = unit(axis_rad);
  double best = range_.max_m;
  EchoSource source = EchoSource::kNone;
  planeEchoes(position, axis, best, source);
  pointEchoes(position, axis, best, source);
  diffuseEchoes(position, axis_rad, best, source);
  if (source == EchoSource::kNone) {
    const double r = multipathEcho(position, axis);
    if (r < best) {
      best = r;
      source = EchoSource::kMultipath;
    }
  }
  return SonarEcho{source == EchoSource::kNone ? range_.max_m : best, source};
}

double SonarModel::reading(const Vec2& position, double axis_rad, std::mt19937_64& rng) const {
  const SonarEcho echo = idealEcho(position, axis_rad);
  if (!echo.hasEcho()) return range_.max_m;
  const double sigma = range_.noise_sd_m + range_.noise_fraction * echo.range_m;
  std::normal_distribution<double> noise(0.0, 1.0);
  const double r = echo.range_m + sigma * noise(rng);
  return std::clamp(r, range_.min_m, range_.max_m);
}

double SonarModel::axisDistance(const Vec2& position, double axis_rad) const {
  const auto hit = caster_.cast(position, unit(axis_rad), range_.max_m);
  return hit ? hit->distance_m : range_.max_m;
}

double SonarModel::nearestInBeam(const Vec2& position, double axis_rad) const {
  const double half = beam_.main_lobe_half_angle_rad;
  const int steps = std::max(1, static_cast<int>(std::ceil(2.0 * half / kDiffuseRayStep_rad)));
  double best = range_.max_m;
  for (int k = 0; k <= steps; ++k) {
    const auto hit = caster_.cast(position, unit(axis_rad - half + 2.0 * half * k / steps), best);
    if (hit) best = std::min(best, hit->distance_m);
  }
  return best;
}

}  // namespace sonar_nn
