#include "sonar_nn_mapping/ros/sonar_messages.h"

#include <tf2/exceptions.h>
#include <tf2/utils.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "sonar_nn_mapping/sensor/reading.h"

namespace sonar_nn {
namespace {

Pose2 poseOf(const geometry_msgs::TransformStamped& t) {
  return Pose2{t.transform.translation.x, t.transform.translation.y, tf2::getYaw(t.transform.rotation)};
}

// TF's answer as a planar pose, every failure as a reason: tf2 throws TransformException for
// what it lacks, and ros::Time's arithmetic throws std::runtime_error for stamps too far apart
// (a transform stamped decades from the others); a transform too large to interpolate in
// floating point gives no usable pose either.
std::optional<Pose2> lookup(const tf2::BufferCore& tf, const std::string& target, const std::string& source,
                            const ros::Time& stamp, std::string& error) {
  try {
    const Pose2 p = poseOf(tf.lookupTransform(target, source, stamp));
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.phi)) return p;
    error = "not finite";
  } catch (const std::exception& e) {  // tf2::TransformException, std::runtime_error
    error = e.what();
  }
  return std::nullopt;
}

}  // namespace

std::string storeTransform(tf2::BufferCore& tf, const geometry_msgs::TransformStamped& t, const std::string& authority,
                           bool is_static, const ros::Time& arrival) {
  if (!is_static && !arrival.isZero() && t.header.stamp.toSec() > arrival.toSec() + kMaxTransformLead_s) {
    return "stamped " + std::to_string(t.header.stamp.toSec() - arrival.toSec()) + " s ahead of its arrival";
  }
  try {
    return tf.setTransform(t, authority, is_static) ? std::string() : std::string("tf2 refused it");
  } catch (const std::exception& e) {
    return e.what();
  }
}

SonarMessageConverter::SonarMessageConverter(const RobotConfig& robot, const SonarFrames& frames)
    : robot_(robot), frames_(frames) {}

std::string SonarMessageConverter::baseFrameFor(const std::string& cloud_frame) const {
  // rflex's clouds are in the frame the sonar ring turns with (the B21's body), which is the
  // frame of the robot config's mounts whatever the base frame is called.
  if (frames_.driver == SonarDriver::kRflex && !cloud_frame.empty()) return cloud_frame;
  return frames_.base_frame.empty() ? "base_link" : frames_.base_frame;
}

std::optional<Pose2> SonarMessageConverter::lookupPose(const tf2::BufferCore& tf, const std::string& frame,
                                                       const ros::Time& stamp, std::string& error) const {
  std::string why;
  const std::optional<Pose2> pose = lookup(tf, frames_.odom_frame, frame, stamp, why);
  if (!pose) error = "no " + frames_.odom_frame + " -> " + frame + " transform at " + std::to_string(stamp.toSec()) + " (" + why + ")";
  return pose;
}

bool SonarMessageConverter::posesReady(const tf2::BufferCore& tf, const std::string& frame_id, const ros::Time& stamp) const {
  const std::string base = frames_.driver == SonarDriver::kRange ? baseFrameFor("") : baseFrameFor(frame_id);
  try {
    return tf.canTransform(frames_.odom_frame, base, stamp);
  } catch (const std::exception&) {  // stamps too far apart for ros::Time: the lookup will say why
    return true;
  }
}

int SonarMessageConverter::sonarIndex(const std::string& frame_id, const tf2::BufferCore& tf) {
  const auto it = frame_index_.find(frame_id);
  if (it != frame_index_.end()) return it->second;
  int index = -1;
  std::string why;
  if (const std::optional<Pose2> mount = lookup(tf, baseFrameFor(""), frame_id, ros::Time(0), why)) {
    index = sonarIndexFromMountPose(mount->x, mount->y, mount->phi, robot_);
  }
  if (index < 0) index = sonarIndexFromFrameId(frame_id, robot_);
  if (index >= 0) frame_index_[frame_id] = index;
  return index;
}

namespace {

// A stamp's nanoseconds are below a second on the wire; more is a malformed header.
void checkStamp(const ros::Time& stamp) {
  if (stamp.nsec >= 1000000000u) {
    throw MalformedMessageError("header stamp has nsec " + std::to_string(stamp.nsec) + ", not below 1000000000");
  }
}

}  // namespace

