#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "cli.h"
#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/mapping/mlp_model.h"
#include "sonar_nn_mapping/nn/features.h"
#include "sonar_nn_mapping/nn/training.h"
#include "sonar_nn_mapping/world/presets.h"
#include "sonar_nn_mapping/sensor/sonar_model.h"
#include "sonar_nn_mapping/sim/simulator.h"
#include "test_util.h"

namespace sonar_nn {
namespace {

const std::string kParams = std::string(SONAR_NN_SOURCE_DIR) + "/params/";

// The robot at the origin facing +x, a wall across its path at x = 1 m.
LocalMap viewOfWall(const MlpInverseModel& model, const RobotConfig& robot, double roughness) {
  Plant p;
  p.walls.push_back(Wall{Vec2(1.0, -3.0), Vec2(1.0, 3.0), Surface{roughness}});
  const SonarModel sonar(p, robot.beam, robot.range);
  SonarRing ring;
  std::mt19937_64 rng(1);
  for (const auto& m : robot.sonars) {
    const Pose2 s = sonarWorldPose(Pose2{}, m);
    ring.range_m.push_back(sonar.reading(Vec2(s.x, s.y), s.phi, rng));
  }
  LocalMap map;
  model.fillLocalMap(ring, map);
  return map;
}

TEST(ShippedModel, LoadsAndGivesSensibleOutputsInFrontOfARoughWall) {
  const RobotConfig b21 = loadRobotConfig(kParams + "b21.yaml");
  const MlpInverseModel model(loadSensorNet(kParams + "b21_mlp.yaml"), b21);
  const LocalMap map = viewOfWall(model, b21, 1.0);
  const LocalMapGeometry& g = map.geometry;
  // Cell i = 20 spans x in [0.96, 1.08]: the wall's cell. Cells 15 and 16 (x 0.36-0.60) are
  // half way to it. Rows 11 and 12 straddle the robot's axis.
  for (int j : {11, 12}) {
    const double at_wall = map.p_occ[g.index(20, j)];
    const double half_way = std::max(map.p_occ[g.index(15, j)], map.p_occ[g.index(16, j)]);
    std::printf("[ figures  ] row %d: P(occ) at the wall %.3f, half way %.3f\n", j, at_wall, half_way);
    EXPECT_GT(at_wall, 0.8);
    EXPECT_LT(half_way, 0.2);
  }
}

// The mapper runs the network in single precision; training and the saved weights are in
// double. Both must agree on real rings.
TEST(ShippedModel, SinglePrecisionInferenceMatchesTheDoubleNetwork) {
  const RobotConfig b21 = loadRobotConfig(kParams + "b21.yaml");
  const SensorNet net = loadSensorNet(kParams + "b21_mlp.yaml");
  const MlpInverseModel model(net, b21);
  const LocalMapGeometry& g = model.geometry();
  const auto views = sampleViews(makeRandomPlant(7, SurfaceMix::kMixed), b21, g, 10, 77);
  ASSERT_EQ(views.size(), 10u);
  double worst = 0.0;
  size_t cells = 0;
  LocalMap local(g);
  for (const auto& v : views) {
    model.fillLocalMap(v.ring, local);
    Eigen::MatrixXd inputs(kFeatureCount, g.count());
    std::vector<int> index;
    for (int j = 0; j < g.cells; ++j)
      for (int i = 0; i < g.cells; ++i) {
        if (g.isFootprint(i, j)) continue;
        auto col = inputs.col(static_cast<Eigen::Index>(index.size()));
        writeFeatures(describePoint(g.cellCentre(i, j), b21.sonars, net.encoding), v.ring.range_m, col);
        index.push_back(g.index(i, j));
      }
    const Eigen::Index n = static_cast<Eigen::Index>(index.size());
    Eigen::MatrixXd scaled = (inputs.leftCols(n).colwise() - net.input_mean).array().colwise() / net.input_scale.array();
    Eigen::RowVectorXd p(n);
    net.net.forward(scaled, p);
    // The model's output dead zone, applied to the double network's output.
    const double dz = net.output_dead_zone;
    for (Eigen::Index c = 0; c < n; ++c) {
      const double d = std::abs(p(c) - 0.5);
      const double expected = d <= dz ? 0.5 : (p(c) > 0.5 ? p(c) - dz : p(c) + dz);
      worst = std::max(worst, std::abs(expected - local.p_occ[index[c]]));
      if (d <= dz - 1e-3) {
        EXPECT_EQ(local.p_occ[index[c]], 0.5);
      }
    }
    cells += static_cast<size_t>(n);
  }
  std::printf("[ figures  ] float vs double network (dead zone %.2f) over %zu cells: max |dP| %.2e\n", net.output_dead_zone, cells, worst);
  EXPECT_GT(net.output_dead_zone, 0.0);
  EXPECT_LT(worst, 1e-4);
}

TEST(Training, ShortTrainingLearnsAndBeatsChance) {
  const RobotConfig b21 = loadRobotConfig(kParams + "b21.yaml");
  TrainingOptions o;
  o.train_plants = 4;
  o.validation_plants = 2;
  o.views_per_plant = 6;
  o.epochs = 3;
  o.hidden = {8, 8};
  std::vector<EpochReport> reports;
  const SensorNet model = trainSensorNet(b21, o, {}, [&](const EpochReport& r) { reports.push_back(r); });
  ASSERT_EQ(reports.size(), 3u);
  EXPECT_LT(reports.back().validation_loss, reports.front().validation_loss + 1e-9);
  EXPECT_GT(reports.back().validation_accuracy, 0.6);
  EXPECT_EQ(model.net.sizes(), (std::vector<int>{9, 8, 8, 1}));
  // Deterministic for a seed.
  const SensorNet again = trainSensorNet(b21, o);
  EXPECT_TRUE(again.net.layers()[0].weights == model.net.layers()[0].weights);
}

// The shortest distance between two segments that do not cross.
double segmentGap(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  return std::min({distanceToSegment(a, c, d), distanceToSegment(b, c, d), distanceToSegment(c, a, b), distanceToSegment(d, a, b)});
}

TEST(Training, NearWallObstaclesLeaveANarrowPassageToOneWall) {
  const RobotConfig b21 = loadRobotConfig(kParams + "b21.yaml");
  const double diameter = 2.0 * b21.robot_radius_m;
  int placed_total = 0, boxes = 0;
  for (std::uint64_t seed = 3; seed <= 10; ++seed) {
    const Plant base = makeRandomPlant(seed, surfaceForSeed(seed));
    Plant plant = base;
    const int placed = addNearWallObstacles(plant, 3, b21.robot_radius_m, 11 * seed);
    placed_total += placed;
    const size_t old_obstacles = base.cylinders.size() + base.polygons.size();
    ASSERT_EQ(plant.cylinders.size() + plant.polygons.size(), old_obstacles + static_cast<size_t>(placed));
    EXPECT_EQ(plant.walls.size(), base.walls.size());
    // Each new obstacle's nearest wall is a passage a little wider than the robot; everything
    // else stands at least that far away.
    auto check = [&](const std::vector<std::pair<Vec2, Vec2>>& sides, double radius, const Vec2& centre) {
      double nearest = std::numeric_limits<double>::infinity();
      for (const auto& w : base.walls) {
        for (const auto& [a, b] : sides) nearest = std::min(nearest, segmentGap(a, b, w.a, w.b));
        if (sides.empty()) nearest = std::min(nearest, distanceToSegment(centre, w.a, w.b) - radius);
      }
      EXPECT_GE(nearest, diameter + 0.05 - 1e-6) << "seed " << seed;
      EXPECT_LE(nearest, diameter + 0.55 + 1e-6) << "seed " << seed;
      EXPECT_FALSE(insideObstacle(base, centre));
    };
    for (size_t i = base.cylinders.size(); i < plant.cylinders.size(); ++i) check({}, plant.cylinders[i].radius_m, plant.cylinders[i].centre);
    for (size_t i = base.polygons.size(); i < plant.polygons.size(); ++i) {
      ++boxes;
      const auto& v = plant.polygons[i].vertices;
      ASSERT_EQ(v.size(), 4u);
      std::vector<std::pair<Vec2, Vec2>> sides;
      for (size_t k = 0; k < 4; ++k) sides.emplace_back(v[k], v[(k + 1) % 4]);
      check(sides, 0.0, (v[0] + v[2]) / 2.0);
    }
    // Deterministic per seed.
    Plant again = base;
    EXPECT_EQ(addNearWallObstacles(again, 3, b21.robot_radius_m, 11 * seed), placed);
    if (placed > 0 && !again.polygons.empty()) EXPECT_TRUE(again.polygons.back().vertices == plant.polygons.back().vertices);
  }
  std::printf("[ figures  ] near-wall obstacles placed: %d of 24 asked in 8 plants (%d boxes)\n", placed_total, boxes);
  EXPECT_GE(placed_total, 12);
  EXPECT_EQ(boxes, 0);  // cylinders only
  Plant none = makeRandomPlant(3, SurfaceMix::kRough);
  EXPECT_EQ(addNearWallObstacles(none, 0, b21.robot_radius_m, 1), 0);
}

TEST(Training, SeedRangesKeepEvaluationSeedsOut) {
  TrainingOptions o;
  o.train_plants = 48;
  o.validation_plants = 12;
  for (auto s : trainingSeeds(o)) EXPECT_LT(s, 500u);
  for (auto s : validationSeeds(o)) {
    EXPECT_GE(s, 500u);
    EXPECT_LT(s, 1000u);
  }
  o.train_plants = 600;
  EXPECT_THROW(trainingSeeds(o), InputError);
}

TEST(TrainCli, BadOptionsExitTwoAndWriteNothing) {
  const std::string dir = test::scratchDir("traincli");
  EXPECT_EQ(cli::run({"train", "--out", dir + "/a.yaml", "--hidden", "8,x"}), 2);
  EXPECT_EQ(cli::run({"train", "--out", dir + "/b.yaml", "--plants", "700"}), 2);
  EXPECT_EQ(cli::run({"train", "--out", dir + "/c.yaml", "--activation", "swish"}), 2);
  EXPECT_EQ(cli::run({"train", "--out", dir + "/d.yaml", "--robot", dir + "/none.yaml"}), 2);
  EXPECT_EQ(cli::run({"train", "--out", dir + "/e.yaml", "--near-wall-obstacles", "-1"}), 2);
  EXPECT_EQ(cli::run({"train", "--out", dir + "/f.yaml", "--near-wall-obstacles", "21"}), 2);
  EXPECT_TRUE(test::isEmptyOrMissing(dir));
}

}  // namespace
}  // namespace sonar_nn
