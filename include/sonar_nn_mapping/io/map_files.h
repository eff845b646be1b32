// Writing occupancy grids for people and tools: PNG, map_server YAML + PGM, MRPT .gridmap.gz.
#pragma once

#include <mrpt/maps/COccupancyGridMap2D.h>

#include <string>

namespace sonar_nn {

/// Writes `dir/map.png`, `dir/map.yaml` + `dir/map.pgm` (occupied_thresh 0.65,
/// free_thresh 0.35) and `dir/map.gridmap.gz` (the grid serialized as a plain MRPT
/// COccupancyGridMap2D). Each file is written atomically.
void writeMapFiles(const std::string& dir, const mrpt::maps::COccupancyGridMap2D& grid);

}  // namespace sonar_nn