ConvertedSonar SonarMessageConverter::range(const sensor_msgs::Range& msg, const tf2::BufferCore& tf) {
  checkStamp(msg.header.stamp);
  ConvertedSonar out;
  out.stamp = msg.header.stamp;
  const int index = sonarIndex(msg.header.frame_id, tf);
  out.readings.push_back(MessageReading{index, msg.range});
  const bool usable =
      index >= 0 && interpretReading(msg.range, robot_.range.min_m, robot_.range.max_m).kind != ReadingKind::kInvalid;
  if (usable) out.pose = lookupPose(tf, baseFrameFor(""), msg.header.stamp, out.pose_error);
  return out;
}

std::vector<ConvertedSonar> SonarMessageConverter::cloud(const std::string& topic, const sensor_msgs::PointCloud& msg,
                                                         const tf2::BufferCore& tf) {
  checkStamp(msg.header.stamp);
  if (msg.points.size() > robot_.sonars.size()) {
    throw MalformedMessageError(std::to_string(msg.points.size()) + " points, more than the " +
                                std::to_string(robot_.sonars.size()) + " sonars of robot '" + robot_.name + "'");
  }
  std::vector<Vec2> points;
  points.reserve(msg.points.size());
  for (size_t k = 0; k < msg.points.size(); ++k) {
    const auto& p = msg.points[k];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      throw MalformedMessageError("point " + std::to_string(k) + " is not finite");
    }
    points.emplace_back(p.x, p.y);
  }
  std::string frame_error;
  const std::string base = baseFrameFor(msg.header.frame_id);
  if (!msg.header.frame_id.empty() && msg.header.frame_id != base) {
    // Points into the base frame; RosAria's "sonar" frame usually has no transform, and its
    // points are already in the robot's base frame.
    std::string why;
    if (const std::optional<Pose2> t = lookup(tf, base, msg.header.frame_id, msg.header.stamp, why)) {
      const double c = std::cos(t->phi), s = std::sin(t->phi);
      for (Vec2& p : points) p = Vec2(t->x + c * p.x() - s * p.y(), t->y + s * p.x() + c * p.y());
    } else {
      if (frames_.driver != SonarDriver::kRosAria) {
        frame_error = "no " + base + " -> " + msg.header.frame_id + " transform for the cloud (" + why + ")";
      } else if (std::find(taken_as_base_.begin(), taken_as_base_.end(), msg.header.frame_id) == taken_as_base_.end()) {
        taken_as_base_.push_back(msg.header.frame_id);
      }
    }
  }
  const CloudAssignment a = assignCloudPoints(points, robot_);
  unfit_ += a.unfit;
  duplicates_ += a.duplicates;
  auto tracker = trackers_.try_emplace(topic, robot_).first;
  const std::vector<std::optional<double>> ages = tracker->second.newReadings(a.readings, msg.header.stamp.toSec());
  // One message per firing instant, oldest first, each with the pose of its instant.
  std::map<double, ConvertedSonar, std::greater<double>> by_age;
  for (size_t k = 0; k < a.readings.size(); ++k) {
    if (!ages[k]) continue;
    ConvertedSonar& c = by_age[*ages[k]];
    c.readings.push_back(MessageReading{a.readings[k].index, a.readings[k].range_m});
  }
  std::vector<ConvertedSonar> out;
  for (auto& [age, c] : by_age) {
    // No earlier than time zero: a cloud stamped in the first fraction of a second (a clock
    // just started) cannot hold readings from before it.
    // (in whole nanoseconds: a stamp near ros::Time's end must not round past it).
    const uint64_t stamp_ns = msg.header.stamp.toNSec(), age_ns = static_cast<uint64_t>(std::llround(age * 1e9));
    c.stamp = ros::Time().fromNSec(stamp_ns > age_ns ? stamp_ns - age_ns : 0);
    if (frame_error.empty()) {
      c.pose = lookupPose(tf, base, c.stamp, c.pose_error);
    } else {
      c.pose_error = frame_error;
    }
    out.push_back(std::move(c));
  }
  return out;
}

size_t SonarMessageConverter::repeatedReadings() const {
  size_t n = 0;
  for (const auto& [topic, f] : trackers_) n += f.repeats();
  return n;
}

}  // namespace sonar_nn
