// The ROS messages a simulated robot publishes (the simulator's node) or records (its bags).
#pragma once

#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Range.h>

#include <string>

#include "sonar_nn_mapping/common/geometry.h"
#include "sonar_nn_mapping/sim/simulator.h"

namespace sonar_nn {

/// The transform parent -> child of a planar pose (REP 105: odom -> base_link).
geometry_msgs::TransformStamped planarTransform(const std::string& parent, const std::string& child, const Pose2& pose,
                                                const ros::Time& stamp);

/// nav_msgs/Odometry of a planar pose in `parent`, for the robot frame `child`.
nav_msgs::Odometry planarOdometry(const std::string& parent, const std::string& child, const Pose2& pose, const ros::Time& stamp);

/// A simulated reading as REP 117 Range in frame "sonar_<id>": no echo within range is +Inf.
sensor_msgs::Range simulatedRange(const SonarReading& reading, const RobotConfig& robot, const ros::Time& stamp);

}  // namespace sonar_nn
