// The fuzz harnesses (test/fuzz/harnesses.h) run over their seed corpora and over every input
// a fuzzer found a bug with (test/fuzz/regressions/NAME/): each must give a result or a clear
// error (InputError), never another exception. The sanitizers' findings are covered by the
// same inputs under scripts/fuzz.sh.
#include <gtest/gtest.h>

#include <filesystem>

#include "../test/fuzz/harnesses.h"
#include "sonar_nn_mapping/common/files.h"

namespace sonar_nn {
namespace {

namespace fs = std::filesystem;

TEST(FuzzRegressions, EverySeedAndEveryFoundInputGivesAResultOrAClearError) {
  const fs::path root = fs::path(SONAR_NN_SOURCE_DIR) / "test" / "fuzz";
  int inputs = 0, regressions = 0;
  for (const char* harness : {"plant_yaml", "robot_yaml", "model_yaml", "map_server", "rawlog", "map_ini"}) {
    for (const char* kind : {"corpus", "regressions"}) {
      const fs::path dir = root / kind / harness;
      if (!fs::is_directory(dir)) continue;
      for (const auto& entry : fs::directory_iterator(dir)) {
        SCOPED_TRACE(entry.path().string());
        EXPECT_TRUE(fuzz::runHarness(harness, readTextFile(entry.path().string())));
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
}

}  // namespace
}  // namespace sonar_nn
