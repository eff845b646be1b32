// sonar_nn simulate: a simulated robot run (rawlog, simplemap, truth path) or a rotating
// single-transducer scan.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "bag_input.h"
#include "cli.h"
#include "options.h"
#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/common/params_path.h"
#include "sonar_nn_mapping/common/picture.h"
#include "sonar_nn_mapping/world/plant_picture.h"
#include "sonar_nn_mapping/io/rawlog.h"
#include "sonar_nn_mapping/sim/simulator.h"
#include "sonar_nn_mapping/world/plant_io.h"

namespace sonar_nn::cli {
namespace {

struct SimulateOptions {
  std::string plant;
  std::string robot;
  std::string trajectory = "auto";
  std::uint64_t seed = kDefaultSimulationSeed;
  std::string odometry_noise = "0,0,0,0";
  std::string odometry_bias = "0,0,0";
  double rate_hz = 0.0;
  bool scan = false;
  std::string pose;
  std::string out;
  std::string bag;
  std::string driver = "range";
  double cloud_rate_hz = 10.0;
};

cv::Mat scanPicture(const Plant& plant, const Pose2& pose, const std::vector<double>& ranges,
                    const std::vector<double>& axis) {
  // Left: range versus transducer orientation; right: the scan over the plant.
  const int w = 720, h = 420, left = 60, bottom = 40, top = 30;
  cv::Mat plot(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  double max_r = 0.5;
  for (size_t i = 0; i < ranges.size(); ++i) max_r = std::max({max_r, ranges[i], axis[i]});
  max_r = std::ceil(max_r);
  auto px = [&](double deg, double r) {
    return cv::Point(left + static_cast<int>(deg / 360.0 * (w - left - 20)),
                     h - bottom - static_cast<int>(r / max_r * (h - bottom - top)));
  };
  cv::rectangle(plot, px(0, 0), px(360, max_r), cv::Scalar(0, 0, 0), 1);
  for (int deg = 0; deg <= 360; deg += 45) {
    cv::putText(plot, std::to_string(deg), px(deg, 0) + cv::Point(-10, 18), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0));
  }
  for (int r = 0; r <= max_r; ++r) {
    cv::putText(plot, std::to_string(r) + " m", px(0, r) + cv::Point(-50, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0));
  }
  for (size_t i = 0; i + 1 < axis.size(); ++i) cv::line(plot, px(i, axis[i]), px(i + 1, axis[i + 1]), cv::Scalar(170, 170, 170), 1);
  for (size_t i = 0; i < ranges.size(); ++i) cv::circle(plot, px(i, ranges[i]), 2, cv::Scalar(200, 60, 0), cv::FILLED);
  cv::putText(plot, "range (blue) and axis distance (grey) vs orientation [deg]", cv::Point(left, 20),
              cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0));

