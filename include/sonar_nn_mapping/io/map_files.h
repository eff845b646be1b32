// Writing occupancy grids for people and tools: PNG, map_server YAML + PGM, MRPT .gridmap.gz.
#pragma once

#include <mrpt/maps/COccupancyGridMap2D.h>

#include <memory>
#include <string>

#include "sonar_nn_mapping/mapping/sonar_grid_map.h"

namespace sonar_nn {

/// The learned-model grid of an MRPT .ini map list (section [map], mlpSonarGrid_count=1),
/// configured from it. InputError naming the file when it cannot be read, MRPT refuses it,
/// or it defines no mlpSonarGrid.
std::shared_ptr<SonarGridMap> loadSonarMapDefinition(const std::string& path);

/// Writes `dir/map.png`, `dir/map.yaml` + `dir/map.pgm` (occupied_thresh 0.65,
/// free_thresh 0.35) and `dir/map.gridmap.gz` (the grid serialized as a plain MRPT
/// COccupancyGridMap2D). Each file is written atomically.
void writeMapFiles(const std::string& dir, const mrpt::maps::COccupancyGridMap2D& grid);

}  // namespace sonar_nn
