#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>

#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/sensor/robot_config.h"

namespace sonar_nn {
namespace {

const std::string kParams = std::string(SONAR_NN_SOURCE_DIR) + "/params/";

TEST(RobotConfig, B21IsA24RingAt15Degrees) {
  const RobotConfig b21 = loadRobotConfig(kParams + "b21.yaml");
  ASSERT_EQ(b21.sonars.size(), 24u);
  for (size_t i = 0; i < 24; ++i) {
    EXPECT_NEAR(b21.sonars[i].yaw_rad, i * 15.0 * M_PI / 180, 1e-12);
    EXPECT_NEAR(std::hypot(b21.sonars[i].x_m, b21.sonars[i].y_m), 0.26, 1e-12);
  }
  ASSERT_EQ(b21.firing.banks.size(), 6u);
  std::set<int> fired;
  for (const auto& bank : b21.firing.banks) fired.insert(bank.begin(), bank.end());
  EXPECT_EQ(fired.size(), 24u) << "every sonar fires once per ring";
  EXPECT_DOUBLE_EQ(b21.firing.ring_rate_hz, 4.0);
  EXPECT_LT(b21.range.min_m, b21.range.max_m);
  // A round robot: the body covers its whole footprint.
  EXPECT_DOUBLE_EQ(b21.clearingRadius(), b21.robot_radius_m);
}

// The P3-DX is a box: the circle its body covers at any heading is smaller than the one
// that covers the body.
TEST(RobotConfig, P3dxClearsLessThanItsFootprint) {
  for (const char* file : {"p3dx.yaml", "p3dx_front.yaml"}) {
    const RobotConfig p = loadRobotConfig(kParams + file);
    EXPECT_DOUBLE_EQ(p.clearingRadius(), 0.21) << file;
    EXPECT_LT(p.clearingRadius(), p.robot_radius_m) << file;
  }
}

// A full ring looks along every bearing; the P3-DX's two arrays along most (gaps between their
// widely spaced side sonars); its front array along about half.
TEST(RobotConfig, BearingCoverageOfRingsAndArrays) {
  EXPECT_DOUBLE_EQ(bearingCoverage(loadRobotConfig(kParams + "b21.yaml")), 1.0);
  const double both = bearingCoverage(loadRobotConfig(kParams + "p3dx.yaml"));
  const double front = bearingCoverage(loadRobotConfig(kParams + "p3dx_front.yaml"));
  std::printf("[ figures  ] bearings covered: p3dx %.3f, p3dx_front %.3f\n", both, front);
  EXPECT_GT(both, 0.75);
  EXPECT_LT(both, 1.0);
  EXPECT_GT(front, 0.4);
  EXPECT_LT(front, 0.6);
  RobotConfig none = loadRobotConfig(kParams + "b21.yaml");
  none.sonars.clear();
  EXPECT_DOUBLE_EQ(bearingCoverage(none), 0.0);
}

TEST(RobotConfig, PioneerIsNotARing) {
  const RobotConfig p = loadRobotConfig(kParams + "pioneer16.yaml");
  ASSERT_EQ(p.sonars.size(), 16u);
  std::set<double> radii;
  for (const auto& s : p.sonars) radii.insert(std::round(std::hypot(s.x_m, s.y_m) * 1000));
  EXPECT_GT(radii.size(), 2u);
}

TEST(RobotConfig, BadConfigsAreRefusedNamingTheField) {
  const std::string good = readTextFile(kParams + "b21.yaml");
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };
  const struct {
    std::string yaml;
    std::string fragment;
  } cases[] = {
      {replaced("robot_radius: 0.265", "robot_radiu: 0.265"), "unknown key 'robot_radiu'"},
      {replaced("robot_radius: 0.265", "robot_radius: 0.265\nclearing_radius: 0.3"), "clearing_radius: must not exceed robot_radius"},
      {replaced("robot_radius: 0.265", "robot_radius: 0.265\nclearing_radius: 0"), "clearing_radius: must be > 0"},
      {replaced("  main_lobe_half_angle_deg: 12.5", "  main_lobe_half_angle_deg: 0"), "beam.main_lobe_half_angle_deg: must be > 0"},
      {replaced("  min: 0.15", "  min: 7.0"), "range.min: must be less than range.max"},
      {replaced("  max_bounces: 3", "  max_bounces: three"), "beam.max_bounces: 'three' is not a number"},
      {replaced("  ring_rate_hz: 4.0", "  ring_rate_hz: -4.0"), "firing.ring_rate_hz: must be > 0"},
      {replaced("beam:\n", "beams:\n"), "unknown key 'beams'"},
      {replaced("  noise_fraction: 0.01", "  # noise_fraction left out"), "range: missing required key 'noise_fraction'"},
      {"name: x\nrobot_radius: 0.2\nsensors:\n  - {id: 1, x: 0, y: 0, yaw_deg: 0}\n  - {id: 1, x: 0, y: 0, yaw_deg: 90}\n"
       "beam: {main_lobe_half_angle_deg: 10, plane_visibility_deg: 10, corner_visibility_deg: 20, edge_visibility_deg: 5,"
       " diffuse_max_incidence_deg: 60, max_bounces: 2}\nrange: {min: 0.1, max: 5}\nfiring: {bank_count: 1, ring_rate_hz: 4}\n",
       "sensors[1].id: sensor id 1 is used twice"},
      {"name: x\nrobot_radius: 0.2\n", "missing required key 'ring' or 'sensors'"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.fragment);
    try {
      parseRobotConfig(c.yaml, "robot.yaml");
      ADD_FAILURE() << "accepted a bad robot config";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.fragment), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("robot.yaml", 0), 0u) << e.what();
    }
  }
}

}  // namespace
}  // namespace sonar_nn
