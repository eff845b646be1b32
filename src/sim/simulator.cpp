#include "sonar_nn_mapping/sim/simulator.h"

#include <cmath>
#include <random>

namespace sonar_nn {
namespace {


// Adds odometry noise to the motion from `a` to `b` and applies it to `odom`.
Pose2 noisyOdometryStep(const Pose2& odom, const Pose2& a, const Pose2& b, const std::array<double, 4>& alpha,
                        std::mt19937_64& rng) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double trans = std::hypot(dx, dy);
  const double rot1 = trans > 1e-9 ? wrapPi(std::atan2(dy, dx) - a.phi) : 0.0;
  const double rot2 = wrapPi(b.phi - a.phi - rot1);
  std::normal_distribution<double> n(0.0, 1.0);
  auto sd = [](double var) { return std::sqrt(std::max(0.0, var)); };
  const double r1 = rot1 - sd(alpha[0] * rot1 * rot1 + alpha[1] * trans * trans) * n(rng);
  const double tr = trans - sd(alpha[2] * trans * trans + alpha[3] * (rot1 * rot1 + rot2 * rot2)) * n(rng);
  const double r2 = rot2 - sd(alpha[0] * rot2 * rot2 + alpha[1] * trans * trans) * n(rng);
  return Pose2{odom.x + tr * std::cos(odom.phi + r1), odom.y + tr * std::sin(odom.phi + r1), wrapPi(odom.phi + r1 + r2)};
}

// The true motion from a to b as odometry with `bias` measures it: the increment in a's frame,
// its rotation scaled and its distance driven scaled and turned by the drift.
Pose2 biasedTarget(const Pose2& a, const Pose2& b, const SimulationOptions::Bias& bias) {
  const Pose2 d = between(a, b);
  const double dist = std::hypot(d.x, d.y);
  const double s = 1.0 + bias.translation_scale;
  return compose(a, Pose2{s * d.x, s * d.y, (1.0 + bias.rotation_scale) * d.phi + bias.drift_rad_per_m * dist});
}

}  // namespace

SimulatedRun simulateRun(const Plant& plant, const RobotConfig& robot, const Trajectory& trajectory,
                         const SimulationOptions& options, const std::function<void(double)>& progress) {
  const SonarModel model(plant, robot.beam, robot.range);
  std::mt19937_64 rng(options.seed);
  std::mt19937_64 odometry_rng(options.seed ^ 0x0D0AE7E5ULL);
  const bool noisy_odometry = options.odometry_noise != std::array<double, 4>{0, 0, 0, 0} || options.odometry_bias.any();

  SimulatedRun run;
  const double duration = trajectory.duration(robot.motion);
  const double period = 1.0 / robot.firing.ring_rate_hz;
  const size_t banks = robot.firing.banks.size();
  run.rings = static_cast<size_t>(std::floor(duration / period)) + 1;
  Pose2 previous_true = trajectory.poseAt(0.0, robot.motion);
  Pose2 odom = previous_true;
  int last_percent = -1;
  for (size_t ring = 0; ring < run.rings; ++ring) {
    for (size_t bank = 0; bank < banks; ++bank) {
      Firing f;
      f.t = ring * period + bank * period / banks;
      f.true_pose = trajectory.poseAt(f.t, robot.motion);
      if (noisy_odometry) {
        // Without a bias, the true pose itself: runs with noise alone come out as they always did.
        const Pose2 measured = options.odometry_bias.any() ? biasedTarget(previous_true, f.true_pose, options.odometry_bias) : f.true_pose;
        odom = noisyOdometryStep(odom, previous_true, measured, options.odometry_noise, odometry_rng);
      } else {
        odom = f.true_pose;
      }
      previous_true = f.true_pose;
      f.odometry = odom;
      for (int index : robot.firing.banks[bank]) {
        const SonarMount& mount = robot.sonars[index];
        const Pose2 s = sonarWorldPose(f.true_pose, mount);
        f.readings.push_back(SonarReading{index, mount.id, model.reading(Vec2(s.x, s.y), s.phi, rng)});
      }
      run.firings.push_back(std::move(f));
    }
    const int percent = static_cast<int>(100.0 * (ring + 1) / run.rings);
    if (progress && percent != last_percent && percent % 10 == 0) progress(percent / 100.0);
    last_percent = percent;
  }
  return run;
}

}  // namespace sonar_nn
