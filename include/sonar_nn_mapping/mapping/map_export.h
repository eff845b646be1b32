// Writing occupancy grids for people and tools: PNG, map_server YAML + PGM, MRPT .gridmap.gz.
#pragma once

#include <mrpt/maps/COccupancyGridMap2D.h>

#include <string>

#include "sonar_nn_mapping/world/ground_truth.h"

namespace sonar_nn {

/// P(occupied) of every cell, row 0 at the bottom, origin at the grid's (x_min, y_min).
Raster<double> occupancyRaster(const mrpt::maps::COccupancyGridMap2D& grid);

/// Grey values in map_server's convention, p = (255 - value) / 255: P(occupied) is kept
/// to 8 bits, so `sonar_nn eval` can score probabilities, not only the classes.
Raster<std::uint8_t> occupancyToGrey(const Raster<double>& p_occ);

/// Writes `dir/map.png`, `dir/map.yaml` + `dir/map.pgm` (occupied_thresh 0.65,
/// free_thresh 0.35) and `dir/map.gridmap.gz` (the grid serialized as a plain MRPT
/// COccupancyGridMap2D). Each file is written atomically.
void writeMapFiles(const std::string& dir, const mrpt::maps::COccupancyGridMap2D& grid);

}  // namespace sonar_nn
