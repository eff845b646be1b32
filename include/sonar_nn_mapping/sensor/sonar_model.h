// Leonard & Durrant-Whyte's geometric sonar model with specular multi-path, diffuse
// (rough-surface) returns and short-range side lobes.
#pragma once

#include <random>

#include "sonar_nn_mapping/sensor/robot_config.h"
#include "sonar_nn_mapping/world/raycast.h"
#include "sonar_nn_mapping/world/targets.h"

namespace sonar_nn {

/// What produced a reading.
enum class EchoSource { kNone, kPlane, kCorner, kEdge, kCylinder, kDiffuse, kSideLobe, kMultipath };
const char* echoSourceName(EchoSource source);

struct SonarEcho {
  double range_m = 0.0;  ///< noise-free first-echo range (half the round-trip path)
  EchoSource source = EchoSource::kNone;
  bool hasEcho() const { return source != EchoSource::kNone; }
};

/// The sonar model for one plant and one transducer type. A transducer at `position` whose
/// beam axis points along `axis_rad` (world frame) hears the first echo among:
///  - planes (Eq. 1): the perpendicular distance, when the wall's normal is within the plane
///    visibility angle of the axis (or within the side-lobe angle at short range), the foot
///    of the perpendicular lies on the wall and nothing occludes it;
///  - corners and edges (Eq. 2): the distance to the point, when the transducer lies in the
///    target's wedge and the bearing is within the corner / edge visibility angle;
///  - cylinders (Eq. 3): distance to the centre minus the radius, bearing within the plane
///    visibility angle;
///  - diffuse returns: the nearest point in the main lobe of a surface whose incidence there
///    is below roughness x diffuse_max_incidence (nothing for smooth surfaces);
///  - otherwise the burst is mirrored: the axis ray is traced through up to max_bounces
///    specular reflections, and an echo that finds its way back into the main lobe gives
///    half the total path (longer than the true distance); else no echo.
class SonarModel {
 public:
  SonarModel(const Plant& plant, const BeamModel& beam, const RangeModel& range);

  /// Noise-free geometric first echo.
  SonarEcho idealEcho(const Vec2& position, double axis_rad) const;

  /// What the sensor reports: the ideal echo with range noise, clamped to [min, max]; no
  /// echo reads as the maximum range.
  double reading(const Vec2& position, double axis_rad, std::mt19937_64& rng) const;

  /// Distance to the first surface along the beam axis, or the maximum range.
  double axisDistance(const Vec2& position, double axis_rad) const;

  /// Distance to the nearest surface point inside the main lobe, or the maximum range.
  double nearestInBeam(const Vec2& position, double axis_rad) const;

  const RangeModel& range() const { return range_; }
  const BeamModel& beam() const { return beam_; }

 private:
  void planeEchoes(const Vec2& s, const Vec2& axis, double& best, EchoSource& source) const;
  void pointEchoes(const Vec2& s, const Vec2& axis, double& best, EchoSource& source) const;
  void diffuseEchoes(const Vec2& s, double axis_rad, double& best, EchoSource& source) const;
  double multipathEcho(const Vec2& s, const Vec2& axis) const;

  RayCaster caster_;
  std::vector<PointTarget> targets_;
  BeamModel beam_;
  RangeModel range_;
};

/// Angle between two unit vectors, radians in [0, pi].
double angleBetween(const Vec2& a, const Vec2& b);

}  // namespace sonar_nn
