// Reading and writing plants in the project's YAML plant format (documented in README.md).
#pragma once

#include <string>

#include "sonar_nn_mapping/world/plant.h"

namespace sonar_nn {

/// Parses a plant from YAML text. `source_name` (a file name) prefixes every error message,
/// which names the line and the field: "plant.yaml:12: walls[3]: zero-length wall".
/// Throws InputError.
Plant parsePlantYaml(const std::string& yaml_text, const std::string& source_name);

/// Loads a plant file. Throws InputError (missing file, malformed content).
Plant loadPlant(const std::string& path);

/// The plant as YAML text; parsePlantYaml(plantToYaml(p)) gives p back exactly.
std::string plantToYaml(const Plant& plant);

/// Parses "smooth", "rough" or a number in [0, 1]. Throws InputError naming `where`.
Surface parseSurface(const std::string& text, const std::string& where);

/// "smooth", "rough" or the roughness as a number.
std::string surfaceToString(const Surface& surface);

}  // namespace sonar_nn
