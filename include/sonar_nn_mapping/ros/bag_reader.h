// Reading ROS 1 bags recorded on sonar robots, offline and as fast as the machine allows (no
// roscore, no `rosbag play`): sonar messages become the same observations a rawlog holds.
#pragma once

#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationRange.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sonar_nn_mapping/ros/sonar_messages.h"

namespace sonar_nn {

struct BagReadOptions {
  std::vector<std::string> files;          ///< read in turn, as one recording
  std::optional<SonarDriver> driver;       ///< empty: from the bag's sonar topics
  std::vector<std::string> sonar_topics;   ///< empty: every Range (range) or PointCloud (rflex, rosaria) topic
  std::string odom_topic;                  ///< nav_msgs/Odometry for the poses; empty: TF (or the bag's only odometry topic when it has no TF)
  std::string odom_frame = "odom";
  std::string base_frame;                  ///< empty: the driver's (see SonarFrames)
  /// How long (bag time) a sonar message waits for the TF that gives its pose.
  double tf_wait_s = 0.5;
};

/// What a bag was found to hold, for the summary.
struct BagContents {
  SonarDriver driver = SonarDriver::kRange;
  std::string driver_reason;                ///< why this driver (given, or found)
  std::vector<std::string> range_topics, cloud_topics;
  std::string odom_topic;                   ///< empty: poses from TF
  SonarFrames frames;
  double start_s = 0.0, end_s = 0.0;        ///< bag time span
  size_t sonar_messages = 0;
};

/// Counters of one pass.
struct BagPassStats {
  size_t messages = 0;            ///< sonar messages converted
  size_t without_pose = 0;        ///< of which without a pose (TF had none at their stamp)
  size_t zero_stamps = 0;         ///< messages stamped 0 (old rflex): taken at their recording time
  /// TF and odometry transforms not used: refused by tf2 (NaN, empty frames, older than its
  /// cache) or stamped further ahead of their recording time than kMaxTransformLead_s.
  size_t transforms_refused = 0;
  size_t unfit_points = 0, duplicate_points = 0, repeated_readings = 0;
  std::vector<std::string> frames_taken_as_base;
  std::string first_pose_error;
};

/// One sonar message as observations: the robot pose at its stamp (null when TF had none:
/// its readings then count as "no pose") and its readings (sensor id and pose from the robot
/// config; no echo as the maximum range, as in a rawlog).
struct BagObservation {
  mrpt::obs::CObservationOdometry::Ptr odometry;
  mrpt::obs::CObservationRange::Ptr range;
  std::string topic;
  size_t index = 0;                   ///< the message's index on its topic, from 0
  size_t unknown_sensor_readings = 0; ///< readings of frames that name no sonar of the config (not in `range`)
};

class BagReader {
 public:
  /// Opens the bags and picks the topics; InputError naming the file (missing, not a bag,
  /// truncated: "reindex it with rosbag reindex") or what is missing (no sonar topic, a named
  /// topic absent or of another type).
  BagReader(const BagReadOptions& options, const RobotConfig& robot);
  ~BagReader();

  const BagContents& contents() const { return contents_; }

  /// One pass over the recording in stamp order, a BagObservation per sonar message. Throws
  /// DamagedInputError (naming the file, topic and message index) for a malformed message or
  /// a bag that cannot be read on, after visiting what came before.
  BagPassStats forEachObservation(const std::function<void(const BagObservation&)>& visit);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  BagContents contents_;
};

}  // namespace sonar_nn
