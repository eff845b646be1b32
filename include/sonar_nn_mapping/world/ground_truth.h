// Exact ground truth of a plant as a raster of OCC / FREE / OUT cells.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "sonar_nn_mapping/world/plant.h"

namespace sonar_nn {

enum class TruthCell : std::uint8_t {
  kOut = 0,   ///< outside the building, or inside a solid obstacle: never observable
  kFree = 1,  ///< interior free space
  kOcc = 2,   ///< a wall or an obstacle boundary touches the cell
};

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

using TruthGrid = Raster<TruthCell>;

struct RasterOptions {
  double resolution_m = 0.05;
  double margin_m = 0.5;  ///< border of OUT cells around the plant's bounding box
};

/// Rasterises the plant: every cell a wall or obstacle outline touches is OCC; cells
/// enclosed by walls (not 4-connected to the raster border) and outside obstacles are FREE;
/// the rest is OUT.
TruthGrid rasteriseTruth(const Plant& plant, const RasterOptions& options = {});

/// Summary of the interior's topology.
struct InteriorReport {
  size_t free_cells = 0;
  size_t components = 0;          ///< 4-connected components of FREE cells
  size_t largest_component = 0;   ///< cells in the largest one
  bool start_in_free = true;      ///< the plant's start pose lies in a FREE cell (true when no start)
};

InteriorReport analyseInterior(const TruthGrid& grid, const Plant& plant);

/// Checks that the plant is closed (has an interior) and connected (one FREE component
/// holding the start pose); throws InputError naming `source` and the problem otherwise.
void checkClosedAndConnected(const Plant& plant, const std::string& source,
                             const RasterOptions& options = {});

}  // namespace sonar_nn
