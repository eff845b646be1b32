// The ROS map_server map format: a YAML file beside a PGM or PNG image.
#pragma once

#include <cstdint>
#include <string>

#include "sonar_nn_mapping/common/map_image.h"
#include "sonar_nn_mapping/world/floorplan_import.h"
#include "sonar_nn_mapping/world/ground_truth.h"

namespace sonar_nn {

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

/// Loads a map_server YAML and imports it as a plant named after the file (importFloorplan).
Plant importFloorplanFile(const std::string& yaml_path, const Surface& surface,
                          const FloorplanImportOptions& options = {});

}  // namespace sonar_nn
