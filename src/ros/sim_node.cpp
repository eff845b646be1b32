// sim_node: a simulated sonar robot in a plant, publishing what a real one would: Range per
// sonar, the odom -> base_link transform, nav_msgs/Odometry, and static sonar frames.
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Range.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "sonar_nn_mapping/ros/message_builders.h"
#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/params_path.h"
#include "sonar_nn_mapping/io/rawlog.h"
#include "sonar_nn_mapping/sim/simulator.h"
#include "sonar_nn_mapping/world/plant_io.h"
#include "sonar_nn_mapping/world/presets.h"

namespace sonar_nn::ros_bridge {
namespace {

struct SimParams {
  std::string plant = "plant2";  // a plant.yaml, or a preset name
  std::string robot_config;      // empty: the shipped params/b21.yaml
  std::string trajectory = "auto";
  double rate = 1.0;             // time acceleration: 2 = twice as fast as real time
  int seed = static_cast<int>(kDefaultSimulationSeed);
  bool loop = false;
  std::string base_frame = "base_link";
  std::string odom_frame = "odom";
  std::string range_topic = "sonar";
  std::string truth_path_file;   // if set, the true path is written here at start
  std::vector<double> odometry_noise{0, 0, 0, 0};  // a1..a4, as sonar_nn simulate --odometry-noise
  std::vector<double> odometry_bias{0, 0, 0};      // as sonar_nn simulate --odometry-bias
};

class SimNode {
 public:
  SimNode(ros::NodeHandle& nh, ros::NodeHandle& pnh) : nh_(nh) {
    pnh.param("plant", p_.plant, p_.plant);
    pnh.param("robot_config", p_.robot_config, p_.robot_config);
    pnh.param("trajectory", p_.trajectory, p_.trajectory);
    pnh.param("rate", p_.rate, p_.rate);
    pnh.param("seed", p_.seed, p_.seed);
    pnh.param("loop", p_.loop, p_.loop);
    pnh.param("base_frame", p_.base_frame, p_.base_frame);
    pnh.param("odom_frame", p_.odom_frame, p_.odom_frame);
    pnh.param("range_topic", p_.range_topic, p_.range_topic);
    pnh.param("truth_path_file", p_.truth_path_file, p_.truth_path_file);
    pnh.param("odometry_noise", p_.odometry_noise, p_.odometry_noise);
    pnh.param("odometry_bias", p_.odometry_bias, p_.odometry_bias);
    if (!(p_.rate > 0)) throw InputError("~rate: must be > 0 (time acceleration factor)");
    if (p_.odometry_noise.size() != 4) throw InputError("~odometry_noise: give four numbers [a1, a2, a3, a4]");
    for (double a : p_.odometry_noise) {
      if (!(a >= 0.0)) throw InputError("~odometry_noise: each of a1..a4 must be >= 0");
    }
    if (p_.odometry_bias.size() != 3) throw InputError("~odometry_bias: give three numbers [rotation scale, distance scale, drift deg/m]");
    for (double b : p_.odometry_bias) {
      if (!std::isfinite(b)) throw InputError("~odometry_bias: the numbers must be finite");
    }
    if (!(p_.odometry_bias[0] > -1.0) || !(p_.odometry_bias[1] > -1.0)) throw InputError("~odometry_bias: the scale errors must be > -1");
    const bool is_file = p_.plant.find('/') != std::string::npos ||
                         (p_.plant.size() > 5 && p_.plant.substr(p_.plant.size() - 5) == ".yaml");
    plant_ = is_file ? loadPlant(p_.plant) : makePreset(p_.plant);
    robot_ = loadRobotConfig(givenOrShipped(p_.robot_config, kShippedRobotFile));
    const Trajectory t = p_.trajectory == "auto" ? planAutoTrajectory(plant_, robot_) : loadWaypointTrajectory(p_.trajectory, plant_, robot_);
    SimulationOptions sim;
    sim.seed = static_cast<std::uint64_t>(p_.seed);
    std::copy(p_.odometry_noise.begin(), p_.odometry_noise.end(), sim.odometry_noise.begin());
    sim.odometry_bias.rotation_scale = p_.odometry_bias[0];
    sim.odometry_bias.translation_scale = p_.odometry_bias[1];
    sim.odometry_bias.drift_rad_per_m = p_.odometry_bias[2] * M_PI / 180.0;
    run_ = simulateRun(plant_, robot_, t, sim);
    if (!p_.truth_path_file.empty()) writeTruthPath(p_.truth_path_file, run_);
    std::ostringstream s;
    s << "sim_node parameters:\n  plant: " << p_.plant << " (" << plant_.name << ")\n  robot_config: " << robot_.source
      << "\n  trajectory: " << p_.trajectory << "\n  rate: " << p_.rate << "\n  seed: " << p_.seed << "\n  loop: " << p_.loop
      << "\n  base_frame: " << p_.base_frame << "\n  odom_frame: " << p_.odom_frame << "\n  range_topic: " << p_.range_topic
      << "\n  odometry_noise: [" << p_.odometry_noise[0] << ", " << p_.odometry_noise[1] << ", " << p_.odometry_noise[2] << ", "
      << p_.odometry_noise[3] << "]\n  odometry_bias: [" << p_.odometry_bias[0] << ", " << p_.odometry_bias[1] << ", "
      << p_.odometry_bias[2] << "]\n  truth_path_file: " << (p_.truth_path_file.empty() ? "(none)" : p_.truth_path_file) << "\nsim_node: "
      << run_.firings.size() << " firings, " << run_.rings << " rings, "
      << (run_.firings.empty() ? 0.0 : run_.firings.back().t) << " s of simulated time";
    ROS_INFO("%s", s.str().c_str());
    range_pub_ = nh_.advertise<sensor_msgs::Range>(p_.range_topic, 200);
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 50);
    publishSonarFrames();
  }

