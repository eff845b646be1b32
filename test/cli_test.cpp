// The command line's behaviour towards a user: unknown commands, usage lines, outputs that
// cannot be written, one default seed.
#include <gtest/gtest.h>

#include <filesystem>
#include <cstdlib>
#include <fstream>

#include "cli.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/common/params_path.h"
#include "test_util.h"

namespace sonar_nn {
namespace {

const std::string kParams = std::string(SONAR_NN_SOURCE_DIR) + "/params/";

struct Captured {
  int code;
  std::string out, err;
};

Captured runCaptured(const std::vector<std::string>& args) {
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const int code = cli::run(args);
  Captured c{code, testing::internal::GetCapturedStdout(), testing::internal::GetCapturedStderr()};
  return c;
}

TEST(Cli, AMistypedCommandIsNamedWithTheValidOnes) {
  const Captured c = runCaptured({"mapp", "--rawlog", "x"});
  EXPECT_EQ(c.code, 2);
  EXPECT_NE(c.err.find("unknown command 'mapp'"), std::string::npos) << c.err;
  for (const char* name : {"plant", "simulate", "train", "map", "eval", "compare", "tune-mrpt", "bench"}) {
    EXPECT_NE(c.err.find(name), std::string::npos) << name << " not listed: " << c.err;
  }
}

TEST(Cli, UsageLinesSaySonarNn) {
  const Captured c = runCaptured({"map", "--help"});
  EXPECT_EQ(c.code, 0);
  EXPECT_NE(c.out.find("Usage: sonar_nn map"), std::string::npos) << c.out.substr(0, 200);
}

TEST(Cli, OutputsThatCannotBeWrittenAreRefusedBeforeTheWork) {
  const std::string dir = test::scratchDir("unwritable");
  std::ofstream(dir + "/a_file") << "not a directory\n";
  const std::string below_file = dir + "/a_file/sub";
  // train: no epoch starts before the refusal.
  Captured c = runCaptured({"train", "--plants", "2", "--epochs", "1", "--out", below_file + "/model.yaml"});
  EXPECT_EQ(c.code, 2);
  EXPECT_NE(c.err.find("--out: "), std::string::npos) << c.err;
  EXPECT_NE(c.err.find("is not a directory"), std::string::npos) << c.err;
  EXPECT_EQ(c.out.find("epoch"), std::string::npos) << "training ran first:\n" << c.out;
  // tune-mrpt: no plant is simulated first.
  c = runCaptured({"tune-mrpt", "--seeds", "20", "--out", below_file + "/tuned.ini"});
  EXPECT_EQ(c.code, 2);
  EXPECT_EQ(c.out.find("simulating"), std::string::npos) << c.out;
  // An output file that is a directory.
  c = runCaptured({"train", "--plants", "2", "--epochs", "1", "--out", dir});
  EXPECT_EQ(c.code, 2);
  EXPECT_NE(c.err.find("is a directory"), std::string::npos) << c.err;
  // map, simulate and compare, likewise, and nothing is created.
  ASSERT_EQ(cli::run({"plant", "--preset", "plant1", "--out", dir + "/plant"}), 0);
  c = runCaptured({"simulate", "--plant", dir + "/plant/plant.yaml", "--out", below_file});
  EXPECT_EQ(c.code, 2);
  c = runCaptured({"compare", "--plant", dir + "/plant/plant.yaml", "--out", below_file});
  EXPECT_EQ(c.code, 2);
  EXPECT_EQ(c.out.find("simulating"), std::string::npos) << c.out;
}

TEST(Cli, SimulateAndCompareShareOneDefaultSeed) {
  const std::string dir = test::scratchDir("seed");
  ASSERT_EQ(cli::run({"plant", "--preset", "plant1", "--out", dir + "/plant"}), 0);
  ASSERT_EQ(cli::run({"simulate", "--plant", dir + "/plant/plant.yaml", "--out", dir + "/default"}), 0);
  ASSERT_EQ(cli::run({"simulate", "--plant", dir + "/plant/plant.yaml", "--seed", "1", "--out", dir + "/seed1"}), 0);
  ASSERT_EQ(cli::run({"simulate", "--plant", dir + "/plant/plant.yaml", "--seed", "2", "--out", dir + "/seed2"}), 0);
  // compare --plant simulates with its default seed into its --out.
  ASSERT_EQ(cli::run({"compare", "--plant", dir + "/plant/plant.yaml", "--models", "cone", "--out", dir + "/compare"}), 0);
  const std::string by_default = readTextFile(dir + "/default/run.rawlog");
  EXPECT_EQ(by_default, readTextFile(dir + "/seed1/run.rawlog"));
  EXPECT_EQ(by_default, readTextFile(dir + "/compare/run.rawlog"));
  EXPECT_NE(by_default, readTextFile(dir + "/seed2/run.rawlog")) << "the seed must change the readings";
}

TEST(Cli, ShippedFilesComeFromTheCheckoutAndATrainedModelSaysWhereToolsLook) {
  ::unsetenv("SONAR_NN_PARAMS_DIR");
  EXPECT_EQ(std::filesystem::weakly_canonical(shippedParamsFile(kShippedNetworkFile)),
            std::filesystem::weakly_canonical(kParams + "b21_mlp.yaml"));
  const std::string dir = test::scratchDir("params");
  std::ofstream(dir + "/b21_mlp.yaml") << "stand-in\n";
  ::setenv("SONAR_NN_PARAMS_DIR", dir.c_str(), 1);
  EXPECT_EQ(shippedParamsFile(kShippedNetworkFile), dir + "/b21_mlp.yaml");
  EXPECT_EQ(shippedParamsFile(kShippedRobotFile), kParams + "b21.yaml") << "a file missing there comes from params/";
  ::unsetenv("SONAR_NN_PARAMS_DIR");
  // A model trained elsewhere: the note says the tools still read the shipped one.
  const Captured c = runCaptured({"train", "--plants", "2", "--views", "2", "--epochs", "1", "--test-plants", "0",
                                  "--out", dir + "/new/model.yaml"});
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_TRUE(std::filesystem::exists(dir + "/new/model.yaml"));
  EXPECT_NE(c.out.find("note: the mlp model for robot b21 still reads " + shippedParamsFile(kShippedNetworkFile)), std::string::npos)
      << c.out;
}

// Launch files on one roscore share the parameter server: each must set every mode
// parameter mapper_node reads, or a parameter left by an earlier launch (a replay's
// rawlog_file) silently changes what runs.
TEST(LaunchFiles, EveryMapperNodeSetsItsModeParameters) {
  int nodes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(SONAR_NN_SOURCE_DIR) + "/launch")) {
    if (entry.path().extension() != ".launch") continue;
    const std::string text = readTextFile(entry.path().string());
    for (size_t at = text.find("type=\"mapper_node\""); at != std::string::npos; at = text.find("type=\"mapper_node\"", at + 1)) {
      ++nodes;
      const std::string node = text.substr(at, text.find("</node>", at) - at);
      SCOPED_TRACE(entry.path().filename().string());
      for (const char* key : {"name=\"rawlog_file\"", "param=\"range_topics\"", "param=\"sonar_cloud_topics\"",
                              "name=\"publish_local_map\"", "name=\"model\"", "name=\"nn_model\""}) {
        EXPECT_NE(node.find(key), std::string::npos) << key << " is not set";
      }
    }
    // The shipped files are found the way sonar_nn finds them (a retrained model in the
    // checkout's params/ is used), not through a copy in the install space.
    EXPECT_EQ(text.find("/params/b21_mlp.yaml"), std::string::npos) << entry.path();
  }
  EXPECT_GE(nodes, 3);
}

}  // namespace
}  // namespace sonar_nn
