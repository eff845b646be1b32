#include "sonar_nn_mapping/ros/bag_writer.h"

#include "sonar_nn_mapping/ros/message_builders.h"

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud.h>
#include <sensor_msgs/Range.h>
#include <tf2_msgs/TFMessage.h>

#include <cmath>
#include <limits>
#include <optional>

#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/io/rawlog.h"

namespace sonar_nn {
namespace {

void writeTf(rosbag::Bag& bag, const std::string& topic, const std::vector<geometry_msgs::TransformStamped>& ts) {
  tf2_msgs::TFMessage m;
  m.transforms = ts;
  bag.write(topic, ts.front().header.stamp, m);
}

void writeRangeBag(rosbag::Bag& bag, const SimulatedRun& run, const RobotConfig& robot) {
  bool first = true;
  for (const auto& f : run.firings) {
    const ros::Time stamp(kSimulationEpoch_s + f.t);
    if (first) {
      std::vector<geometry_msgs::TransformStamped> mounts;
      for (const auto& m : robot.sonars) {
        mounts.push_back(planarTransform("base_link", "sonar_" + std::to_string(m.id), Pose2{m.x_m, m.y_m, m.yaw_rad}, stamp));
      }
      writeTf(bag, "/tf_static", mounts);
      first = false;
    }
    writeTf(bag, "/tf", {planarTransform("odom", "base_link", f.odometry, stamp)});
    bag.write("/odom", stamp, planarOdometry("odom", "base_link", f.odometry, stamp));
    for (const auto& r : f.readings) bag.write("/sonar", stamp, simulatedRange(r, robot, stamp));
  }
}

void writeCloudBag(rosbag::Bag& bag, const SimulatedRun& run, const RobotConfig& robot, const BagWriteOptions& o) {
  const bool rosaria = o.driver == SonarDriver::kRosAria;
  const std::string base = rosaria ? "base_link" : "base";
  std::vector<std::optional<double>> latest(robot.sonars.size());
  const double period = 1.0 / o.cloud_rate_hz;
  double next_tick = run.firings.empty() ? 0.0 : run.firings.front().t;
  for (const auto& f : run.firings) {
    for (const auto& r : f.readings) latest[r.sonar_index] = r.range_m;
    if (f.t + 1e-9 < next_tick) continue;
    while (next_tick <= f.t + 1e-9) next_tick += period;
    const ros::Time stamp(kSimulationEpoch_s + f.t);
    sensor_msgs::PointCloud cloud;
    cloud.header.stamp = stamp;
    cloud.header.frame_id = rosaria ? "sonar" : "body";
    for (size_t i = 0; i < robot.sonars.size(); ++i) {
      if (!latest[i]) continue;  // not fired yet
      const bool echo = *latest[i] < robot.range.max_m;
      if (!echo && !rosaria) continue;  // rflex leaves out a sonar without an echo
      const SonarMount& m = robot.sonars[i];
      const double r = echo ? *latest[i] : robot.range.max_m;
      geometry_msgs::Point32 p;
      p.x = static_cast<float>(m.x_m + r * std::cos(m.yaw_rad));
      p.y = static_cast<float>(m.y_m + r * std::sin(m.yaw_rad));
      cloud.points.push_back(p);
    }
    if (rosaria) {
      writeTf(bag, "/tf", {planarTransform("odom", base, f.odometry, stamp)});
      bag.write("/RosAria/pose", stamp, planarOdometry("odom", base, f.odometry, stamp));
      bag.write("/RosAria/sonar", stamp, cloud);
    } else {
      writeTf(bag, "/tf", {planarTransform("odom", base, f.odometry, stamp), planarTransform(base, "body", Pose2{0, 0, 0}, stamp)});
      bag.write("/odom", stamp, planarOdometry("odom", base, f.odometry, stamp));
      bag.write("/sonar_cloud_body", stamp, cloud);
    }
  }
}

}  // namespace

void writeRunBag(const std::string& path, const SimulatedRun& run, const RobotConfig& robot, const BagWriteOptions& options) {
  if (!(options.cloud_rate_hz > 0.0)) throw InputError("cloud rate must be > 0 Hz");
  replaceFileAtomically(path, [&](const std::string& tmp) {
    rosbag::Bag bag;
    bag.open(tmp, rosbag::bagmode::Write);
    if (options.driver == SonarDriver::kRange) {
      writeRangeBag(bag, run, robot);
    } else {
      writeCloudBag(bag, run, robot, options);
    }
    bag.close();
  });
}

}  // namespace sonar_nn
