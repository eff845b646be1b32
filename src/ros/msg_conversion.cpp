#include "msg_conversion.h"

#include "sonar_nn_mapping/ros/message_builders.h"

#include <cmath>
#include <limits>

namespace sonar_nn::ros_bridge {

sensor_msgs::Range rangeMessage(const mrpt::obs::CObservationRange& obs, const mrpt::obs::CObservationRange::TMeasurement& m,
                                const ros::Time& stamp) {
  sensor_msgs::Range r;
  r.header.stamp = stamp;
  r.header.frame_id = "sonar_" + std::to_string(m.sensorID);
  r.radiation_type = sensor_msgs::Range::ULTRASOUND;
  r.field_of_view = obs.sensorConeApperture;
  r.min_range = obs.minSensorDistance;
  r.max_range = obs.maxSensorDistance;
  r.range = m.sensedDistance >= obs.maxSensorDistance ? std::numeric_limits<float>::infinity() : m.sensedDistance;
  return r;
}

geometry_msgs::TransformStamped odomTransform(const mrpt::poses::CPose2D& pose, const ros::Time& stamp,
                                              const std::string& odom_frame, const std::string& base_frame) {
  return planarTransform(odom_frame, base_frame, Pose2{pose.x(), pose.y(), pose.phi()}, stamp);
}

void toOccupancyGrid(const mrpt::maps::COccupancyGridMap2D& grid, const std::string& frame_id,
                     nav_msgs::OccupancyGrid& out) {
  out.header.frame_id = frame_id;
  out.info.resolution = grid.getResolution();
  out.info.width = grid.getSizeX();
  out.info.height = grid.getSizeY();
  out.info.origin.position.x = grid.getXMin();
  out.info.origin.position.y = grid.getYMin();
  out.info.origin.position.z = 0.0;
  out.info.origin.orientation.w = 1.0;
  out.data.resize(static_cast<size_t>(out.info.width) * out.info.height);
  const auto& raw = grid.getRawMap();
  for (size_t k = 0; k < out.data.size(); ++k) {
    if (raw[k] == 0) {
      out.data[k] = -1;
      continue;
    }
    const double p_occ = 1.0 - mrpt::maps::COccupancyGridMap2D::l2p(raw[k]);
    out.data[k] = static_cast<int8_t>(std::lround(100.0 * p_occ));
  }
}

void localMapToOccupancyGrid(const LocalMap& map, const std::string& frame_id, nav_msgs::OccupancyGrid& out) {
  const LocalMapGeometry& g = map.geometry;
  out.header.frame_id = frame_id;
  out.info.resolution = static_cast<float>(g.cell_m);
  out.info.width = g.cells;
  out.info.height = g.cells;
  out.info.origin.position.x = -g.halfWidth();
  out.info.origin.position.y = -g.halfWidth();
  out.info.origin.orientation.w = 1.0;
  out.data.resize(g.count());
  for (int k = 0; k < g.count(); ++k) out.data[k] = static_cast<int8_t>(std::lround(100.0 * map.p_occ[k]));
}

}  // namespace sonar_nn::ros_bridge
