#include "sonar_nn_mapping/mapping/ring_assembler.h"

#include <cmath>
#include <string>

#include "sonar_nn_mapping/common/error.h"

#include "sonar_nn_mapping/sensor/robot_config.h"

namespace sonar_nn {

RingAssembler::RingAssembler(const RobotConfig& robot, const RingPolicy& policy)
    : robot_(robot), policy_(policy), pending_(robot.sonars.size()) {}

void RingAssembler::restore(const State& s) {
  if (s.pending.size() != pending_.size()) {
    throw InputError("ring assembler: the saved state has " + std::to_string(s.pending.size()) + " sonars, the robot " +
                     std::to_string(pending_.size()));
  }
  pending_ = s.pending;
  count_ = 0;
  for (const auto& p : pending_) count_ += p.valid;
  dropped_ = s.dropped;
  replaced_ = s.replaced;
}

int RingAssembler::indexOfSensorId(int id) const {
  for (size_t i = 0; i < robot_.sonars.size(); ++i) {
    if (robot_.sonars[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

std::optional<SonarRing> RingAssembler::add(int index, double range_m, const Pose2& pose, double time_s) {
  Pending& p = pending_[index];
  if (p.valid) ++replaced_;
  else ++count_;
  p = Pending{true, range_m, pose, time_s};
  if (count_ < pending_.size()) return std::nullopt;

  // Complete: check the spread, then compensate into the newest reading's pose.
  size_t newest = 0;
  for (size_t i = 1; i < pending_.size(); ++i) {
    if (pending_[i].time_s > pending_[newest].time_s) newest = i;
  }
  const Pending& ref = pending_[newest];
  bool too_much_motion = false;
  for (const auto& q : pending_) {
    const double dt = ref.time_s - q.time_s;
    const double dxy = std::hypot(ref.pose.x - q.pose.x, ref.pose.y - q.pose.y);
    const double dphi = std::abs(std::remainder(ref.pose.phi - q.pose.phi, 2 * M_PI));
    too_much_motion |= dt > policy_.max_ring_age_s || dxy > policy_.max_ring_translation_m ||
                       dphi > policy_.max_ring_rotation_rad;
  }
  SonarRing out;
  out.pose = ref.pose;
  out.time_s = ref.time_s;
  out.range_m.resize(pending_.size());
  for (size_t i = 0; i < pending_.size(); ++i) {
    const Pending& q = pending_[i];
    const double max_m = robot_.range.max_m;
    if (q.range_m >= max_m) {
      out.range_m[i] = max_m;
      continue;
    }
    const Pose2 then = sonarWorldPose(q.pose, robot_.sonars[i]);
    const Vec2 echo = Vec2(then.x, then.y) + q.range_m * Vec2(std::cos(then.phi), std::sin(then.phi));
    const Pose2 now = sonarWorldPose(ref.pose, robot_.sonars[i]);
    out.range_m[i] = std::min(max_m, (echo - Vec2(now.x, now.y)).norm());
  }
  for (auto& q : pending_) q.valid = false;
  count_ = 0;
  if (too_much_motion) {
    ++dropped_;
    return std::nullopt;
  }
  return out;
}

}  // namespace sonar_nn
