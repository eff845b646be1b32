#include "sonar_nn_mapping/ros/message_builders.h"

#include <cmath>
#include <limits>

namespace sonar_nn {

geometry_msgs::TransformStamped planarTransform(const std::string& parent, const std::string& child, const Pose2& pose,
                                                const ros::Time& stamp) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = pose.x;
  t.transform.translation.y = pose.y;
  t.transform.rotation.z = std::sin(pose.phi / 2);
  t.transform.rotation.w = std::cos(pose.phi / 2);
  return t;
}

nav_msgs::Odometry planarOdometry(const std::string& parent, const std::string& child, const Pose2& pose, const ros::Time& stamp) {
  const geometry_msgs::TransformStamped t = planarTransform(parent, child, pose, stamp);
  nav_msgs::Odometry o;
  o.header = t.header;
  o.child_frame_id = child;
  o.pose.pose.position.x = pose.x;
  o.pose.pose.position.y = pose.y;
  o.pose.pose.orientation = t.transform.rotation;
  return o;
}

sensor_msgs::Range simulatedRange(const SonarReading& r, const RobotConfig& robot, const ros::Time& stamp) {
  sensor_msgs::Range msg;
  msg.header.stamp = stamp;
  msg.header.frame_id = "sonar_" + std::to_string(r.sensor_id);
  msg.radiation_type = sensor_msgs::Range::ULTRASOUND;
  msg.field_of_view = static_cast<float>(2.0 * robot.beam.main_lobe_half_angle_rad);
  msg.min_range = static_cast<float>(robot.range.min_m);
  msg.max_range = static_cast<float>(robot.range.max_m);
  msg.range = r.range_m >= robot.range.max_m ? std::numeric_limits<float>::infinity() : static_cast<float>(r.range_m);
  return msg;
}

}  // namespace sonar_nn
