// A simulated run written as the ROS 1 bag a real robot's driver would have recorded.
#pragma once

#include <string>

#include "sonar_nn_mapping/sensor/sonar_identity.h"
#include "sonar_nn_mapping/sim/simulator.h"

namespace sonar_nn {

struct BagWriteOptions {
  SonarDriver driver = SonarDriver::kRange;
  /// Clouds (rflex, RosAria) are published at this rate, as the drivers do (rflex's loop and
  /// ARIA's 100 ms robot cycle are both 10 Hz), each holding every sonar's latest reading.
  double cloud_rate_hz = 10.0;
};

/// Writes the run's odometry and sonar in the driver's convention (time: the rawlog's, so the
/// two recordings of a run agree). Atomic.
///  - range:   /sonar sensor_msgs/Range per sonar and firing, frame sonar_<id> (+Inf no echo);
///             /tf odom -> base_link and /odom at every firing; /tf_static base_link -> sonar_<id>.
///  - rflex:   /sonar_cloud_body PointCloud in frame body, a point per sonar with an echo;
///             /odom (odom -> base) and /tf odom -> base, base -> body with each cloud.
///  - rosaria: /RosAria/sonar PointCloud in frame "sonar" (no transform, points in the base
///             frame), a point per sonar, no echo 5 m (the maximum) out; /RosAria/pose and
///             /tf odom -> base_link with each cloud.
/// A cloud is published at the first firing at or after each tick of the cloud rate, with
/// that firing's odometry.
void writeRunBag(const std::string& path, const SimulatedRun& run, const RobotConfig& robot, const BagWriteOptions& options);

}  // namespace sonar_nn