  const auto [lo, hi] = plant.bounds();
  const double span = std::max(hi.x() - lo.x(), hi.y() - lo.y()) + 1.0;
  Canvas canvas(lo - Vec2(0.5, 0.5), hi + Vec2(0.5, 0.5), (h - 10) / span);
  drawPlant(canvas, plant);
  const Vec2 s(pose.x, pose.y);
  for (size_t i = 0; i < ranges.size(); ++i) {
    const double a = pose.phi + i * M_PI / 180.0;
    canvas.dot(s + ranges[i] * Vec2(std::cos(a), std::sin(a)), 2, cv::Scalar(0, 0, 220));
  }
  canvas.dot(s, 4, cv::Scalar(0, 160, 0));
  canvas.textAt(cv::Point(6, 16), "scan over the plant (red)", cv::Scalar(0, 0, 0));
  return sideBySide({plot, canvas.image()});
}

void runScan(const SimulateOptions& o, const Plant& plant, const RobotConfig& robot) {
  if (o.pose.empty()) throw InputError("--scan needs --pose x,y,phi");
  const auto p = parseNumbers(o.pose, 3, "--pose");
  const Pose2 pose{p[0], p[1], p[2]};
  if (insideObstacle(plant, Vec2(pose.x, pose.y))) throw InputError("--pose: the transducer is inside an obstacle");
  const SonarModel model(plant, robot.beam, robot.range);
  std::mt19937_64 rng(o.seed);
  std::ostringstream csv;
  csv << "angle_deg,range_m,axis_distance_m\n" << std::setprecision(6);
  std::vector<double> ranges, axis;
  for (int deg = 0; deg < 360; ++deg) {
    const double a = pose.phi + deg * M_PI / 180.0;
    ranges.push_back(model.reading(Vec2(pose.x, pose.y), a, rng));
    axis.push_back(model.axisDistance(Vec2(pose.x, pose.y), a));
    csv << deg << "," << ranges.back() << "," << axis.back() << "\n";
  }
  const cv::Mat picture = scanPicture(plant, pose, ranges, axis);
  makeDirectories(o.out);
  writeFileAtomically(o.out + "/scan.csv", csv.str());
  writePng(o.out + "/scan.png", picture);
  std::cout << "wrote " << o.out << "/scan.csv, scan.png (360 readings at 1 degree steps)\n";
}

void runSimulate(const SimulateOptions& o) {
  const Plant plant = loadPlant(o.plant);
  RobotConfig robot = loadRobotConfig(givenOrShipped(o.robot, kShippedRobotFile));
  if (o.rate_hz != 0.0) {
    if (!(o.rate_hz > 0.0)) throw InputError("--rate: must be > 0 rings per second");
    robot.firing.ring_rate_hz = o.rate_hz;
  }
  checkOutputDirectory(o.out, "--out");
  if (!o.bag.empty()) checkOutputFile(o.bag, "--bag");
  if (o.scan) return runScan(o, plant, robot);

  const auto noise = parseNumbers(o.odometry_noise, 4, "--odometry-noise");
  for (double a : noise) {
    if (a < 0.0) throw InputError("--odometry-noise: values must be >= 0");
  }
  const auto bias = parseNumbers(o.odometry_bias, 3, "--odometry-bias");
  if (!(bias[0] > -1.0) || !(bias[1] > -1.0)) throw InputError("--odometry-bias: the scale errors must be > -1 (a fraction: 0.02 is 2%)");
  const Trajectory trajectory =
      o.trajectory == "auto" ? planAutoTrajectory(plant, robot) : loadWaypointTrajectory(o.trajectory, plant, robot);
  SimulationOptions sim;
  sim.seed = o.seed;
  std::copy(noise.begin(), noise.end(), sim.odometry_noise.begin());
  sim.odometry_bias.rotation_scale = bias[0];
  sim.odometry_bias.translation_scale = bias[1];
  sim.odometry_bias.drift_rad_per_m = bias[2] * M_PI / 180.0;
  const double duration = trajectory.duration(robot.motion);
  std::cout << "simulate: " << plant.name << " with " << robot.name << " (" << robot.sonars.size() << " sonars), "
            << std::fixed << std::setprecision(1) << duration << " s of driving, "
            << trajectory.points.size() << " path points" << std::endl;
  const SimulatedRun run = simulateRun(plant, robot, trajectory, sim, [](double f) {
    std::cout << "  simulating: " << static_cast<int>(f * 100) << "%" << std::endl;
  });

  // Picture of the plant with the path.
  const auto [lo, hi] = plant.bounds();
  const double span = std::max(hi.x() - lo.x(), hi.y() - lo.y()) + 1.0;
  Canvas canvas(lo - Vec2(0.5, 0.5), hi + Vec2(0.5, 0.5) + Vec2(0.0, 0.5), 800.0 / span);
  drawPlant(canvas, plant);
  std::vector<Vec2> path;
  for (const auto& f : run.firings) path.emplace_back(f.true_pose.x, f.true_pose.y);
  canvas.polyline(path, cv::Scalar(0, 150, 0), 1);
  std::ostringstream title;
  title << plant.name << ": " << run.rings << " rings, " << std::fixed << std::setprecision(1) << duration << " s";
  canvas.textAt(cv::Point(6, 18), title.str(), cv::Scalar(0, 0, 0));

  makeDirectories(o.out);
  writeRunRawlog(o.out + "/run.rawlog", run, robot);
  writeRunSimplemap(o.out + "/run.simplemap", run, robot);
  writeTruthPath(o.out + "/truth_path.txt", run);
  writePng(o.out + "/run.png", canvas.image());
  std::cout << "wrote " << o.out << "/run.rawlog (" << run.firings.size() << " firings, " << run.rings
            << " rings), run.simplemap, truth_path.txt, run.png\n";
  if (!o.bag.empty()) {
    writeSimulatedBag(o.bag, o.driver, o.cloud_rate_hz, run, robot);
    std::cout << "wrote " << o.bag << " (" << o.driver << " driver's topics and frames)\n";
  }
}

}  // namespace

