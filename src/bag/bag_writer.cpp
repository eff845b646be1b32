#include "sonar_nn_mapping/bag/bag_writer.h"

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

geometry_msgs::TransformStamped transform(const std::string& parent, const std::string& child, const Pose2& p,
                                          const ros::Time& stamp) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = p.x;
  t.transform.translation.y = p.y;
  t.transform.rotation.z = std::sin(p.phi / 2);
  t.transform.rotation.w = std::cos(p.phi / 2);
  return t;
}

nav_msgs::Odometry odometry(const std::string& parent, const std::string& child, const Pose2& p, const ros::Time& stamp) {
  const auto t = transform(parent, child, p, stamp);
  nav_msgs::Odometry o;
  o.header = t.header;
  o.child_frame_id = child;
  o.pose.pose.position.x = p.x;
  o.pose.pose.position.y = p.y;
  o.pose.pose.orientation = t.transform.rotation;
  return o;
}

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
        mounts.push_back(transform("base_link", "sonar_" + std::to_string(m.id), Pose2{m.x_m, m.y_m, m.yaw_rad}, stamp));
      }
      writeTf(bag, "/tf_static", mounts);
      first = false;
    }
    writeTf(bag, "/tf", {transform("odom", "base_link", f.odometry, stamp)});
    bag.write("/odom", stamp, odometry("odom", "base_link", f.odometry, stamp));
    for (const auto& r : f.readings) {
      sensor_msgs::Range msg;
      msg.header.stamp = stamp;
      msg.header.frame_id = "sonar_" + std::to_string(r.sensor_id);
      msg.radiation_type = sensor_msgs::Range::ULTRASOUND;
      msg.field_of_view = static_cast<float>(2.0 * robot.beam.main_lobe_half_angle_rad);
      msg.min_range = static_cast<float>(robot.range.min_m);
      msg.max_range = static_cast<float>(robot.range.max_m);
      msg.range = r.range_m >= robot.range.max_m ? std::numeric_limits<float>::infinity() : static_cast<float>(r.range_m);
      bag.write("/sonar", stamp, msg);
    }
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
      writeTf(bag, "/tf", {transform("odom", base, f.odometry, stamp)});
      bag.write("/RosAria/pose", stamp, odometry("odom", base, f.odometry, stamp));
      bag.write("/RosAria/sonar", stamp, cloud);
    } else {
      writeTf(bag, "/tf", {transform("odom", base, f.odometry, stamp), transform(base, "body", Pose2{0, 0, 0}, stamp)});
      bag.write("/odom", stamp, odometry("odom", base, f.odometry, stamp));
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
