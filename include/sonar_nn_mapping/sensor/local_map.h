// The robot-centred local map that inverse sensor models fill (seed paper §3).
#pragma once

#include <vector>

#include "sonar_nn_mapping/world/plant.h"

namespace sonar_nn {

/// A square grid of cells centred on the robot, in the robot frame (x forward, y left).
/// Defaults are the paper's: 24 x 24 cells of 12 cm, the robot on the central 4 x 4.
struct LocalMapGeometry {
  int cells = 24;
  double cell_m = 0.12;
  int footprint_cells = 4;

  int count() const { return cells * cells; }
  int index(int i, int j) const { return j * cells + i; }
  /// Centre of cell (i, j): i along x, j along y.
  Vec2 cellCentre(int i, int j) const {
    const double half = cells / 2.0;
    return Vec2((i + 0.5 - half) * cell_m, (j + 0.5 - half) * cell_m);
  }
  bool isFootprint(int i, int j) const {
    const int lo = (cells - footprint_cells) / 2;
    return i >= lo && i < lo + footprint_cells && j >= lo && j < lo + footprint_cells;
  }
  double halfWidth() const { return cells * cell_m / 2.0; }
};

/// P(occupied) per cell; 0.5 = no information.
struct LocalMap {
  LocalMapGeometry geometry;
  std::vector<double> p_occ;
  explicit LocalMap(const LocalMapGeometry& g = {}) : geometry(g), p_occ(g.count(), 0.5) {}
};

/// One ring of sonar readings at one robot pose: range per sonar index of the robot config
/// (no echo = the maximum range), the robot's pose in the map frame and the time.
struct SonarRing {
  std::vector<double> range_m;
  Pose2 pose;
  double time_s = 0.0;
};

}  // namespace sonar_nn