void addSimulateCommand(CLI::App& app, Action& action) {
  auto opts = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Simulate a sonar robot in a plant and write an MRPT rawlog with exact ground truth,\n"
      "or (--scan) a rotating single transducer at one pose, as in the seed paper's Figs. 2-4.");
  cmd->add_option("--plant", opts->plant, "Plant file (plant.yaml from 'sonar_nn plant')")->required();
  cmd->add_option("--robot", opts->robot, "Robot config (default: the shipped params/b21.yaml; a bare name such as p3dx.yaml: the shipped file)");
  cmd->add_option("--trajectory", opts->trajectory,
                  "'auto' (plan a collision-free path passing every wall) or a waypoint file ('x y [phi]' per line)")
      ->capture_default_str();
  cmd->add_option("--seed", opts->seed, "Random seed for range noise and odometry noise")->capture_default_str();
  cmd->add_option("--odometry-noise", opts->odometry_noise,
                  "a1,a2,a3,a4 of the odometry motion model (rot/rot, rot/trans, trans/trans, trans/rot)")
      ->capture_default_str();
  cmd->add_option("--odometry-bias", opts->odometry_bias,
                  "Systematic odometry error, after a differential drive's calibration (UMBmark), before the noise:\n"
                  "rotation scale, distance scale (fractions: 0.02 = odometry reads 2% more) and heading drift\n"
                  "(degrees per metre driven, left positive)")
      ->capture_default_str();
  cmd->add_option("--rate", opts->rate_hz, "Ring firing rate in Hz (default: the robot config's)");
  cmd->add_flag("--scan", opts->scan, "Rotating single transducer at --pose, 1 degree steps: scan.csv and scan.png");
  cmd->add_option("--pose", opts->pose, "With --scan: the transducer's position and start heading x,y,phi");
  cmd->add_option("--out", opts->out,
                  "Output directory: run.rawlog, run.simplemap, truth_path.txt, run.png (or scan.csv, scan.png)")
      ->required();
  CLI::Option* bag = cmd->add_option("--bag", opts->bag, "Also write the run as a ROS 1 bag, as --driver would have recorded it");
  cmd->add_option("--driver", opts->driver,
                  "The bag's convention: range (/sonar Range per sonar, /tf, /odom), rflex (/sonar_cloud_body PointCloud,\n"
                  "frames odom, base, body), rosaria (/RosAria/sonar PointCloud in frame sonar, /RosAria/pose)")
      ->capture_default_str()
      ->check(CLI::IsMember({"range", "rflex", "rosaria"}))
      ->needs(bag);
  cmd->add_option("--cloud-rate", opts->cloud_rate_hz, "Cloud drivers' publishing rate, Hz (rflex and RosAria: 10)")
      ->capture_default_str()
      ->needs(bag);
  cmd->callback([&action, opts] { action = [opts] { runSimulate(*opts); }; });
}

}  // namespace sonar_nn::cli
