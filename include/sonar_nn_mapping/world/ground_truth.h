// Exact ground truth of a plant as a raster of OCC / FREE / OUT cells.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "sonar_nn_mapping/common/raster.h"
#include "sonar_nn_mapping/world/plant.h"

namespace sonar_nn {

enum class TruthCell : std::uint8_t {
  kOut = 0,   ///< outside the building, or inside a solid obstacle: never observable
  kFree = 1,  ///< interior free space
  kOcc = 2,   ///< a wall or an obstacle boundary touches the cell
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
