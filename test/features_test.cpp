#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "sonar_nn_mapping/mapping/cone_model.h"
#include "sonar_nn_mapping/mapping/rsl_model.h"
#include "sonar_nn_mapping/nn/features.h"
#include "sonar_nn_mapping/eval/local_map_quality.h"
#include "sonar_nn_mapping/nn/training.h"
#include "sonar_nn_mapping/sensor/robot_config.h"

namespace sonar_nn {
namespace {

const std::string kParams = std::string(SONAR_NN_SOURCE_DIR) + "/params/";
constexpr double kDeg = M_PI / 180.0;

TEST(Features, MirroredEncodingPutsNearestSensorFirstWithOffsetInHalfSpacing) {
  const RobotConfig b21 = loadRobotConfig(kParams + "b21.yaml");
  for (double bearing_deg = -180; bearing_deg < 180; bearing_deg += 1.3) {
    const Vec2 p = 1.1 * Vec2(std::cos(bearing_deg * kDeg), std::sin(bearing_deg * kDeg));
    const PointFeatures f = describePoint(p, b21.sonars, FeatureEncoding::kMirrored);
    EXPECT_NEAR(f.rho_m, 1.1, 1e-12);
    EXPECT_GE(f.angles_rad[0], 0.0);
    EXPECT_LE(f.angles_rad[0], 7.5 * kDeg + 1e-12);
    // The rest follow at one spacing: second nearest on the point's side, then the others.
    EXPECT_NEAR(f.angles_rad[1], f.angles_rad[0] - 15 * kDeg, 1e-9);
    EXPECT_NEAR(f.angles_rad[2], f.angles_rad[0] + 15 * kDeg, 1e-9);
    EXPECT_NEAR(f.angles_rad[3], f.angles_rad[0] - 30 * kDeg, 1e-9);
  }
}

TEST(Features, MirrorImagePointsGetIdenticalInputs) {
  const RobotConfig b21 = loadRobotConfig(kParams + "b21.yaml");
  // Points at +5 and -5 degrees of sonar 0's axis: mirror images about it.
  const PointFeatures a = describePoint(Vec2(1.0 * std::cos(5 * kDeg), std::sin(5 * kDeg)), b21.sonars, FeatureEncoding::kMirrored);
  const PointFeatures b = describePoint(Vec2(1.0 * std::cos(5 * kDeg), -std::sin(5 * kDeg)), b21.sonars, FeatureEncoding::kMirrored);
  EXPECT_EQ(a.sensors[0], 0);
  EXPECT_EQ(b.sensors[0], 0);
  EXPECT_EQ(a.sensors[1], 1);
  EXPECT_EQ(b.sensors[1], 23);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(a.angles_rad[k], b.angles_rad[k], 1e-12);
  // The ordered encoding keeps the sign and the counter-clockwise order instead.
  const PointFeatures c = describePoint(Vec2(1.0 * std::cos(5 * kDeg), -std::sin(5 * kDeg)), b21.sonars, FeatureEncoding::kSignedOrder);
  // The point is 5 degrees clockwise of sonar 0: the nearest four axes are sonars 22, 23, 0
  // and 1 in counter-clockwise order, and the signed angles step down by 15 degrees.
  const std::array<int, 4> ccw{22, 23, 0, 1};
  const std::array<double, 4> expected_deg{25.0, 10.0, -5.0, -20.0};
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(c.sensors[k], ccw[k]) << "slot " << k;
    EXPECT_NEAR(c.angles_rad[k], expected_deg[k] * kDeg, 1e-9) << "slot " << k;
  }
}

TEST(Rocauc, MatchesHandComputedValues) {
  EXPECT_DOUBLE_EQ(rocAuc({0.9, 0.8}, {0.1, 0.2}), 1.0);
  EXPECT_DOUBLE_EQ(rocAuc({0.1}, {0.9}), 0.0);
  EXPECT_DOUBLE_EQ(rocAuc({0.5, 0.5}, {0.5}), 0.5);
  EXPECT_DOUBLE_EQ(rocAuc({0.3, 0.7}, {0.5}), 0.5);  // one pair right, one wrong
}

TEST(ConeModel, FreeBeforeTheReadingOccupiedAtItNothingBeyond) {
  const RobotConfig b21 = loadRobotConfig(kParams + "b21.yaml");
  const ConeInverseModel cone(b21);
  SonarRing ring;
  ring.range_m.assign(24, b21.range.max_m);
  ring.range_m[0] = 1.0;  // sonar 0 (looking along +x, mounted at x = 0.26) hears a wall at 1.0 m
  LocalMap map;
  cone.fillLocalMap(ring, map);
  const LocalMapGeometry& g = map.geometry;
  auto at = [&](double x) { return map.p_occ[g.index(static_cast<int>(std::floor(x / g.cell_m + 12)), 12)]; };
  EXPECT_DOUBLE_EQ(at(0.26 + 0.5), 0.3);   // free on the way
  EXPECT_DOUBLE_EQ(at(0.26 + 1.0), 0.7);   // occupied at the reading
  // Beyond the reading along sonar 0's axis the model says nothing: the last cell of the
  // row (centre x = 1.38 m, 1.12 m from the transducer) stays at the prior.
  ASSERT_LT(static_cast<int>(std::floor(1.41 / g.cell_m + 12)), g.cells);
  EXPECT_DOUBLE_EQ(at(1.41), 0.5);
  // Max-range readings carve free space to the edge of the map: the classic failure.
  EXPECT_DOUBLE_EQ(map.p_occ[g.index(12, 23)], 0.3);
}

TEST(RangeSensorLayerModel, FreeBeforeAPeakAtTheReadingNothingBeyondAndNoEchoIgnored) {
  const RobotConfig b21 = loadRobotConfig(kParams + "b21.yaml");
  const RangeSensorLayerModel rsl(b21);
  SonarRing ring;
  ring.range_m.assign(24, b21.range.max_m);
  ring.range_m[0] = 1.0;  // sonar 0 (along +x from x = 0.26) hears a wall at 1.0 m
  LocalMap map;
  rsl.fillLocalMap(ring, map);
  const LocalMapGeometry& g = map.geometry;
  auto at = [&](double x, int row = 12) { return map.p_occ[g.index(static_cast<int>(std::floor(x / g.cell_m + 12)), row)]; };
  EXPECT_LT(at(0.26 + 0.5), 0.5);   // free on the way
  EXPECT_GT(at(0.26 + 1.0), 0.5);   // a peak at the reading
  EXPECT_DOUBLE_EQ(at(1.41), 0.5);  // beyond it, nothing
  // The layer's default: a no-echo reading changes nothing (here sonar 6, looking along +y).
  EXPECT_DOUBLE_EQ(map.p_occ[g.index(12, 23)], 0.5);
}

}  // namespace
}  // namespace sonar_nn
