// Assembling rings of sonar readings taken one by one (or bank by bank) while the robot moves.
#pragma once

#include <optional>
#include <vector>

#include "sonar_nn_mapping/sensor/local_map.h"
#include "sonar_nn_mapping/sensor/robot_config.h"

namespace sonar_nn {

/// The ring policy:
///  - each sonar keeps its newest reading (with the robot pose and time it was taken);
///  - a ring is complete when every sonar has a reading; it is placed at the newest
///    reading's pose, and every other reading is motion-compensated into it: its echo point
///    (sensor pose at its own time + range along the axis) is re-expressed as the range that
///    sonar would have read from the ring pose. No-echo readings stay at the maximum range;
///  - a ring whose readings span more than `max_ring_translation_m` or
///    `max_ring_rotation_rad` of motion, or `max_ring_age_s` of time, is dropped (counted);
///  - after a ring (used or dropped) every sonar waits for a new reading.
struct RingPolicy {
  double max_ring_translation_m = 0.25;
  double max_ring_rotation_rad = 20.0 * M_PI / 180.0;
  double max_ring_age_s = 1.5;
};

class RingAssembler {
 public:
  RingAssembler(const RobotConfig& robot, const RingPolicy& policy = {});

  /// Adds one reading of sonar `index` (into RobotConfig::sonars) taken at robot pose `pose`
  /// and time `time_s`. Returns a ring when this reading completes one.
  std::optional<SonarRing> add(int index, double range_m, const Pose2& pose, double time_s);

  size_t ringsDropped() const { return dropped_; }
  size_t readingsReplaced() const { return replaced_; }
  /// Sonar index for a sensor id, or -1.
  int indexOfSensorId(int id) const;

  /// A reading waiting for its ring.
  struct Pending {
    bool valid = false;
    double range_m = 0.0;
    Pose2 pose;
    double time_s = 0.0;
  };
  /// The readings waiting, one slot per sonar, and the counters: what a saved map needs to
  /// go on exactly where it stopped.
  struct State {
    std::vector<Pending> pending;
    size_t dropped = 0, replaced = 0;
  };
  State state() const { return State{pending_, dropped_, replaced_}; }
  /// Restores a state(); InputError when it has another sonar count.
  void restore(const State& s);

 private:
  RobotConfig robot_;  ///< its own copy: an assembler (and a map holding one) can be copied
  RingPolicy policy_;
  std::vector<Pending> pending_;
  size_t count_ = 0;
  size_t dropped_ = 0;
  size_t replaced_ = 0;
};

}  // namespace sonar_nn
