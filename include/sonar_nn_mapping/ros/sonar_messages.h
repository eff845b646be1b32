// ROS sonar messages (sensor_msgs/Range, sensor_msgs/PointCloud) turned into readings of the
// robot config's sonars with the robot pose at their stamp: one conversion for recorded bags
// and for the live node, whatever TF buffer holds the transforms.
#pragma once

#include <sensor_msgs/PointCloud.h>
#include <sensor_msgs/Range.h>
#include <tf2/buffer_core.h>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sonar_nn_mapping/common/geometry.h"
#include "sonar_nn_mapping/sensor/robot_config.h"
#include "sonar_nn_mapping/sensor/sonar_identity.h"

namespace sonar_nn {

/// Frames and driver convention of a recording or a live robot.
struct SonarFrames {
  SonarDriver driver = SonarDriver::kRange;
  std::string odom_frame = "odom";
  /// The frame the robot config's mounts are given in, whose pose in odom is the robot pose
  /// (empty: "base_link"). rflex clouds use their own frame instead: the B21's ring turns with
  /// the upper body (frame "body"), and so do its mounts.
  std::string base_frame;
};

/// One reading of a message: the sonar's index (-1: the message names no sonar of the
/// config) and its range as the message gives it (REP 117 values kept: +Inf no echo, NaN).
struct MessageReading {
  int index = -1;
  double range_m = 0.0;
};

/// A sonar message converted: its readings and the robot pose at its stamp (empty when TF
/// has none: the readings are then counted as having no pose).
struct ConvertedSonar {
  ros::Time stamp;  ///< when the readings were taken
  std::optional<Pose2> pose;
  std::string pose_error;  ///< why there is no pose
  std::vector<MessageReading> readings;
};

/// A transform stamped further ahead of the time it arrived (ROS time live, the recording
/// time in a bag) is corrupt, and is refused: tf2 would keep it as its frame's latest and
/// prune every real transform older than its cache time before it, then refuse the real ones
/// as old data, so that one bad stamp would stop the mapping for good. Clocks of one robot
/// agree far better than this.
constexpr double kMaxTransformLead_s = 60.0;

/// Puts a transform into `tf` as the node and the bag reader take them: refused when stamped
/// more than kMaxTransformLead_s after `arrival` (ROS time live, the recording time in a bag;
/// zero: not checked; static transforms are never checked), or when tf2 refuses it (NaN, empty
/// frames, older than its cache) or throws (a stamp near the end of ros::Time). Returns the
/// reason it was refused, or an empty string when stored.
std::string storeTransform(tf2::BufferCore& tf, const geometry_msgs::TransformStamped& t, const std::string& authority,
                           bool is_static, const ros::Time& arrival);

/// A malformed message: the text names what is wrong (the caller adds the topic and index).
class MalformedMessageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SonarMessageConverter {
 public:
  SonarMessageConverter(const RobotConfig& robot, const SonarFrames& frames);

  /// Whether the transforms a message at `stamp` needs are in the buffer yet (a recording's
  /// TF may come a little after the sonar message it belongs to).
  bool posesReady(const tf2::BufferCore& tf, const std::string& frame_id, const ros::Time& stamp) const;

  /// A Range message: its sonar from TF's mount pose of its frame if TF has it, else from the
  /// frame id's number; TF is asked for the pose only for a usable reading.
  ConvertedSonar range(const sensor_msgs::Range& msg, const tf2::BufferCore& tf);

  /// A sonar cloud from `topic`: points assigned to sonars by mount and axis, repeats of a
  /// sonar's previous reading dropped, and the new readings grouped by the instant their bank
  /// fired (see CloudFiringTracker), oldest first. Throws MalformedMessageError for a
  /// non-finite point or more points than the robot has sonars.
  std::vector<ConvertedSonar> cloud(const std::string& topic, const sensor_msgs::PointCloud& msg, const tf2::BufferCore& tf);

  const SonarFrames& frames() const { return frames_; }
  std::string baseFrameFor(const std::string& cloud_frame) const;

  // Counters for the summary and the node's warnings.
  size_t unfitPoints() const { return unfit_; }
  size_t duplicatePoints() const { return duplicates_; }
  size_t repeatedReadings() const;
  /// RosAria's cloud frame without a transform, taken as the base frame (once per frame).
  const std::vector<std::string>& framesTakenAsBase() const { return taken_as_base_; }

 private:
  std::optional<Pose2> lookupPose(const tf2::BufferCore& tf, const std::string& frame, const ros::Time& stamp,
                                  std::string& error) const;
  int sonarIndex(const std::string& frame_id, const tf2::BufferCore& tf);

  RobotConfig robot_;
  SonarFrames frames_;
  std::map<std::string, int> frame_index_;
  std::map<std::string, CloudFiringTracker> trackers_;
  std::vector<std::string> taken_as_base_;
  size_t unfit_ = 0, duplicates_ = 0;
};

}  // namespace sonar_nn