  void run() {
    do {
      const ros::WallTime start = ros::WallTime::now();
      const ros::Time stamp0 = ros::Time::now();
      for (const auto& f : run_.firings) {
        if (!ros::ok()) return;
        const ros::WallTime due = start + ros::WallDuration(f.t / p_.rate);
        const ros::WallDuration wait = due - ros::WallTime::now();
        if (wait.toSec() > 0) wait.sleep();
        publishFiring(f, stamp0 + ros::Duration(f.t / p_.rate));
      }
    } while (p_.loop && ros::ok());
    ROS_INFO("sim_node: trajectory finished");
  }

 private:
  void publishSonarFrames() {
    std::vector<geometry_msgs::TransformStamped> frames;
    for (const auto& m : robot_.sonars) {
      frames.push_back(planarTransform(p_.base_frame, "sonar_" + std::to_string(m.id), Pose2{m.x_m, m.y_m, m.yaw_rad}, ros::Time::now()));
    }
    static_broadcaster_.sendTransform(frames);
  }

  void publishFiring(const Firing& f, const ros::Time& stamp) {
    broadcaster_.sendTransform(planarTransform(p_.odom_frame, p_.base_frame, f.odometry, stamp));
    odom_pub_.publish(planarOdometry(p_.odom_frame, p_.base_frame, f.odometry, stamp));
    for (const auto& r : f.readings) {
      range_pub_.publish(simulatedRange(r, robot_, stamp));
    }
  }

  ros::NodeHandle& nh_;
  SimParams p_;
  Plant plant_;
  RobotConfig robot_;
  SimulatedRun run_;
  ros::Publisher range_pub_, odom_pub_;
  tf2_ros::TransformBroadcaster broadcaster_;
  tf2_ros::StaticTransformBroadcaster static_broadcaster_;
};

}  // namespace
}  // namespace sonar_nn::ros_bridge

int main(int argc, char** argv) {
  ros::init(argc, argv, "sim_node");
  ros::NodeHandle nh, pnh("~");
  try {
    sonar_nn::ros_bridge::SimNode node(nh, pnh);
    node.run();
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("sim_node: %s", e.what());
    return 2;
  }
  return 0;
}
