#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli.h"
#include "sonar_nn_mapping/eval/model_comparison.h"
#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/io/map_server.h"
#include "sonar_nn_mapping/mapping/sensor_model_registry.h"
#include "sonar_nn_mapping/mapping/sonar_grid_map.h"
#include "sonar_nn_mapping/world/plant_io.h"
#include "test_util.h"

namespace sonar_nn {
namespace {

const std::string kParams = std::string(SONAR_NN_SOURCE_DIR) + "/params/";

// A test double: calls every cell of the local map occupied with P = 0.9.
class EverythingOccupied : public InverseSensorModel {
 public:
  explicit EverythingOccupied(const LocalMapGeometry& g) : geometry_(g) {}
  std::string name() const override { return "everything-occupied"; }
  const LocalMapGeometry& geometry() const override { return geometry_; }
  void fillLocalMap(const SonarRing&, LocalMap& out) const override {
    out.geometry = geometry_;
    out.p_occ.assign(static_cast<size_t>(geometry_.cells) * geometry_.cells, 0.9);
  }

 private:
  LocalMapGeometry geometry_;
};

std::shared_ptr<RingInserter> makeEverythingOccupied(const SensorModelRequest& r) {
  return std::make_shared<LocalMapInserter>(std::make_shared<EverythingOccupied>(r.geometry));
}

// The one registration line a new model needs.
const SensorModelRegistration kRegistration{
    {"everything-occupied", "a test double that calls every local-map cell occupied", false, false, "", makeEverythingOccupied}};

std::string helpOf(const std::vector<std::string>& args) {
  testing::internal::CaptureStdout();
  const int code = cli::run(args);
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_EQ(code, 0);
  return out;
}

TEST(SensorModelRegistry, ARegisteredModelAppearsEverywhere) {
  // In the comparison's list, after the built-in models.
  const auto compared = comparedModels();
  ASSERT_GE(compared.size(), 7u);
  EXPECT_EQ(compared.front(), "mlp");
  EXPECT_EQ(compared.back(), "everything-occupied");
  // In the help texts, with its description; the built-in ones are all there too.
  const std::string map_help = helpOf({"map", "--help"});
  const std::string compare_help = helpOf({"compare", "--help"});
  for (const std::string name : {"mlp", "mrpt", "mrpt-tuned", "rsl", "cone", "oracle", "everything-occupied"}) {
    EXPECT_NE(map_help.find(name + ":"), std::string::npos) << name << " missing from map --help";
    EXPECT_NE(compare_help.find(name), std::string::npos) << name << " missing from compare --help";
  }
  EXPECT_NE(map_help.find("calls every local-map cell occupied"), std::string::npos);
  // Among the names a live robot (the ROS node) accepts; the oracle is not.
  EXPECT_NE(sensorModelNames(true).find("everything-occupied"), std::string::npos);
  EXPECT_EQ(sensorModelNames(true).find("oracle"), std::string::npos);
  EXPECT_NO_THROW(checkLiveSensorModel("everything-occupied", "~model"));
  try {
    checkLiveSensorModel("oracle", "~model");
    ADD_FAILURE() << "the oracle was accepted for live mapping";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("everything-occupied"), std::string::npos) << e.what();
  }
  EXPECT_THROW(checkLiveSensorModel("magic", "~model"), InputError);
  EXPECT_THROW(registerSensorModel({"everything-occupied", "again", false, false, "", makeEverythingOccupied}),
               std::logic_error);
}

TEST(SensorModelRegistry, MapDrivesARegisteredModel) {
  const std::string dir = test::scratchDir("registry");
  ASSERT_EQ(cli::run({"plant", "--preset", "plant1", "--out", dir + "/plant"}), 0);
  ASSERT_EQ(cli::run({"simulate", "--plant", dir + "/plant/plant.yaml", "--out", dir + "/run"}), 0);
  ASSERT_EQ(cli::run({"map", "--rawlog", dir + "/run/run.rawlog", "--model", "everything-occupied", "--out", dir + "/m"}), 0);
  const auto summary = nlohmann::json::parse(readTextFile(dir + "/m/summary.json"));
  EXPECT_EQ(summary["model"].get<std::string>(), "everything-occupied");
  // The double's verdict is in the map: the robot's start cell (free for any real model) is occupied.
  const LoadedMap map = loadMapServer(dir + "/m/map.yaml");
  const Raster<double>& p = map.occupancy_probability;
  const Plant plant = loadPlant(dir + "/plant/plant.yaml");
  ASSERT_TRUE(plant.start.has_value());
  EXPECT_GT(p.at(p.xToIndex(plant.start->x), p.yToIndex(plant.start->y)), 0.65);
}

}  // namespace
}  // namespace sonar_nn
