// A square-cell raster over the plane: ground truth, map images and occupancy all use it.
#pragma once

#include <cmath>
#include <vector>

#include "sonar_nn_mapping/common/geometry.h"

namespace sonar_nn {

/// A square-cell raster. Cell (ix, iy) covers [origin_x + ix r, origin_x + (ix+1) r) x
/// [origin_y + iy r, ...); iy grows with y (up), as in map_server's origin convention.
template <typename T>
struct Raster {
  int width = 0;
  int height = 0;
  double resolution_m = 0.05;
  Vec2 origin = Vec2::Zero();  ///< world position of cell (0, 0)'s lower-left corner
  std::vector<T> cells;

  bool contains(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < width && iy < height; }
  T& at(int ix, int iy) { return cells[static_cast<size_t>(iy) * width + ix]; }
  const T& at(int ix, int iy) const { return cells[static_cast<size_t>(iy) * width + ix]; }
  Vec2 cellCentre(int ix, int iy) const {
    return origin + Vec2((ix + 0.5) * resolution_m, (iy + 0.5) * resolution_m);
  }
  int xToIndex(double x) const { return static_cast<int>(std::floor((x - origin.x()) / resolution_m)); }
  /// A raster of the same geometry whose cells are f(cell).
  template <typename U, typename F>
  Raster<U> transformed(F f) const {
    Raster<U> out;
    out.width = width;
    out.height = height;
    out.resolution_m = resolution_m;
    out.origin = origin;
    out.cells.reserve(cells.size());
    for (const T& c : cells) out.cells.push_back(f(c));
    return out;
  }
  int yToIndex(double y) const { return static_cast<int>(std::floor((y - origin.y()) / resolution_m)); }
};

}  // namespace sonar_nn
