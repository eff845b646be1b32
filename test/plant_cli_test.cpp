#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cli.h"
#include "sonar_nn_mapping/io/map_server.h"
#include "sonar_nn_mapping/world/ground_truth.h"
#include "sonar_nn_mapping/world/plant_io.h"
#include "test_util.h"

namespace sonar_nn {
namespace {

namespace fs = std::filesystem;

TEST(PlantCli, PresetWritesPlantTruthAndPicture) {
  const std::string out = test::scratchDir("cli") + "/p2";
  ASSERT_EQ(cli::run({"plant", "--preset", "plant2", "--out", out}), 0);
  for (const char* f : {"plant.yaml", "truth.yaml", "truth.pgm", "truth.png"}) EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  const Plant p = loadPlant(out + "/plant.yaml");
  EXPECT_EQ(p.name, "plant2");
  const TruthGrid truth = loadTruth(out + "/truth.yaml");
  EXPECT_DOUBLE_EQ(truth.resolution_m, 0.05);
  EXPECT_EQ(truth.at(truth.xToIndex(1.0), truth.yToIndex(1.0)), TruthCell::kFree);
  EXPECT_EQ(truth.at(truth.xToIndex(3.0), truth.yToIndex(0.0)), TruthCell::kOcc);
  // A round trip through --check accepts what was written.
  EXPECT_EQ(cli::run({"plant", "--check", out + "/plant.yaml"}), 0);
}

TEST(PlantCli, RandomAndFromMapWork) {
  const std::string dir = test::scratchDir("cli2");
  ASSERT_EQ(cli::run({"plant", "--random", "12", "--surface", "mixed", "--resolution", "0.1", "--out", dir + "/r"}), 0);
  EXPECT_DOUBLE_EQ(loadTruth(dir + "/r/truth.yaml").resolution_m, 0.1);
  ASSERT_EQ(cli::run({"plant", "--from-map", dir + "/r/truth.yaml", "--surface", "rough", "--out", dir + "/imp"}), 0);
  const Plant imported = loadPlant(dir + "/imp/plant.yaml");
  ASSERT_FALSE(imported.walls.empty());
  EXPECT_EQ(imported.walls[0].surface.roughness, 1.0);
  ASSERT_TRUE(imported.start.has_value());
  EXPECT_EQ(cli::run({"plant", "--list"}), 0);
}

TEST(PlantCli, BadInputExitsTwoAndWritesNothing) {
  const std::string dir = test::scratchDir("clibad");
  std::ofstream(dir + "/open.yaml") << "name: open\nwalls:\n  - {from: [0, 0], to: [4, 0]}\n  - {from: [4, 0], to: [4, 3]}\n";
  std::ofstream(dir + "/badkey.yaml") << "name: x\nwals: []\n";
  std::ofstream(dir + "/badmap.yaml") << "image: gone.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n";
  const std::vector<std::vector<std::string>> bad = {
      {"plant", "--check", dir + "/open.yaml", "--out", dir + "/o1"},  // not closed
      {"plant", "--check", dir + "/badkey.yaml", "--out", dir + "/o2"},
      {"plant", "--check", dir + "/none.yaml", "--out", dir + "/o3"},
      {"plant", "--from-map", dir + "/badmap.yaml", "--out", dir + "/o4"},
      {"plant", "--preset", "plant7", "--out", dir + "/o5"},
      {"plant", "--random", "3", "--surface", "wet", "--out", dir + "/o6"},
      {"plant", "--preset", "plant2", "--random", "3", "--out", dir + "/o7"},  // exclusive options
      {"plant", "--preset", "plant2", "--resolution", "-1", "--out", dir + "/o8"},
      {"plant", "--out", dir + "/o9"},
  };
  int k = 1;
  for (const auto& args : bad) {
    SCOPED_TRACE(args[1] + " " + args[2]);
    EXPECT_EQ(cli::run(args), 2);
    EXPECT_TRUE(test::isEmptyOrMissing(dir + "/o" + std::to_string(k++)));
  }
}

void writePlan(const test::DrawnPlan& plan, const std::string& yaml) {
  MapServerMeta meta;
  meta.resolution_m = plan.grey.resolution_m;
  meta.origin = plan.grey.origin;
  writeMapServer(yaml, plan.grey, meta);
}

TEST(PlantCli, ThickWalledPlanImportsAsAPlantThatPassesItsCheck) {
  const std::string dir = test::scratchDir("thickcli");
  writePlan(test::drawTwoRoomPlan(3), dir + "/plan.yaml");
  ASSERT_EQ(cli::run({"plant", "--from-map", dir + "/plan.yaml", "--out", dir + "/imp"}), 0);
  EXPECT_EQ(cli::run({"plant", "--check", dir + "/imp/plant.yaml"}), 0);
  const Plant imported = loadPlant(dir + "/imp/plant.yaml");
  EXPECT_GE(imported.polygons.size(), 3u);
  EXPECT_GE(imported.solids.size(), 1u);
  // The middle of the 15 cm outer wall at y = 0 (pixels 10-12 of the plan) is unknown (205)
  // in the written truth, not free (254).
  const TruthGrid truth = loadTruth(dir + "/imp/truth.yaml");
  EXPECT_EQ(truth.at(truth.xToIndex(3.0), truth.yToIndex(0.075)), TruthCell::kOut);
  EXPECT_EQ(truth.at(truth.xToIndex(3.0), truth.yToIndex(1.0)), TruthCell::kFree);
}

TEST(PlantCli, PlanWhoseRoomsAreSeparateIsRefusedBeforeWriting) {
  const std::string dir = test::scratchDir("sepcli");
  writePlan(test::drawTwoRoomPlan(3, /*doorway=*/false), dir + "/plan.yaml");
  EXPECT_EQ(cli::run({"plant", "--from-map", dir + "/plan.yaml", "--out", dir + "/imp"}), 2);
  EXPECT_TRUE(test::isEmptyOrMissing(dir + "/imp"));
}

}  // namespace
}  // namespace sonar_nn
