// The fuzz harnesses (test/fuzz/harnesses.h) run over their seed corpora and over every input
// a fuzzer found a bug with (test/fuzz/regressions/NAME/): each must give a result or a clear
// error (InputError), never another exception. The sanitizers' findings are covered by the
// same inputs under scripts/fuzz.sh.
#include <gtest/gtest.h>

#include <filesystem>

#include "../test/fuzz/harnesses.h"
#ifdef SONAR_NN_HAVE_BAG
#include "../test/fuzz/ros_harnesses.h"
#endif
#include "sonar_nn_mapping/common/files.h"

namespace sonar_nn {
namespace {

namespace fs = std::filesystem;

TEST(FuzzRegressions, EverySeedAndEveryFoundInputGivesAResultOrAClearError) {
  const fs::path root = fs::path(SONAR_NN_SOURCE_DIR) / "test" / "fuzz";
  int inputs = 0, regressions = 0;
  std::vector<std::string> harnesses{"plant_yaml", "robot_yaml", "model_yaml", "map_server", "rawlog", "map_ini"};
#ifdef SONAR_NN_HAVE_BAG
  harnesses.insert(harnesses.end(), {"sonar_messages", "ros_bag"});
#endif
  for (const std::string& harness : harnesses) {
    for (const char* kind : {"corpus", "regressions"}) {
      const fs::path dir = root / kind / harness;
      if (!fs::is_directory(dir)) continue;
      for (const auto& entry : fs::directory_iterator(dir)) {
        SCOPED_TRACE(entry.path().string());
        const std::string input = readTextFile(entry.path().string());
#ifdef SONAR_NN_HAVE_BAG
        EXPECT_TRUE(fuzz::runHarnessWithRos(harness, input));
#else
        EXPECT_TRUE(fuzz::runHarness(harness, input));
#endif
        ++inputs;
        regressions += std::string(kind) == "regressions";
      }
    }
  }
  std::printf("[ figures  ] %d inputs through the fuzz harnesses, %d of them inputs fuzzing found bugs with\n", inputs,
              regressions);
  EXPECT_GE(inputs, 15);
  EXPECT_GE(regressions, 1);
}

// The seeds are the package's own valid files: they must parse, not merely fail clearly.
TEST(FuzzRegressions, TheSeedsAreValidFiles) {
  const fs::path root = fs::path(SONAR_NN_SOURCE_DIR) / "test" / "fuzz" / "corpus";
  for (const auto& entry : fs::directory_iterator(root / "plant_yaml")) {
    EXPECT_NO_THROW(parsePlantYaml(readTextFile(entry.path().string()), entry.path().string())) << entry.path();
  }
  for (const auto& entry : fs::directory_iterator(root / "robot_yaml")) {
    EXPECT_NO_THROW(parseRobotConfig(readTextFile(entry.path().string()), entry.path().string())) << entry.path();
  }
  for (const auto& entry : fs::directory_iterator(root / "model_yaml")) {
    EXPECT_NO_THROW(loadSensorNet(entry.path().string())) << entry.path();
  }
  for (const auto& entry : fs::directory_iterator(root / "rawlog")) {
    size_t n = 0;
    EXPECT_NO_THROW(forEachRawlogObservation(entry.path().string(), [&](const mrpt::obs::CObservation::Ptr&) { ++n; }))
        << entry.path();
    EXPECT_GT(n, 10u) << entry.path();
  }
  EXPECT_NO_THROW(loadSonarMapDefinition((root / "map_ini" / "mlp_sonar_map.ini").string()));
#ifdef SONAR_NN_HAVE_BAG
  // The message seeds drive a robot: their readings reach the map and make rings.
  for (const auto& entry : fs::directory_iterator(root / "sonar_messages")) {
    InsertionStats stats;
    EXPECT_TRUE(fuzz::sonarMessages(readTextFile(entry.path().string()), &stats)) << entry.path();
    EXPECT_GE(stats.readings_used, 20u) << entry.path() << ": " << describeStats(stats);
    EXPECT_GE(stats.rings, 1u) << entry.path() << ": " << describeStats(stats);
  }
  for (const auto& entry : fs::directory_iterator(root / "ros_bag")) {
    const std::string bytes = readTextFile(entry.path().string());
    const fs::path bag = fs::temp_directory_path() / ("sonar_nn_seed_" + entry.path().filename().string());
    fuzz::writeBytes(bag.string(), bytes.substr(1));
    BagReadOptions options;
    options.files = {bag.string()};
    size_t n = 0;
    EXPECT_NO_THROW({
      BagReader reader(options, loadRobotConfig(std::string(SONAR_NN_SOURCE_DIR) + "/params/" +
                                                (bytes[0] % 2 ? "p3dx.yaml" : "b21.yaml")));
      reader.forEachObservation([&](const BagObservation& o) { n += o.range ? o.range->sensedData.size() : 0; });
    }) << entry.path();
    EXPECT_GT(n, 20u) << entry.path();
    fs::remove(bag);
  }
#endif
}

}  // namespace
}  // namespace sonar_nn
