#include "sonar_nn_mapping/sensor/sonar_identity.h"

#include <cctype>
#include <algorithm>
#include <cmath>
#include <optional>

#include "sonar_nn_mapping/common/error.h"

namespace sonar_nn {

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

const char* sonarDriverName(SonarDriver driver) {
  switch (driver) {
    case SonarDriver::kRange: return "range";
    case SonarDriver::kRflex: return "rflex";
    case SonarDriver::kRosAria: return "rosaria";
  }
  return "?";
}

SonarDriver parseSonarDriver(const std::string& name, const std::string& what) {
  for (SonarDriver d : {SonarDriver::kRange, SonarDriver::kRflex, SonarDriver::kRosAria}) {
    if (name == sonarDriverName(d)) return d;
  }
  throw InputError(what + ": unknown driver '" + name + "' (range, rflex or rosaria)");
}

CloudAssignment assignCloudPoints(const std::vector<Vec2>& points, const RobotConfig& robot) {
  constexpr double kAngleTolerance = 2.0 * M_PI / 180.0;
  constexpr double kLateralTolerance_m = 0.02;
  const double max_m = robot.range.max_m;
  CloudAssignment out;
  out.readings.resize(robot.sonars.size());
  for (size_t i = 0; i < robot.sonars.size(); ++i) out.readings[i] = CloudReading{static_cast<int>(i), max_m, false};
  std::vector<bool> taken(robot.sonars.size(), false);
  for (const Vec2& p : points) {
    int best = -1;
    double best_lateral = 0.0, best_range = 0.0;
    for (size_t i = 0; i < robot.sonars.size(); ++i) {
      const SonarMount& m = robot.sonars[i];
      const Vec2 axis(std::cos(m.yaw_rad), std::sin(m.yaw_rad));
      const Vec2 v = p - Vec2(m.x_m, m.y_m);
      const double along = v.dot(axis);
      const double lateral = std::abs(axis.x() * v.y() - axis.y() * v.x());
      if (!(along > 0.0) || lateral > kLateralTolerance_m + along * std::tan(kAngleTolerance)) continue;
      if (best < 0 || lateral < best_lateral) {
        best = static_cast<int>(i);
        best_lateral = lateral;
        best_range = v.norm();
      }
    }
    if (best < 0) {
      ++out.unfit;
      continue;
    }
    if (taken[best]) {
      ++out.duplicates;
      if (best_range >= out.readings[best].range_m) continue;
    }
    taken[best] = true;
    const bool echo = best_range < max_m - kNoEchoTolerance_m;
    out.readings[best] = CloudReading{best, echo ? best_range : max_m, echo};
  }
  return out;
}

CloudFiringTracker::CloudFiringTracker(const RobotConfig& robot)
    : bank_of_(robot.sonars.size(), 0), last_(robot.sonars.size()) {
  const auto& banks = robot.firing.banks;
  bank_count_ = std::max<int>(1, static_cast<int>(banks.size()));
  for (size_t b = 0; b < banks.size(); ++b) {
    for (int i : banks[b]) bank_of_[i] = static_cast<int>(b);
  }
  bank_interval_s_ = 1.0 / (robot.firing.ring_rate_hz * bank_count_);
}

std::vector<std::optional<double>> CloudFiringTracker::newReadings(const std::vector<CloudReading>& readings, double time_s) {
  // A driver repeats the very value it stored: anything else is a new reading.
  constexpr double kSameRange_m = 1e-6;
  const int n = bank_count_;
  std::vector<bool> changed(readings.size(), false);
  std::vector<std::optional<double>> fresh(readings.size());
  std::vector<bool> bank_changed(n, false);
  for (size_t k = 0; k < readings.size(); ++k) {
    const CloudReading& r = readings[k];
    if (r.index < 0 || static_cast<size_t>(r.index) >= last_.size()) continue;
    const Last& last = last_[r.index];
    // Before a sonar's first echo its silence may only be that it has not fired yet.
    const bool same = last.valid ? last.echo == r.echo && (!r.echo || std::abs(last.range_m - r.range_m) <= kSameRange_m)
                                 : !r.echo;
    changed[k] = !same;
    if (!same) bank_changed[bank_of_[r.index]] = true;
  }
  // The latest bank that fired: the changed bank furthest on from the last known one.
  int latest = -1, steps = 0;
  for (int b = 0; b < n; ++b) {
    if (!bank_changed[b]) continue;
    const int d = phase_ < 0 ? 0 : ((b - phase_) % n + n) % n;
    const int dd = d == 0 ? n : d;  // the same bank again: a whole ring has gone by
    if (latest < 0 || dd > steps) {
      latest = b;
      steps = dd;
    }
  }
  if (phase_ < 0) {
    // The first changes: the bank whose successor did not change is the latest.
    for (int b = 0; b < n; ++b) {
      if (bank_changed[b] && !bank_changed[(b + 1) % n]) latest = b;
    }
    steps = 0;
  }
  const bool by_change = latest >= 0;
  // Nothing changed: time says how many banks fired (all silent, or saw the same). Time
  // running backwards (a bag looping) says none did; a whole ring or more, that every bank
  // fired in the ring before the cloud.
  const double gap = time_s - phase_time_s_;
  const double banks_by_time = std::isfinite(gap) ? std::floor(gap / bank_interval_s_ + 0.5) : 0.0;
  const bool whole_ring = banks_by_time >= n;
  if (phase_ >= 0 && latest < 0) {
    steps = whole_ring ? n : static_cast<int>(std::max(0.0, banks_by_time));
    if (steps > 0) latest = (phase_ + steps) % n;
  }
  // Each fired bank's age (time before the cloud): a bank seen to change fired, as far as the
  // cloud tells, at the cloud's time; banks counted by time fired a bank interval after the
  // last one known (the last ring before the cloud after a longer silence); those before the
  // latest, a bank interval apart.
  std::vector<std::optional<double>> fired(n);
  if (latest >= 0) {
    const double latest_time =
        by_change || whole_ring ? time_s : std::min(time_s, phase_time_s_ + steps * bank_interval_s_);
    if (phase_ >= 0) {
      for (int s = 0; s < std::min(steps, n); ++s) {
        fired[((latest - s) % n + n) % n] = (time_s - latest_time) + s * bank_interval_s_;
      }
    }
    // Keep the estimate near the cloud's time: it cannot lag a whole ring behind.
    phase_time_s_ = std::max(latest_time, time_s - n * bank_interval_s_);
    phase_ = latest;
  }
  for (size_t k = 0; k < readings.size(); ++k) {
    const CloudReading& r = readings[k];
    if (r.index < 0 || static_cast<size_t>(r.index) >= last_.size()) continue;
    const auto& age = fired[bank_of_[r.index]];
    if (age) {
      fresh[k] = age;
    } else if (changed[k]) {
      fresh[k] = 0.0;
    }
    if (fresh[k]) {
      last_[r.index] = Last{true, r.echo, r.range_m};
    } else {
      ++repeats_;
    }
  }
  return fresh;
}

}  // namespace sonar_nn
