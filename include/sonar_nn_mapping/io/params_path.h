// Finding the package's shipped parameter files (params/) from any working directory.
#pragma once

#include <string>

namespace sonar_nn {

/// Path of a file shipped in params/: $SONAR_NN_PARAMS_DIR if set, else the install space's
/// share/sonar_nn_mapping/params beside the running executable, else the source tree's
/// params/. Returns the first that exists (or the source tree path).
std::string shippedParamsFile(const std::string& name);

}  // namespace sonar_nn
