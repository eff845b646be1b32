#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "msg_conversion.h"
#include "sonar_nn_mapping/mapping/sonar_grid_map.h"

namespace sonar_nn::ros_bridge {
namespace {

const std::string kParams = std::string(SONAR_NN_SOURCE_DIR) + "/params/";

TEST(RangeConversion, FollowsRep117) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  EXPECT_EQ(interpretRange(kInf, 0.15, 6.0).kind, RangeKind::kNoEcho);
  EXPECT_DOUBLE_EQ(interpretRange(kInf, 0.15, 6.0).range_m, 6.0);
  EXPECT_EQ(interpretRange(-kInf, 0.15, 6.0).kind, RangeKind::kTooClose);
  EXPECT_DOUBLE_EQ(interpretRange(-kInf, 0.15, 6.0).range_m, 0.15);
  EXPECT_EQ(interpretRange(std::nanf(""), 0.15, 6.0).kind, RangeKind::kInvalid);
  EXPECT_EQ(interpretRange(-0.5f, 0.15, 6.0).kind, RangeKind::kInvalid);
  EXPECT_EQ(interpretRange(2.5f, 0.15, 6.0).kind, RangeKind::kEcho);
  EXPECT_FLOAT_EQ(static_cast<float>(interpretRange(2.5f, 0.15, 6.0).range_m), 2.5f);
  EXPECT_EQ(interpretRange(7.0f, 0.15, 6.0).kind, RangeKind::kNoEcho);
  EXPECT_EQ(interpretRange(0.1f, 0.15, 6.0).kind, RangeKind::kTooClose);
}

TEST(FrameIds, NameOrMountPoseIdentifiesTheSonar) {
  const RobotConfig b21 = loadRobotConfig(kParams + "b21.yaml");
  EXPECT_EQ(sonarIndexFromFrameId("sonar_7", b21), 7);
  EXPECT_EQ(sonarIndexFromFrameId("base_sonar23", b21), 23);
  EXPECT_EQ(sonarIndexFromFrameId("sonar_24", b21), -1);
  EXPECT_EQ(sonarIndexFromFrameId("laser", b21), -1);
  const double a = 5 * 15.0 * M_PI / 180;
  EXPECT_EQ(sonarIndexFromMountPose(0.26 * std::cos(a), 0.26 * std::sin(a), a, b21), 5);
  EXPECT_EQ(sonarIndexFromMountPose(0.0, 0.0, 0.0, b21), -1);
}

TEST(RflexCloud, RecoversIndicesAndTreatsMissingSonarsAsNoEcho) {
  RflexRing ring;  // 24 sonars, 0.26 m, 15 degree steps from 0
  sensor_msgs::PointCloud cloud;
  cloud.header.frame_id = "body";
  auto add = [&](int index, double range) {
    const double a = ring.start_angle_rad + index * ring.increment_rad;
    geometry_msgs::Point32 p;
    p.x = static_cast<float>((ring.ring_radius_m + range) * std::cos(a));
    p.y = static_cast<float>((ring.ring_radius_m + range) * std::sin(a));
    cloud.points.push_back(p);
  };
  add(0, 1.0);
  add(5, 0.4);
  add(23, 1.9);
  add(12, 0.75);
  geometry_msgs::Point32 off;  // 7 degrees off sonar 0's bearing: not a sonar point
  off.x = static_cast<float>(std::cos(0.12));
  off.y = static_cast<float>(std::sin(0.12));
  cloud.points.push_back(off);
  size_t rejected = 0;
  const auto readings = fromRflexCloud(cloud, ring, 2.0, &rejected);
  ASSERT_EQ(readings.size(), 24u);
  EXPECT_EQ(rejected, 1u);
  EXPECT_NEAR(readings[0].range_m, 1.0, 1e-5);
  EXPECT_NEAR(readings[5].range_m, 0.4, 1e-5);
  EXPECT_NEAR(readings[12].range_m, 0.75, 1e-5);
  EXPECT_NEAR(readings[23].range_m, 1.9, 1e-5);
  int echoes = 0;
  for (const auto& r : readings) {
    EXPECT_EQ(r.index, &r - readings.data());
    echoes += r.echo;
    if (!r.echo) {
      EXPECT_DOUBLE_EQ(r.range_m, 2.0);
    }
  }
  EXPECT_EQ(echoes, 4);
}

TEST(GridConversion, ProbabilitiesAndUnknown) {
  SonarGridMap grid(-1, 1, -2, 2, 0.1f);
  grid.fuseOccupancy(3, 4, 0.95);
  grid.fuseOccupancy(6, 7, 0.05);
  grid.flushToCells();
  nav_msgs::OccupancyGrid g;
  toOccupancyGrid(grid, "odom", g);
  EXPECT_EQ(g.header.frame_id, "odom");
  EXPECT_EQ(g.info.width, 20u);
  EXPECT_EQ(g.info.height, 40u);
  EXPECT_FLOAT_EQ(g.info.origin.position.y, -2.0f);
  EXPECT_GE(g.data[4 * 20 + 3], 90);
  EXPECT_LE(g.data[7 * 20 + 6], 10);
  EXPECT_EQ(g.data[0], -1);
  LocalMap local;
  local.p_occ[local.geometry.index(20, 12)] = 0.9;
  localMapToOccupancyGrid(local, "base_link", g);
  EXPECT_EQ(g.info.width, 24u);
  EXPECT_FLOAT_EQ(g.info.origin.position.x, -1.44f);
  EXPECT_EQ(g.data[12 * 24 + 20], 90);
}

}  // namespace
}  // namespace sonar_nn::ros_bridge
