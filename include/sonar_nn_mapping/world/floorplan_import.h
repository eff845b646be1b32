// Importing a floor plan (a ROS map_server map) as a plant of wall segments.
#pragma once

#include <string>

#include "sonar_nn_mapping/common/map_image.h"
#include "sonar_nn_mapping/world/ground_truth.h"
#include "sonar_nn_mapping/world/plant.h"

namespace sonar_nn {

/// How occupied pixels become walls. Noisy scanned maps are cleaned first: occupied blobs
/// smaller than `speckle_m` across are dropped, gaps up to `gap_close_m` are closed; then
/// every blob's outline is traced, simplified to within `simplify_tolerance_m`, and each
/// straight piece is refitted to the outline by least squares.
struct FloorplanImportOptions {
  double speckle_m = 0.2;
  double gap_close_m = 0.15;
  double simplify_tolerance_m = 0.08;
  double min_wall_m = 0.05;  ///< shorter pieces are dropped
};

/// Converts occupied cells of a loaded map into walls of the given surface. The result has
/// no start pose; the caller may set one. Throws InputError when no wall is found.
Plant importFloorplan(const LoadedMap& map, const Surface& surface, const std::string& name,
                      const FloorplanImportOptions& options = {});

/// Puts the plant's start pose (heading 0) at the free cell of `truth` farthest from every
/// surface: the most open point of the interior, for plans that name no start.
void placeStartInOpenSpace(Plant& plant, const TruthGrid& truth);

}  // namespace sonar_nn
