#include "sonar_nn_mapping/world/ground_truth.h"

#include <cmath>
#include <deque>
#include <string>

#include "sonar_nn_mapping/common/error.h"

namespace sonar_nn {
namespace {

// Marks every cell a segment passes through: samples at an eighth of a cell, so each
// consecutive pair of marked cells is 8-connected and a 4-connected flood cannot leak.
void markSegment(TruthGrid& grid, const Vec2& a, const Vec2& b) {
  const double len = (b - a).norm();
  const int steps = std::max(1, static_cast<int>(std::ceil(len / (grid.resolution_m / 8.0))));
  for (int k = 0; k <= steps; ++k) {
    const Vec2 p = a + (b - a) * (static_cast<double>(k) / steps);
    const int ix = grid.xToIndex(p.x());
    const int iy = grid.yToIndex(p.y());
    if (grid.contains(ix, iy)) grid.at(ix, iy) = TruthCell::kOcc;
  }
}

void markCylinder(TruthGrid& grid, const Cylinder& c) {
  const double r = grid.resolution_m;
  const int ix0 = grid.xToIndex(c.centre.x() - c.radius_m) - 1;
  const int ix1 = grid.xToIndex(c.centre.x() + c.radius_m) + 1;
  const int iy0 = grid.yToIndex(c.centre.y() - c.radius_m) - 1;
  const int iy1 = grid.yToIndex(c.centre.y() + c.radius_m) + 1;
  for (int iy = iy0; iy <= iy1; ++iy) {
    for (int ix = ix0; ix <= ix1; ++ix) {
      if (!grid.contains(ix, iy)) continue;
      // Nearest and farthest points of the cell square from the centre.
      const Vec2 lo = grid.origin + Vec2(ix * r, iy * r);
      const Vec2 hi = lo + Vec2(r, r);
      const Vec2 nearest = c.centre.cwiseMax(lo).cwiseMin(hi);
      const Vec2 far(std::max(std::abs(c.centre.x() - lo.x()), std::abs(c.centre.x() - hi.x())),
                     std::max(std::abs(c.centre.y() - lo.y()), std::abs(c.centre.y() - hi.y())));
      const double dmin = (nearest - c.centre).norm();
      const double dmax = far.norm();
      if (dmin <= c.radius_m && dmax >= c.radius_m) grid.at(ix, iy) = TruthCell::kOcc;
    }
  }
}

}  // namespace

TruthGrid rasteriseTruth(const Plant& plant, const RasterOptions& options) {
  const auto [lo, hi] = plant.bounds();
  TruthGrid grid;
  grid.resolution_m = options.resolution_m;
  const Vec2 origin = lo - Vec2(options.margin_m, options.margin_m);
  // Snap the origin to the resolution so that rasters of one plant line up.
  grid.origin = Vec2(std::floor(origin.x() / grid.resolution_m) * grid.resolution_m,
                     std::floor(origin.y() / grid.resolution_m) * grid.resolution_m);
  grid.width = static_cast<int>(std::ceil((hi.x() + options.margin_m - grid.origin.x()) / grid.resolution_m));
  grid.height = static_cast<int>(std::ceil((hi.y() + options.margin_m - grid.origin.y()) / grid.resolution_m));
  grid.cells.assign(static_cast<size_t>(grid.width) * grid.height, TruthCell::kFree);

  for (const auto& w : plant.allSegments()) markSegment(grid, w.a, w.b);
  for (const auto& c : plant.cylinders) markCylinder(grid, c);

  // Everything 4-connected to the border without crossing an OCC cell is outside.
  std::deque<std::pair<int, int>> queue;
  auto push = [&](int ix, int iy) {
    if (grid.contains(ix, iy) && grid.at(ix, iy) == TruthCell::kFree) {
      grid.at(ix, iy) = TruthCell::kOut;
      queue.emplace_back(ix, iy);
    }
  };
  for (int ix = 0; ix < grid.width; ++ix) {
    push(ix, 0);
    push(ix, grid.height - 1);
  }
  for (int iy = 0; iy < grid.height; ++iy) {
    push(0, iy);
    push(grid.width - 1, iy);
  }
  while (!queue.empty()) {
    const auto [ix, iy] = queue.front();
    queue.pop_front();
    push(ix + 1, iy);
    push(ix - 1, iy);
    push(ix, iy + 1);
    push(ix, iy - 1);
  }
  // Inside solid obstacles is unobservable.
  for (int iy = 0; iy < grid.height; ++iy) {
    for (int ix = 0; ix < grid.width; ++ix) {
      if (grid.at(ix, iy) == TruthCell::kFree && insideObstacle(plant, grid.cellCentre(ix, iy))) {
        grid.at(ix, iy) = TruthCell::kOut;
      }
    }
  }
  return grid;
}

InteriorReport analyseInterior(const TruthGrid& grid, const Plant& plant) {
  InteriorReport report;
  std::vector<int> label(grid.cells.size(), -1);
  std::vector<size_t> sizes;
  for (int sy = 0; sy < grid.height; ++sy) {
    for (int sx = 0; sx < grid.width; ++sx) {
      if (grid.at(sx, sy) != TruthCell::kFree || label[sy * grid.width + sx] >= 0) continue;
      const int id = static_cast<int>(sizes.size());
      size_t count = 0;
      std::deque<std::pair<int, int>> queue{{sx, sy}};
      label[sy * grid.width + sx] = id;
      while (!queue.empty()) {
        const auto [x, y] = queue.front();
        queue.pop_front();
        ++count;
        const int nx[4] = {x + 1, x - 1, x, x};
        const int ny[4] = {y, y, y + 1, y - 1};
        for (int k = 0; k < 4; ++k) {
          if (!grid.contains(nx[k], ny[k]) || grid.at(nx[k], ny[k]) != TruthCell::kFree) continue;
          int& l = label[ny[k] * grid.width + nx[k]];
          if (l >= 0) continue;
          l = id;
          queue.emplace_back(nx[k], ny[k]);
        }
      }
      sizes.push_back(count);
      report.free_cells += count;
    }
  }
  report.components = sizes.size();
  for (size_t s : sizes) report.largest_component = std::max(report.largest_component, s);
  if (plant.start) {
    const int ix = grid.xToIndex(plant.start->x);
    const int iy = grid.yToIndex(plant.start->y);
    report.start_in_free = grid.contains(ix, iy) && grid.at(ix, iy) == TruthCell::kFree;
  }
  return report;
}

void checkClosedAndConnected(const Plant& plant, const std::string& source,
                             const RasterOptions& options) {
  const TruthGrid grid = rasteriseTruth(plant, options);
  const InteriorReport report = analyseInterior(grid, plant);
  if (report.free_cells == 0) {
    throw InputError(source + ": the plant is not closed: its walls enclose no interior (a gap lets the outside in)");
  }
  if (report.components > 1) {
    throw InputError(source + ": the interior is not connected: " + std::to_string(report.components) +
                     " separate free regions (add openings between rooms)");
  }
  if (!report.start_in_free) {
    throw InputError(source + ": start: the start pose is not in the free interior");
  }
}

}  // namespace sonar_nn
