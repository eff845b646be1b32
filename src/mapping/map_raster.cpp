#include "sonar_nn_mapping/mapping/map_raster.h"


#include <algorithm>
#include <cmath>


namespace sonar_nn {

Raster<double> occupancyRaster(const mrpt::maps::COccupancyGridMap2D& grid) {
  Raster<double> r;
  r.width = static_cast<int>(grid.getSizeX());
  r.height = static_cast<int>(grid.getSizeY());
  r.resolution_m = grid.getResolution();
  r.origin = Vec2(grid.getXMin(), grid.getYMin());
  r.cells.resize(static_cast<size_t>(r.width) * r.height);
  for (int iy = 0; iy < r.height; ++iy)
    for (int ix = 0; ix < r.width; ++ix) r.at(ix, iy) = 1.0 - grid.getCell(ix, iy);
  return r;
}

Raster<std::uint8_t> occupancyToGrey(const Raster<double>& p_occ) {
  return p_occ.transformed<std::uint8_t>(
      [](double p) { return static_cast<std::uint8_t>(std::lround(255.0 * (1.0 - std::clamp(p, 0.0, 1.0)))); });
}

}  // namespace sonar_nn
