// Finding the package's shipped parameter files (params/) from any working directory.
#pragma once

#include <string>

namespace sonar_nn {

/// The shipped robot configuration and trained network every tool defaults to.
inline constexpr const char* kShippedRobotFile = "b21.yaml";
inline constexpr const char* kShippedNetworkFile = "b21_mlp.yaml";

/// Path of a file shipped in params/, the first of these that exists:
/// 1. $SONAR_NN_PARAMS_DIR/name, when that variable is set;
/// 2. the source tree's params/ that this build was made from (so that a model retrained
///    into params/ of a checkout is used at once, without reinstalling);
/// 3. the install space's share/sonar_nn_mapping/params beside the running executable.
/// When none exists, the source tree path (whose absence the caller reports).
std::string shippedParamsFile(const std::string& name);

/// `given` when not empty, else shippedParamsFile(name). A bare file name that is not in the
/// working directory but is shipped ("p3dx.yaml") is the shipped file.
std::string givenOrShipped(const std::string& given, const std::string& name);

/// The shipped network trained for a robot: params/<robot name>_mlp.yaml when it exists
/// (p3dx_mlp.yaml for robot "p3dx"), else the B21's.
std::string shippedNetworkFor(const std::string& robot_name);

}  // namespace sonar_nn
