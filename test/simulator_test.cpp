#include <gtest/gtest.h>

#include <mrpt/maps/CSimpleMap.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationRange.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "cli.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/io/rawlog.h"
#include "sonar_nn_mapping/sim/simulator.h"
#include "sonar_nn_mapping/world/plant_io.h"
#include "sonar_nn_mapping/world/presets.h"
#include "test_util.h"

namespace sonar_nn {
namespace {

const std::string kParams = std::string(SONAR_NN_SOURCE_DIR) + "/params/";

RobotConfig b21() { return loadRobotConfig(kParams + "b21.yaml"); }

TEST(AutoTrajectory, NeverCollidesAndPassesNearTheWalls) {
  const RobotConfig robot = b21();
  std::vector<Plant> plants;
  for (const auto& p : listPresets()) plants.push_back(makePreset(p.name));
  for (std::uint64_t seed = 0; seed < 5; ++seed) plants.push_back(makeRandomPlant(seed, SurfaceMix::kMixed));
  for (const auto& plant : plants) {
    SCOPED_TRACE(plant.name);
    const Trajectory t = planAutoTrajectory(plant, robot);
    const double clearance = minimumClearance(t, plant);
    const double coverage = wallCoverage(t, plant, 1.4);
    std::printf("[ figures  ] %-18s clearance %.3f m (robot radius %.3f), wall length within 1.4 m: %.1f%%, %.0f s\n",
                plant.name.c_str(), clearance, robot.robot_radius_m, 100 * coverage, t.duration(robot.motion));
    EXPECT_GE(clearance, robot.robot_radius_m);
    EXPECT_GE(coverage, 0.90);
    // Every pose the simulator will use lies on the path: check them too.
    for (double time = 0; time < t.duration(robot.motion); time += 0.25) {
      const Pose2 p = t.poseAt(time, robot.motion);
      ASSERT_GE(distanceToNearestSurface(plant, Vec2(p.x, p.y)), robot.robot_radius_m);
      ASSERT_FALSE(insideObstacle(plant, Vec2(p.x, p.y)));
    }
  }
}

// Share of readings that are specular failures (> 1.2 x the axis distance, or no echo) among
// sonars that meet their first surface at high incidence (> 30 degrees), over the run.
struct PhysicsFigures {
  double specular_share = 0;   // high incidence: > 1.2 axis or max range
  double within_noise = 0;     // all readings: |r - axis| <= 3 sigma + 2 cm
  double too_long = 0;         // all readings: r > axis + 3 sigma + 2 cm
  double within_beam = 0;      // all readings: within noise of the nearest surface in the main lobe
  size_t high_incidence = 0;
};

PhysicsFigures measure(const Plant& plant, const RobotConfig& robot) {
  const Trajectory t = planAutoTrajectory(plant, robot);
  const SimulatedRun run = simulateRun(plant, robot, t, SimulationOptions{});
  const SonarModel model(plant, robot.beam, robot.range);
  const RayCaster caster(plant);
  PhysicsFigures f;
  size_t n = 0, spec = 0, within = 0, longer = 0, beam = 0;
  for (const auto& firing : run.firings) {
    for (const auto& r : firing.readings) {
      const Pose2 s = sonarWorldPose(firing.true_pose, robot.sonars[r.sonar_index]);
      const Vec2 pos(s.x, s.y), dir(std::cos(s.phi), std::sin(s.phi));
      const auto hit = caster.cast(pos, dir, robot.range.max_m);
      if (!hit) continue;
      ++n;
      const double axis = hit->distance_m;
      const double tol = 3 * (robot.range.noise_sd_m + robot.range.noise_fraction * axis) + 0.02;
      within += std::abs(r.range_m - axis) <= tol;
      longer += r.range_m > axis + tol;
      const double nearest = model.nearestInBeam(pos, s.phi);
      beam += std::abs(r.range_m - nearest) <= 3 * (robot.range.noise_sd_m + robot.range.noise_fraction * nearest) + 0.02;
      if (hit->incidence_rad > 30.0 * M_PI / 180) {
        ++f.high_incidence;
        spec += r.range_m > 1.2 * axis || r.range_m >= robot.range.max_m;
      }
    }
  }
  f.specular_share = static_cast<double>(spec) / f.high_incidence;
  f.within_noise = static_cast<double>(within) / n;
  f.too_long = static_cast<double>(longer) / n;
  f.within_beam = static_cast<double>(beam) / n;
  return f;
}

TEST(SonarPhysics, SmoothWallsMirrorRoughWallsDoNot) {
  const RobotConfig robot = b21();
  const PhysicsFigures smooth = measure(makePreset("plant2"), robot);
  const PhysicsFigures rough = measure(makePreset("plant3"), robot);
  std::printf("[ figures  ] plant2 (smooth): %.1f%% of %zu high-incidence readings > 1.2x axis or max; %.1f%% of all within noise of the axis distance, %.1f%% of the nearest surface in the beam, %.1f%% longer than the axis distance\n",
              100 * smooth.specular_share, smooth.high_incidence, 100 * smooth.within_noise, 100 * smooth.within_beam, 100 * smooth.too_long);
  std::printf("[ figures  ] plant3 (rough):  %.1f%% of %zu high-incidence readings > 1.2x axis or max; %.1f%% of all within noise of the axis distance, %.1f%% of the nearest surface in the beam, %.1f%% longer than the axis distance\n",
              100 * rough.specular_share, rough.high_incidence, 100 * rough.within_noise, 100 * rough.within_beam, 100 * rough.too_long);
  EXPECT_GT(smooth.specular_share, 0.4);
  EXPECT_LT(rough.specular_share, 0.05);
  EXPECT_LT(rough.too_long, 0.05) << "rough walls: readings are not longer than the truth";
  // A rough wall answers from the nearest point in the beam (at high incidence nearer than
  // the axis distance); a smooth one does so only near normal incidence.
  EXPECT_GT(rough.within_beam, 0.9);
  EXPECT_LT(smooth.within_beam, rough.within_beam - 0.2);
  EXPECT_GT(smooth.too_long, 0.3);
}

TEST(Simulator, RawlogReadsBackAndMrptToolsAcceptIt) {
  const Plant plant = makePreset("corridor1");
  const RobotConfig robot = b21();
  Trajectory t{{Vec2(0.7, 0.9), Vec2(3.0, 0.9)}, 0.0};
  const SimulatedRun run = simulateRun(plant, robot, t, SimulationOptions{});
  ASSERT_EQ(run.firings.size(), run.rings * 6);
  const std::string dir = test::scratchDir("rawlog");
  writeRunRawlog(dir + "/run.rawlog", run, robot);
  writeRunSimplemap(dir + "/run.simplemap", run, robot);
  writeTruthPath(dir + "/truth_path.txt", run);

  const auto obs = readRawlog(dir + "/run.rawlog");
  ASSERT_EQ(obs.size(), 2 * run.firings.size());
  for (size_t i = 0; i < run.firings.size(); ++i) {
    const auto odo = std::dynamic_pointer_cast<mrpt::obs::CObservationOdometry>(obs[2 * i]);
    const auto rng = std::dynamic_pointer_cast<mrpt::obs::CObservationRange>(obs[2 * i + 1]);
    ASSERT_TRUE(odo && rng);
    EXPECT_NEAR(odo->odometry.x(), run.firings[i].odometry.x, 1e-9);
    ASSERT_EQ(rng->sensedData.size(), run.firings[i].readings.size());
    for (size_t k = 0; k < rng->sensedData.size(); ++k) {
      EXPECT_NEAR(rng->sensedData[k].sensedDistance, run.firings[i].readings[k].range_m, 1e-5);
      EXPECT_EQ(rng->sensedData[k].sensorID, run.firings[i].readings[k].sensor_id);
    }
  }
  // MRPT's own tool reads it.
  const std::string info = dir + "/info.txt";
  ASSERT_EQ(std::system(("rawlog-edit --info -i " + dir + "/run.rawlog > " + info + " 2>&1").c_str()), 0);
  const std::string text = readTextFile(info);
  EXPECT_NE(text.find("Overall number of objects         : " + std::to_string(obs.size())), std::string::npos) << text;
  EXPECT_NE(text.find("Observations format               : Yes"), std::string::npos) << text;
  // The simplemap loads in MRPT with one frame per firing.
  mrpt::maps::CSimpleMap sm;
  ASSERT_TRUE(sm.loadFromFile(dir + "/run.simplemap"));
  EXPECT_EQ(sm.size(), run.firings.size());
}

TEST(Simulator, DeterministicPerSeedAndOdometryNoiseIsSeparate) {
  const Plant plant = makePreset("plant1");
  const RobotConfig robot = b21();
  Trajectory t{{Vec2(1.2, 1.2), Vec2(3.6, 1.2)}, 0.0};
  SimulationOptions a;
  a.seed = 5;
  const SimulatedRun r1 = simulateRun(plant, robot, t, a), r2 = simulateRun(plant, robot, t, a);
  ASSERT_EQ(r1.firings.size(), r2.firings.size());
  for (size_t i = 0; i < r1.firings.size(); ++i) {
    for (size_t k = 0; k < r1.firings[i].readings.size(); ++k) {
      ASSERT_EQ(r1.firings[i].readings[k].range_m, r2.firings[i].readings[k].range_m);
    }
    ASSERT_EQ(r1.firings[i].odometry.x, r1.firings[i].true_pose.x) << "no odometry noise by default";
  }
  SimulationOptions noisy = a;
  noisy.odometry_noise = {0.05, 0.05, 0.05, 0.05};
  const SimulatedRun r3 = simulateRun(plant, robot, t, noisy);
  const Pose2 end_true = r3.firings.back().true_pose, end_odo = r3.firings.back().odometry;
  EXPECT_GT(std::hypot(end_true.x - end_odo.x, end_true.y - end_odo.y), 1e-4);
  EXPECT_EQ(r3.firings.back().true_pose.x, r1.firings.back().true_pose.x);
}

TEST(Simulator, OdometryBiasIsSystematic) {
  const Plant plant = makePreset("plant1");
  const RobotConfig robot = b21();
  // Out 2.4 m along x, a turn of 90 degrees to the left, 1.2 m along y.
  Trajectory t{{Vec2(1.2, 1.2), Vec2(3.6, 1.2), Vec2(3.6, 2.4)}, 0.0};
  SimulationOptions o;
  o.odometry_bias.rotation_scale = 0.02;
  o.odometry_bias.translation_scale = -0.01;
  o.odometry_bias.drift_rad_per_m = 0.5 * M_PI / 180.0;
  const SimulatedRun biased = simulateRun(plant, robot, t, o);
  // The last firing of the first leg, and the end.
  size_t k = 0;
  while (k + 1 < biased.firings.size() && biased.firings[k + 1].true_pose.x < 3.6 - 1e-9) ++k;
  const double driven = biased.firings[k].true_pose.x - 1.2;
  ASSERT_GT(driven, 2.2);
  const Pose2 leg = biased.firings[k].odometry;
  EXPECT_NEAR(std::hypot(leg.x - 1.2, leg.y - 1.2), 0.99 * driven, 1e-3) << "distance 1% short";
  EXPECT_NEAR(leg.phi * 180.0 / M_PI, 0.5 * driven, 1e-3) << "half a degree gained per metre";
  EXPECT_GT(leg.y, 1.2 + 0.01) << "the drift curves the leg to the left";
  const Pose2 end = biased.firings.back().odometry;
  EXPECT_NEAR(end.phi * 180.0 / M_PI, 0.5 * 3.6 + 1.02 * 90.0, 0.05) << "the turn 2% long, 3.6 m of drift";
  // Only odometry changes, and the same way for every seed.
  SimulationOptions other = o;
  other.seed = o.seed + 1;
  const SimulatedRun again = simulateRun(plant, robot, t, other);
  ASSERT_EQ(again.firings.size(), biased.firings.size());
  EXPECT_DOUBLE_EQ(again.firings.back().odometry.phi, end.phi);
  EXPECT_EQ(biased.firings.back().true_pose.x, simulateRun(plant, robot, t, SimulationOptions{}).firings.back().true_pose.x);
}

TEST(SimulateCli, WritesRunFilesAndScans) {
  const std::string dir = test::scratchDir("simcli");
  ASSERT_EQ(cli::run({"plant", "--preset", "corridor1", "--out", dir + "/c1"}), 0);
  std::ofstream(dir + "/path.txt") << "# a short drive\n0.7 0.9 0\n2.5 0.9\n";
  ASSERT_EQ(cli::run({"simulate", "--plant", dir + "/c1/plant.yaml", "--robot", kParams + "b21.yaml", "--trajectory",
                      dir + "/path.txt", "--out", dir + "/run"}),
            0);
  for (const char* f : {"run.rawlog", "run.simplemap", "truth_path.txt", "run.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/run/" + f)) << f;
  }
  ASSERT_EQ(cli::run({"simulate", "--scan", "--plant", dir + "/c1/plant.yaml", "--pose", "3,0.9,0", "--out", dir + "/scan"}), 0);
  const std::string csv = readTextFile(dir + "/scan/scan.csv");
  EXPECT_EQ(csv.rfind("angle_deg,range_m,axis_distance_m\n", 0), 0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 361);
  EXPECT_TRUE(std::filesystem::exists(dir + "/scan/scan.png"));
}

TEST(SimulateCli, BadInputExitsTwoAndWritesNothing) {
  const std::string dir = test::scratchDir("simbad");
  ASSERT_EQ(cli::run({"plant", "--preset", "plant2", "--out", dir + "/p"}), 0);
  const std::string plant = dir + "/p/plant.yaml";
  std::ofstream(dir + "/bad_plant.yaml") << "name: x\nwalls: [{from: [0, 0], to: [0, 0]}]\n";
  std::ofstream(dir + "/bad_robot.yaml") << "name: r\nrobot_radius: -1\n";
  std::ofstream(dir + "/wall_path.txt") << "1 1\n0.0 2.0\n";  // the second waypoint is on the west wall
  std::ofstream(dir + "/garbage_path.txt") << "1 1\n2 x\n";
  const std::vector<std::vector<std::string>> bad = {
      {"simulate", "--plant", dir + "/bad_plant.yaml", "--out", dir + "/o1"},
      {"simulate", "--plant", plant, "--robot", dir + "/bad_robot.yaml", "--out", dir + "/o2"},
      {"simulate", "--plant", plant, "--trajectory", dir + "/wall_path.txt", "--out", dir + "/o3"},
      {"simulate", "--plant", plant, "--rate", "-2", "--out", dir + "/o4"},
      {"simulate", "--plant", plant, "--trajectory", dir + "/garbage_path.txt", "--out", dir + "/o5"},
      {"simulate", "--plant", plant, "--odometry-noise", "0.1,0.1", "--out", dir + "/o6"},
      {"simulate", "--plant", plant, "--scan", "--out", dir + "/o7"},
      {"simulate", "--plant", plant, "--odometry-bias", "0.01,0.01", "--out", dir + "/o8"},
      {"simulate", "--plant", plant, "--odometry-bias", "-1,0,0", "--out", dir + "/o9"},
  };
  int k = 1;
  for (const auto& args : bad) {
    SCOPED_TRACE(args[2] + " " + args[3]);
    EXPECT_EQ(cli::run(args), 2);
    EXPECT_TRUE(test::isEmptyOrMissing(dir + "/o" + std::to_string(k++)));
  }
}

}  // namespace
}  // namespace sonar_nn
