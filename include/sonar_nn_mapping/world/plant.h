// A plant: the indoor space the robot maps (walls, obstacles, surfaces), with exact geometry.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "sonar_nn_mapping/common/geometry.h"

namespace sonar_nn {

/// Surface roughness in [0, 1]: 0 is a perfectly smooth (specular) surface such as
/// varnished wood, glass or tiles; 1 is a rough (diffuse) surface such as granular paint or
/// brick. Values in between interpolate the sonar behaviour.
struct Surface {
  static constexpr double kSmooth = 0.0;
  static constexpr double kRough = 1.0;
  double roughness = kSmooth;
};

/// A wall: one straight line segment; both faces reflect.
struct Wall {
  Vec2 a = Vec2::Zero();
  Vec2 b = Vec2::Zero();
  Surface surface;
  double length() const { return (b - a).norm(); }
};

/// A free-standing cylinder (pillar, bin, table leg).
struct Cylinder {
  Vec2 centre = Vec2::Zero();
  double radius_m = 0.0;
  Surface surface;
};

/// A free-standing closed polygon (box, cabinet); vertices in order, implicitly closed.
struct PolygonObstacle {
  std::vector<Vec2> vertices;
  Surface surface;
};

/// A region of solid material whose boundary is made of walls listed separately: the
/// inside of a thick wall (a building's walls with the rooms as holes) or of an obstacle
/// that a floor plan shows filled. It reflects nothing itself; it only says that the space
/// inside `outline` and outside every hole is unobservable material, never free.
struct SolidRegion {
  std::vector<Vec2> outline;             ///< vertices in order, implicitly closed
  std::vector<std::vector<Vec2>> holes;  ///< rings of open space inside the outline
  bool contains(const Vec2& p) const;
};

/// A doorway or passage the robot is meant to drive through: the segment across the opening,
/// from one jamb (or wall) to the other. It is not geometry (the sonar sees the jambs, not
/// this line); the map is asked whether the robot's footprint can cross it.
struct Doorway {
  std::string name;
  Vec2 a = Vec2::Zero();
  Vec2 b = Vec2::Zero();
  double width() const { return (b - a).norm(); }
};

/// The whole plant. Walls, cylinders and polygons are the reflecting geometry; corners
/// and edges are derived from it (see targets.h), never stored. Solid regions only mark
/// the material between reflecting faces (see SolidRegion).
struct Plant {
  std::string name;
  std::string description;
  std::vector<Wall> walls;
  std::vector<Cylinder> cylinders;
  std::vector<PolygonObstacle> polygons;
  std::vector<SolidRegion> solids;
  std::optional<Pose2> start;
  std::vector<Vec2> waypoints;
  std::vector<Doorway> doorways;  ///< openings the map must leave passable (scored by eval)

  /// Every reflecting straight segment: the walls and the polygon obstacles' sides.
  std::vector<Wall> allSegments() const;
  /// Calls f(a, b, surface) for every segment of allSegments(), without building the list.
  template <typename F>
  void forEachSegment(F&& f) const {
    for (const auto& w : walls) f(w.a, w.b, w.surface);
    for (const auto& polygon : polygons) {
      const size_t n = polygon.vertices.size();
      for (size_t i = 0; i < n; ++i) f(polygon.vertices[i], polygon.vertices[(i + 1) % n], polygon.surface);
    }
  }
  /// Axis-aligned bounding box of all geometry (min corner, max corner).
  std::pair<Vec2, Vec2> bounds() const;
};

/// Distance from point p to the segment [a, b].
double distanceToSegment(const Vec2& p, const Vec2& a, const Vec2& b);

/// True when p lies inside the (implicitly closed) polygon, by the even-odd rule.
bool pointInPolygon(const Vec2& p, const std::vector<Vec2>& vertices);

/// Smallest distance from p to any reflecting surface (walls, polygon sides, cylinders).
double distanceToNearestSurface(const Plant& plant, const Vec2& p);

/// True when p is inside solid material (a cylinder, a polygon or a solid region).
bool insideObstacle(const Plant& plant, const Vec2& p);

}  // namespace sonar_nn
