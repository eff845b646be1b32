// The ROS map_server map format: a YAML file beside a PGM or PNG image.
#pragma once

#include <cstdint>
#include <string>

#include "sonar_nn_mapping/world/ground_truth.h"

namespace sonar_nn {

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

/// Reads a map_server YAML and its image. Errors (missing or non-numeric field, missing or
/// unreadable image, thresholds out of order) throw InputError naming the file and field.
LoadedMap loadMapServer(const std::string& yaml_path);

/// Writes `yaml_path` and a PGM beside it (same stem, .pgm) from grey values with row 0 at
/// the bottom. Both files are written atomically. `meta.image` is set to the PGM's name.
void writeMapServer(const std::string& yaml_path, const Raster<std::uint8_t>& grey, MapServerMeta meta);

/// Grey values of a truth raster in map_saver's convention: OCC 0, FREE 254, OUT 205.
Raster<std::uint8_t> truthToGrey(const TruthGrid& truth);

/// Reads back a truth raster written by writeMapServer(truthToGrey(...)).
TruthGrid loadTruth(const std::string& yaml_path);

}  // namespace sonar_nn
