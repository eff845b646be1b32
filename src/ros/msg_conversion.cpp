#include "msg_conversion.h"

#include <cctype>
#include <cmath>
#include <limits>

namespace sonar_nn::ros_bridge {

int sonarIndexFromFrameId(const std::string& frame_id, const RobotConfig& robot) {
  size_t end = frame_id.size();
  size_t start = end;
  while (start > 0 && std::isdigit(static_cast<unsigned char>(frame_id[start - 1]))) --start;
  // Sensor ids are small: a longer number names none (and must not overflow).
  constexpr size_t kMaxDigits = 6;
  if (start == end || end - start > kMaxDigits) return -1;
  int id = 0;
  for (size_t k = start; k < end; ++k) id = 10 * id + (frame_id[k] - '0');
  for (size_t i = 0; i < robot.sonars.size(); ++i) {
    if (robot.sonars[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

int sonarIndexFromMountPose(double x, double y, double yaw, const RobotConfig& robot, double max_offset_m) {
  int best = -1;
  double best_d = max_offset_m;
  for (size_t i = 0; i < robot.sonars.size(); ++i) {
    const auto& m = robot.sonars[i];
    const double d = std::hypot(m.x_m - x, m.y_m - y);
    const double dyaw = std::abs(std::remainder(m.yaw_rad - yaw, 2 * M_PI));
    if (d <= best_d && dyaw < 10.0 * M_PI / 180.0) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

std::vector<RingReading> fromRflexCloud(const sensor_msgs::PointCloud& cloud, const RflexRing& ring, double max_range_m,
                                        size_t* rejected) {
  std::vector<RingReading> out(ring.count);
  for (int i = 0; i < ring.count; ++i) out[i] = RingReading{i, max_range_m, false};
  size_t bad = 0;
  for (const auto& p : cloud.points) {
    const double bearing = std::atan2(p.y, p.x);
    const double steps = std::remainder(bearing - ring.start_angle_rad, 2 * M_PI) / ring.increment_rad;
    const long k = std::lround(steps);
    if (std::abs(steps - k) > 0.25) {
      ++bad;
      continue;
    }
    const int index = static_cast<int>(((k % ring.count) + ring.count) % ring.count);
    const double range = std::hypot(p.x, p.y) - ring.ring_radius_m;
    if (!std::isfinite(range) || range < 0.0) {
      ++bad;
      continue;
    }
    out[index] = RingReading{index, std::min(range, max_range_m), range < max_range_m};
  }
  if (rejected) *rejected = bad;
  return out;
}

bool rangeNeedsPose(const sensor_msgs::Range& msg, int sonar_index, const RobotConfig& robot) {
  return sonar_index >= 0 && interpretReading(msg.range, robot.range.min_m, robot.range.max_m).kind != ReadingKind::kInvalid;
}

void offerRange(const sensor_msgs::Range& msg, int sonar_index, const std::optional<Pose2>& robot_pose, SonarGridMap& map) {
  map.offerReading(sonar_index, msg.range, robot_pose, msg.header.stamp.toSec());
}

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
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = odom_frame;
  t.child_frame_id = base_frame;
  t.transform.translation.x = pose.x();
  t.transform.translation.y = pose.y();
  t.transform.rotation.z = std::sin(pose.phi() / 2);
  t.transform.rotation.w = std::cos(pose.phi() / 2);
  return t;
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
