// The simulated robot: drives a trajectory, fires its sonar banks, keeps odometry.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "sonar_nn_mapping/sensor/robot_config.h"
#include "sonar_nn_mapping/sensor/sonar_model.h"
#include "sonar_nn_mapping/sim/trajectory.h"

namespace sonar_nn {

/// The noise seed every front end (simulate, compare, sim_node, the scripts) uses by default.
inline constexpr std::uint64_t kDefaultSimulationSeed = 1;

struct SonarReading {
  int sonar_index = 0;  ///< index into RobotConfig::sonars
  int sensor_id = 0;
  double range_m = 0.0;
};

/// One bank firing: the sonars that fired together, at one instant and pose.
struct Firing {
  double t = 0.0;      ///< seconds since the start of the run
  Pose2 true_pose;     ///< exact robot pose
  Pose2 odometry;      ///< odometry pose (equal to true_pose without odometry noise)
  std::vector<SonarReading> readings;
};

struct SimulatedRun {
  std::vector<Firing> firings;
  size_t rings = 0;
};

struct SimulationOptions {
  std::uint64_t seed = kDefaultSimulationSeed;
  /// Odometry noise (Probabilistic Robotics, sample_motion_model_odometry): a1 rotation
  /// from rotation, a2 rotation from translation, a3 translation from translation,
  /// a4 translation from rotation. Zero: odometry is exact.
  std::array<double, 4> odometry_noise{0.0, 0.0, 0.0, 0.0};
  /// Systematic odometry error, as a differential drive's calibration leaves it (Borenstein
  /// and Feng's UMBmark): the same on every step, applied to each true increment (in the
  /// robot's frame) before the random noise above.
  struct Bias {
    double rotation_scale = 0.0;     ///< odometry turns (1 + this) times the true rotation (wheelbase error)
    double translation_scale = 0.0;  ///< ... and drives (1 + this) times the true distance (wheel size)
    double drift_rad_per_m = 0.0;    ///< heading gained per metre driven (unequal wheels), left positive
    bool any() const { return rotation_scale != 0.0 || translation_scale != 0.0 || drift_rad_per_m != 0.0; }
  } odometry_bias;
};

/// Runs the trajectory from start to end, firing bank after bank at the config's rate.
/// `progress` (optional) is called with the fraction done.
SimulatedRun simulateRun(const Plant& plant, const RobotConfig& robot, const Trajectory& trajectory,
                         const SimulationOptions& options, const std::function<void(double)>& progress = {});

}  // namespace sonar_nn
