// A ROS map_server map in memory: its YAML fields and its cells after map_server's
// trinary interpretation (reading and writing the files is io/map_server.h).
#pragma once

#include <cstdint>
#include <string>

#include "sonar_nn_mapping/common/raster.h"

namespace sonar_nn {

/// How every map of the package is read: a cell is occupied at P(occ) >= this ...
inline constexpr double kMapOccupiedThreshold = 0.65;
/// ... and free at P(occ) <= this; unknown in between (map.yaml's occupied_thresh and
/// free_thresh, and the thresholds of the scores).
inline constexpr double kMapFreeThreshold = 0.35;

/// The fields of a map_server YAML file.
struct MapServerMeta {
  std::string image;            ///< image file, relative to the YAML file's directory
  double resolution_m = 0.05;   ///< metres per pixel
  Vec2 origin = Vec2::Zero();   ///< world pose of the lower-left pixel's lower-left corner
  double origin_yaw_rad = 0.0;  ///< yaw of the origin; the project only handles 0
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
};

/// Cell values after map_server's trinary interpretation.
enum class MapCell : std::int8_t { kUnknown = -1, kFree = 0, kOccupied = 100 };

struct LoadedMap {
  MapServerMeta meta;
  Raster<MapCell> cells;  ///< row 0 is the bottom row (y up), unlike the image
  Raster<double> occupancy_probability;  ///< p = (255 - value) / 255 (or value / 255 when negated)
};

}  // namespace sonar_nn
