// Conversions between ROS messages and the core's types (no node state here).
#pragma once

#include <geometry_msgs/TransformStamped.h>
#include <mrpt/maps/COccupancyGridMap2D.h>
#include <mrpt/obs/CObservationRange.h>
#include <mrpt/poses/CPose2D.h>
#include <nav_msgs/OccupancyGrid.h>
#include <sensor_msgs/PointCloud.h>
#include <sensor_msgs/Range.h>

#include <optional>
#include <string>
#include <vector>

#include "sonar_nn_mapping/sensor/local_map.h"
#include "sonar_nn_mapping/mapping/sonar_grid_map.h"
#include "sonar_nn_mapping/sensor/robot_config.h"
#include "sonar_nn_mapping/sensor/sonar_identity.h"

namespace sonar_nn::ros_bridge {

/// A Range message for one reading of a rawlog observation (no echo as +Inf, REP 117),
/// in frame "sonar_<sensor id>".
sensor_msgs::Range rangeMessage(const mrpt::obs::CObservationRange& obs, const mrpt::obs::CObservationRange::TMeasurement& m,
                                const ros::Time& stamp);

/// The TF transform odom_frame -> base_frame of an odometry pose.
geometry_msgs::TransformStamped odomTransform(const mrpt::poses::CPose2D& pose, const ros::Time& stamp,
                                              const std::string& odom_frame, const std::string& base_frame);

/// nav_msgs/OccupancyGrid of a grid: 0..100 = P(occupied) x 100, -1 for cells never updated.
void toOccupancyGrid(const mrpt::maps::COccupancyGridMap2D& grid, const std::string& frame_id,
                     nav_msgs::OccupancyGrid& out);

/// The network's local map as an OccupancyGrid in the robot's frame (for rviz).
void localMapToOccupancyGrid(const LocalMap& map, const std::string& frame_id, nav_msgs::OccupancyGrid& out);

}  // namespace sonar_nn::ros_bridge
