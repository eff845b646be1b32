// A robot's sonar layout, beam model, firing pattern and motion limits (params/*.yaml).
#pragma once

#include <string>
#include <vector>

#include "sonar_nn_mapping/world/plant.h"

namespace sonar_nn {

/// One transducer on the robot, in the robot frame (x forward, y left).
struct SonarMount {
  int id = 0;
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;  ///< beam axis direction
};

/// The transducer's beam and Leonard & Durrant-Whyte's target visibility angles.
struct BeamModel {
  double main_lobe_half_angle_rad = 12.5 * M_PI / 180;  ///< half width of the main lobe
  double side_lobe_half_angle_rad = 30.0 * M_PI / 180;  ///< side lobes reach this far off axis ...
  double side_lobe_max_range_m = 0.6;                   ///< ... but only return echoes this near
  double plane_visibility_rad = 12.5 * M_PI / 180;      ///< specular planes (and cylinders)
  double corner_visibility_rad = 25.0 * M_PI / 180;     ///< concave corners: retro-reflectors
  double edge_visibility_rad = 7.0 * M_PI / 180;        ///< convex edges: weak echoes
  double diffuse_max_incidence_rad = 70.0 * M_PI / 180; ///< a fully rough surface echoes up to this incidence
  int max_bounces = 3;                                  ///< specular reflections traced
};

struct RangeModel {
  double min_m = 0.15;
  double max_m = 6.0;          ///< no echo is reported as this value
  double noise_sd_m = 0.005;   ///< constant part of the range noise (1 sigma)
  double noise_fraction = 0.01;  ///< proportional part (1 sigma, fraction of the range)
};

/// Sonars fire in banks, one bank after another, `ring_rate_hz` complete rings per second.
struct FiringPattern {
  std::vector<std::vector<int>> banks;  ///< indices into RobotConfig::sonars
  double ring_rate_hz = 4.0;
};

struct MotionLimits {
  double speed_mps = 0.3;
  double turn_rate_radps = 0.8;
  double clearance_margin_m = 0.1;  ///< kept between the robot's footprint and any surface
};

struct RobotConfig {
  std::string name;
  std::string source;  ///< file it came from
  double robot_radius_m = 0.265;
  /// The radius about the robot's centre that its body covers whatever the heading (the
  /// inscribed circle; 0: robot_radius_m, a round robot). The map calls the cells within it
  /// along the path free: the robot stood there.
  double clearing_radius_m = 0.0;
  double clearingRadius() const { return clearing_radius_m > 0.0 ? clearing_radius_m : robot_radius_m; }
  std::vector<SonarMount> sonars;
  BeamModel beam;
  RangeModel range;
  FiringPattern firing;
  MotionLimits motion;
};

/// Loads and validates a robot file. Throws InputError naming the file, line and field
/// (missing field, duplicate sensor id, beam width <= 0, min range >= max range, ...).
RobotConfig loadRobotConfig(const std::string& path);
RobotConfig parseRobotConfig(const std::string& yaml_text, const std::string& source_name);

/// Pose of a sonar in the world for a robot pose.
Pose2 sonarWorldPose(const Pose2& robot, const SonarMount& mount);

/// Whether some sonar looks towards a point of the robot frame: the point's bearing from the
/// robot centre is within the main lobe's half angle of a sonar's axis. A full ring (the
/// B21's 24 sonars, 15 degrees apart) covers every bearing; a front array leaves the rear
/// and the gaps between widely spaced sonars uncovered, and no reading says anything there.
bool sonarsCover(const Vec2& point, const RobotConfig& robot);
/// The share of bearings around the robot's centre that some sonar looks towards (sonarsCover(),
/// over whole degrees): 1 for a full ring, about a half for the P3-DX's front array.
double bearingCoverage(const RobotConfig& robot);

}  // namespace sonar_nn
