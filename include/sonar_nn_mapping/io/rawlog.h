// MRPT rawlog and simplemap files of simulated runs, and a reader for rawlogs.
#pragma once

#include <mrpt/obs/CObservation.h>

#include <functional>

#include "sonar_nn_mapping/common/error.h"
#include <string>
#include <vector>

#include "sonar_nn_mapping/sim/simulator.h"

namespace sonar_nn {

/// Timestamps of simulated runs count from this instant (seconds since 1970), so runs are
/// reproducible byte for byte.
constexpr double kSimulationEpoch_s = 1.7e9;

/// Sensor labels used in the files.
inline constexpr const char* kOdometryLabel = "odometry";
inline constexpr const char* kSonarLabel = "sonar";

/// Writes an observation-only rawlog: per firing, a CObservationOdometry (the odometry
/// pose) followed by a CObservationRange holding the bank's sonars, each with its id,
/// sensor pose on the robot and range (no echo = the maximum range). Atomic.
void writeRunRawlog(const std::string& path, const SimulatedRun& run, const RobotConfig& robot);

/// Writes a .simplemap: per firing, the true pose and a sensory frame with one
/// CObservationRange per sonar (MRPT's own grid insertion uses only the first entry's
/// sensor pose, so a frame per firing holds one observation per sonar). Atomic.
void writeRunSimplemap(const std::string& path, const SimulatedRun& run, const RobotConfig& robot);

/// Writes `t x y phi` per firing (true poses). Atomic.
void writeTruthPath(const std::string& path, const SimulatedRun& run);

/// Reads any rawlog (observation-only, or action / sensory-frame) into its observations,
/// in file order. In the action / sensory-frame format each CActionRobotMovement2D is
/// accumulated into a CObservationOdometry placed before the frame's observations. A
/// truncated or corrupt file throws InputError naming the file and the record index.
std::vector<mrpt::obs::CObservation::Ptr> readRawlog(const std::string& path);

/// A rawlog damaged from record `record` on (see DamagedInputError).
class DamagedRawlogError : public DamagedInputError {
 public:
  using DamagedInputError::DamagedInputError;
};

/// Streams a rawlog: `visit` gets each observation in file order (the action / sensory-frame
/// format converted as in readRawlog) without keeping them, so memory does not grow with the
/// log. Every failure is an exception: InputError for a missing or unreadable file,
/// DamagedRawlogError (after visiting what came before) for a truncated or corrupt one, so
/// that a caller keeps the partial result only by choosing to catch the latter.
void forEachRawlogObservation(const std::string& path, const std::function<void(const mrpt::obs::CObservation::Ptr&)>& visit);

}  // namespace sonar_nn
