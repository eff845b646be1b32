// The command line's side of ROS bags: the options every bag-reading command takes, and the
// bag stream (a clear error when this sonar_nn was built without ROS).
#pragma once

#include <CLI/CLI.hpp>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationRange.h>

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sonar_nn_mapping/sensor/robot_config.h"

namespace sonar_nn {
struct SimulatedRun;
}

namespace sonar_nn::cli {

struct BagInput {
  std::vector<std::string> files;
  std::string driver;  ///< empty: found from the bag's topics
  std::vector<std::string> sonar_topics;
  std::string odom_topic;
  std::string odom_frame = "odom";
  std::string base_frame;
};

/// --bag FILE..., --driver, --sonar-topic, --odom-topic, --odom-frame, --base-frame.
CLI::Option* addBagOptions(CLI::App& cmd, BagInput& in);

/// One sonar message: its pose (null: none at its stamp) and readings, and how many of its
/// readings named no sonar of the robot config.
using BagVisit = std::function<void(const mrpt::obs::CObservationOdometry::Ptr& odometry,
                                    const mrpt::obs::CObservationRange::Ptr& range, size_t unknown_sensor_readings)>;

/// One pass over the bags; `describe` prints which topics, driver and frames are used. Returns
/// the recording's part of summary.json. InputError for a bag that cannot be used,
/// DamagedInputError for one that is damaged part way (after visiting what came before).
nlohmann::json streamBag(const BagInput& in, const RobotConfig& robot, const BagVisit& visit, bool describe);

/// simulate --bag: writes the run as the driver would have recorded it.
void writeSimulatedBag(const std::string& path, const std::string& driver, double cloud_rate_hz, const SimulatedRun& run,
                       const RobotConfig& robot);

}  // namespace sonar_nn::cli
