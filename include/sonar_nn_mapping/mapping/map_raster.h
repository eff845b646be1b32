// An occupancy grid as plain rasters: P(occupied), and grey values in map_server's convention.
#pragma once

#include <mrpt/maps/COccupancyGridMap2D.h>

#include <string>

#include "sonar_nn_mapping/common/raster.h"

namespace sonar_nn {

/// P(occupied) of every cell, row 0 at the bottom, origin at the grid's (x_min, y_min).
Raster<double> occupancyRaster(const mrpt::maps::COccupancyGridMap2D& grid);

/// Grey values in map_server's convention, p = (255 - value) / 255: P(occupied) is kept
/// to 8 bits, so `sonar_nn eval` can score probabilities, not only the classes.
Raster<std::uint8_t> occupancyToGrey(const Raster<double>& p_occ);

}  // namespace sonar_nn
