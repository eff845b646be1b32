// Which sonar of a robot config a message names, and which sonar each point of a sonar
// cloud came from: the one interpretation for recordings (bags) and for the live node.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "sonar_nn_mapping/common/geometry.h"
#include "sonar_nn_mapping/sensor/robot_config.h"

namespace sonar_nn {

/// The sonar index (into RobotConfig::sonars) a frame id names: a trailing number
/// ("sonar_7", "base_sonar7") taken as the sensor id. -1 when none matches, including a
/// number too long to be any sensor id.
int sonarIndexFromFrameId(const std::string& frame_id, const RobotConfig& robot);

/// The sonar whose mount (in the robot frame) is nearest to a pose found in TF: position
/// within `max_offset_m` and heading within 10 degrees; -1 when none is.
int sonarIndexFromMountPose(double x, double y, double yaw, const RobotConfig& robot, double max_offset_m = 0.1);

/// How a robot's driver publishes its sonar.
enum class SonarDriver {
  kRange,    ///< sensor_msgs/Range per sonar and firing (REP 117: +Inf is no echo)
  kRflex,    ///< rflex (B21, ATRV): a PointCloud of the whole ring at the driver's rate;
             ///< a sonar without an echo has no point
  kRosAria,  ///< RosAria (Pioneer): a PointCloud of every sonar at each 100 ms robot cycle;
             ///< no echo is a point at the maximum range (5 m), frame "sonar" often absent from TF
};

/// "range", "rflex", "rosaria".
const char* sonarDriverName(SonarDriver driver);
/// Parses a driver name; InputError naming `what` (an option or parameter) otherwise.
SonarDriver parseSonarDriver(const std::string& name, const std::string& what);

/// Readings within this distance of the maximum range are "no echo": drivers round their
/// ranges (ARIA to millimetres) and a no-echo point may land a hair short of the maximum.
constexpr double kNoEchoTolerance_m = 0.01;

/// One sonar's reading recovered from a cloud.
struct CloudReading {
  int index = 0;          ///< into RobotConfig::sonars
  double range_m = 0.0;   ///< distance of the point from the sonar's mount; the maximum for no echo
  bool echo = false;      ///< false: no point for this sonar, or one at the maximum range
};

/// What a cloud held, sonar by sonar.
struct CloudAssignment {
  std::vector<CloudReading> readings;  ///< one per sonar of the config, in config order
  size_t unfit = 0;       ///< points on no sonar's axis (counted and skipped)
  size_t duplicates = 0;  ///< points on the axis of a sonar that already had one (the nearer kept)
};

/// Assigns each point (in the robot frame, metres) to the sonar whose mount and beam axis it
/// lies on: the bearing is seen from that sonar's mount, not from the robot centre, and the
/// range is the point's distance from the mount. A point fits a sonar when it lies ahead of
/// the mount within 2 degrees plus 2 cm of its axis; of several, the nearest axis wins.
/// Sonars without a point are no-echo readings at the maximum range. Non-finite points are
/// the caller's to refuse; here they fit nothing.
CloudAssignment assignCloudPoints(const std::vector<Vec2>& points, const RobotConfig& robot);

/// Drivers that publish sonar clouds (rflex, RosAria) repeat every sonar's latest reading in
/// each cloud, whether or not the sonar fired since the last cloud, and say nothing of when a
/// reading was taken. This tells the new readings of a cloud from the repeats with the robot
/// config's firing order (banks one after another, `ring_rate_hz` rings a second):
///  - a reading whose value changed (by more than a micrometre, or echo / no echo) is new,
///    and so its bank has fired;
///  - the banks fired since the previous cloud run from the bank after the last one known to
///    have fired to the latest bank with a changed reading, or, when no reading changed, as
///    many banks as the time since the last fired bank allows;
///  - every reading of a fired bank is new, changed or not: a sonar that fired and again saw
///    the same range, or again nothing (no echo has no value to tell repeats by);
///  - the latest fired bank is taken as fired at the cloud's time, the ones before it one bank
///    interval apart, so that each new reading gets the robot pose of its own instant.
/// One tracker per cloud topic.
class CloudFiringTracker {
 public:
  explicit CloudFiringTracker(const RobotConfig& robot);
  /// Per reading of a cloud at `time_s`: how long before `time_s` it was taken, or empty for
  /// a repeat. Remembers the new ones.
  std::vector<std::optional<double>> newReadings(const std::vector<CloudReading>& readings, double time_s);
  size_t repeats() const { return repeats_; }

 private:
  struct Last {
    bool valid = false;
    bool echo = false;
    double range_m = 0.0;
  };
  std::vector<int> bank_of_;  ///< per sonar index
  int bank_count_ = 1;
  double bank_interval_s_ = 0.0;
  int phase_ = -1;            ///< the last bank known to have fired (-1: none yet)
  double phase_time_s_ = 0.0;
  std::vector<Last> last_;
  size_t repeats_ = 0;
};

}  // namespace sonar_nn
