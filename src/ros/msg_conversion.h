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

namespace sonar_nn::ros_bridge {

/// The sonar index (into RobotConfig::sonars) a frame id names: a trailing number
/// ("sonar_7", "base_sonar7") taken as the sensor id. -1 when none matches, including a
/// number too long to be any sensor id.
int sonarIndexFromFrameId(const std::string& frame_id, const RobotConfig& robot);

/// Whether a Range message is worth a pose lookup: its sonar is known and its range is not
/// invalid under REP 117 (the map counts it without one otherwise).
bool rangeNeedsPose(const sensor_msgs::Range& msg, int sonar_index, const RobotConfig& robot);

/// Offers a Range message to the map, interpreted exactly as the MRPT plugin and the
/// command line interpret a rawlog's reading (SonarGridMap::offerReading).
void offerRange(const sensor_msgs::Range& msg, int sonar_index, const std::optional<Pose2>& robot_pose, SonarGridMap& map);

/// A Range message for one reading of a rawlog observation (no echo as +Inf, REP 117),
/// in frame "sonar_<sensor id>".
sensor_msgs::Range rangeMessage(const mrpt::obs::CObservationRange& obs, const mrpt::obs::CObservationRange::TMeasurement& m,
                                const ros::Time& stamp);

/// The TF transform odom_frame -> base_frame of an odometry pose.
geometry_msgs::TransformStamped odomTransform(const mrpt::poses::CPose2D& pose, const ros::Time& stamp,
                                              const std::string& odom_frame, const std::string& base_frame);

/// The sonar whose mount (in the robot frame) is nearest to a pose found in TF: position
/// within `max_offset_m` and heading within 10 degrees; -1 when none is.
int sonarIndexFromMountPose(double x, double y, double yaw, const RobotConfig& robot, double max_offset_m = 0.1);

/// The rflex driver's sonar ring: point i of the ring sits at ring_radius + range along
/// start_angle + i * increment (the B21 tables: 24 sonars, 15 degrees).
struct RflexRing {
  int count = 24;
  double ring_radius_m = 0.26;
  double start_angle_rad = 0.0;
  double increment_rad = 15.0 * M_PI / 180.0;
};

struct RingReading {
  int index = 0;  ///< sonar index on the ring
  double range_m = 0.0;
  bool echo = true;
};

/// One reading per sonar of the ring: each cloud point's index is recovered from its bearing
/// (points more than a quarter increment off any sonar's bearing are ignored and counted in
/// `rejected`); sonars absent from the cloud are no-echo readings at `max_range_m`.
std::vector<RingReading> fromRflexCloud(const sensor_msgs::PointCloud& cloud, const RflexRing& ring, double max_range_m,
                                        size_t* rejected = nullptr);

/// nav_msgs/OccupancyGrid of a grid: 0..100 = P(occupied) x 100, -1 for cells never updated.
void toOccupancyGrid(const mrpt::maps::COccupancyGridMap2D& grid, const std::string& frame_id,
                     nav_msgs::OccupancyGrid& out);

/// The network's local map as an OccupancyGrid in the robot's frame (for rviz).
void localMapToOccupancyGrid(const LocalMap& map, const std::string& frame_id, nav_msgs::OccupancyGrid& out);

}  // namespace sonar_nn::ros_bridge
