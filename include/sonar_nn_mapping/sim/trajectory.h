// Robot trajectories through a plant: planned automatically or read from a waypoint file.
#pragma once

#include <string>
#include <vector>

#include "sonar_nn_mapping/sensor/robot_config.h"
#include "sonar_nn_mapping/world/ground_truth.h"

namespace sonar_nn {

/// A path as a polyline the robot drives leg by leg: turn in place to the leg's heading,
/// then drive straight.
struct Trajectory {
  std::vector<Vec2> points;
  double start_heading_rad = 0.0;

  /// Total duration at the given motion limits.
  double duration(const MotionLimits& motion) const;
  /// The pose at time t (clamped to [0, duration]).
  Pose2 poseAt(double t, const MotionLimits& motion) const;
};

struct AutoTrajectoryOptions {
  double sensing_reach_m = 1.2;      ///< a wall counts as seen from a stop this near, with line of sight
  double candidate_spacing_m = 0.25; ///< lattice of candidate stops
  double min_coverage = 0.99;        ///< stop adding stops once this share of wall samples is seen
};

/// Plans a collision-free path from the plant's start pose that passes within sensing
/// reach of the walls: a greedy set of stops covering the wall samples, visited in
/// nearest-first order along grid shortest paths that keep to open space, then shortened
/// wherever a straight leg stays clear. Throws InputError when the start is not free.
Trajectory planAutoTrajectory(const Plant& plant, const RobotConfig& robot,
                              const AutoTrajectoryOptions& options = {});

/// Reads a waypoint file: one "x y" or "x y phi" per line ('#' starts a comment). Every
/// waypoint and every straight leg must keep the robot's footprint clear of all surfaces;
/// otherwise InputError names the file and line.
Trajectory loadWaypointTrajectory(const std::string& path, const Plant& plant, const RobotConfig& robot);

/// Smallest distance from the robot's centre to any surface along the trajectory, sampled
/// every `step_m`; negative inside an obstacle.
double minimumClearance(const Trajectory& trajectory, const Plant& plant, double step_m = 0.02);

/// Share of the plant's wall length (walls, polygon sides and cylinder outlines) that lies
/// within `reach_m` of the trajectory.
double wallCoverage(const Trajectory& trajectory, const Plant& plant, double reach_m);

}  // namespace sonar_nn
