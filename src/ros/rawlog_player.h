// Playing a rawlog into a map through the shared replay, optionally publishing what it plays
// (Range, TF odom -> base, /clock) at a chosen speed: mapper_node's replay mode.
#pragma once

#include <ros/ros.h>

#include <string>

#include "sonar_nn_mapping/mapping/sonar_grid_map.h"

namespace sonar_nn::ros_bridge {

class RawlogPlayer {
 public:
  struct Options {
    double rate = 0.0;  ///< replay speed factor; 0 = as fast as possible
    bool publish_clock = false;
    bool publish_messages = true;  ///< Range on `sonar` and TF, for rviz
    std::string odom_frame = "odom";
    std::string base_frame = "base_link";
  };

  RawlogPlayer(ros::NodeHandle& nh, Options options);

  /// Streams the rawlog into `map` (the log is never held in memory). Returns the damage
  /// report of a truncated or corrupt log (the map then holds what was read before it), or
  /// an empty string; a missing file throws InputError.
  std::string play(const std::string& path, SonarGridMap& map);

 private:
  ros::NodeHandle& nh_;
  Options o_;
};

}  // namespace sonar_nn::ros_bridge
