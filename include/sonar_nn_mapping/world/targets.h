// Point targets of Leonard & Durrant-Whyte's sonar model, derived from wall junctions.
#pragma once

#include <vector>

#include "sonar_nn_mapping/world/plant.h"

namespace sonar_nn {

/// A point target. At a junction the walls meeting there split the plane into wedges; a
/// wedge narrower than 180 degrees is a concave corner (a retro-reflector, seen from inside
/// the wedge), a wedge wider than 180 degrees is a convex edge (seen from inside that wedge),
/// and a free wall end is an edge visible all round (a 360-degree wedge).
struct PointTarget {
  enum class Kind { kCorner, kEdge };
  Kind kind = Kind::kCorner;
  Vec2 position = Vec2::Zero();
  double wedge_start_rad = 0.0;  ///< direction of the wedge's first bounding wall
  double wedge_width_rad = 0.0;  ///< counter-clockwise opening of the wedge
  Surface surface;               ///< roughest of the surfaces that meet there

  /// True when a point at `from` lies inside this target's wedge, i.e. can see it.
  bool visibleFrom(const Vec2& from) const;
};

/// Options for junction finding.
struct TargetOptions {
  double junction_tolerance_m = 1e-3;  ///< endpoints closer than this meet
  double straight_tolerance_rad = 0.02;  ///< wedges this close to 180 degrees are flat: no target
};

/// Every corner and edge target of the plant's walls and polygon obstacles. T-junctions
/// (a wall ending on another wall's side) count as junctions.
std::vector<PointTarget> derivePointTargets(const Plant& plant, const TargetOptions& options = {});

}  // namespace sonar_nn
