// One short run of each command that evaluates: compare, tune-mrpt, bench; the oracle's
// positive path; the action / sensory-frame rawlog format.
#include <gtest/gtest.h>

#include <mrpt/config/CConfigFile.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/maps/COccupancyGridMap2D.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationRange.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/serialization/CArchive.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/eval/map_score.h"
#include "sonar_nn_mapping/io/map_server.h"
#include "sonar_nn_mapping/io/rawlog.h"
#include "sonar_nn_mapping/mapping/pose_graph.h"
#include "sonar_nn_mapping/mapping/sensor_model_registry.h"
#include "sonar_nn_mapping/world/plant.h"
#include "sonar_nn_mapping/nn/sensor_net.h"
#include "test_util.h"

namespace sonar_nn {
namespace {

struct SimulatedPlant {
  std::string dir;
};

SimulatedPlant simulatedPlant1() {
  SimulatedPlant r{test::scratchDir("commands")};
  EXPECT_EQ(cli::run({"plant", "--preset", "plant1", "--out", r.dir + "/plant"}), 0);
  EXPECT_EQ(cli::run({"simulate", "--plant", r.dir + "/plant/plant.yaml", "--out", r.dir + "/run"}), 0);
  return r;
}

MapScore scoreOf(const SimulatedPlant& r, const std::string& map_dir) {
  return scoreMap(loadMapServer(map_dir + "/map.yaml").occupancy_probability, loadTruth(r.dir + "/plant/truth.yaml"),
                  loadTrajectoryPoints(r.dir + "/run/truth_path.txt"));
}

TEST(Commands, CompareScoresEveryRegisteredModelOnTheSameCells) {
  const SimulatedPlant r = simulatedPlant1();
  ASSERT_EQ(cli::run({"compare", "--plant", r.dir + "/plant/plant.yaml", "--out", r.dir + "/compare"}), 0);
  const auto j = nlohmann::json::parse(readTextFile(r.dir + "/compare/compare.json"));
  for (const auto& m : sensorModels()) {
    ASSERT_TRUE(j["models"].contains(m.name)) << m.name;
    EXPECT_EQ(j["models"][m.name]["cells_scored"], j["cells_scored"]) << m.name << ": not the same cells";
  }
  const auto& models = j["models"];
  std::printf("[ figures  ] compare plant1: balanced accuracy mlp %.3f, mrpt %.3f, oracle %.3f\n",
              models["mlp"]["balanced_accuracy"].get<double>(), models["mrpt"]["balanced_accuracy"].get<double>(),
              models["oracle"]["balanced_accuracy"].get<double>());
  // Stated bars on the smooth plant1: the oracle is near perfect, the learned model beats MRPT stock.
  EXPECT_GT(models["oracle"]["balanced_accuracy"].get<double>(), 0.95);
  EXPECT_GT(models["mlp"]["balanced_accuracy"].get<double>(), models["mrpt"]["balanced_accuracy"].get<double>());
  EXPECT_TRUE(std::filesystem::exists(r.dir + "/compare/compare.png"));
  EXPECT_TRUE(std::filesystem::exists(r.dir + "/compare/compare.md"));
}

TEST(Commands, TheOracleMapsTheTrueWalls) {
  const SimulatedPlant r = simulatedPlant1();
  ASSERT_EQ(cli::run({"map", "--rawlog", r.dir + "/run/run.rawlog", "--model", "oracle", "--plant", r.dir + "/plant/plant.yaml",
                      "--out", r.dir + "/oracle"}),
            0);
  const MapScore s = scoreOf(r, r.dir + "/oracle");
  std::printf("[ figures  ] oracle plant1: wall recall %.3f, false-free %.3f\n", s.wall_recall, s.false_free_rate);
  EXPECT_GT(s.wall_recall, 0.93);
  EXPECT_LT(s.false_free_rate, 0.02);
}

TEST(Commands, TuneMrptWritesOptionsMrptReads) {
  const std::string dir = test::scratchDir("tune");
  ASSERT_EQ(cli::run({"tune-mrpt", "--seeds", "20", "--out", dir + "/tuned.ini"}), 0);
  const std::string text = readTextFile(dir + "/tuned.ini");
  EXPECT_NE(text.find("--out " + dir + "/tuned.ini"), std::string::npos) << "the recorded command names the real --out";
  mrpt::maps::COccupancyGridMap2D::TInsertionOptions o;
  o.maxOccupancyUpdateCertainty = -1;
  o.loadFromConfigFile(mrpt::config::CConfigFile(dir + "/tuned.ini"), "mrpt_tuned_insertOpts");
  EXPECT_GE(o.maxOccupancyUpdateCertainty, 0.55f);
  EXPECT_LE(o.maxOccupancyUpdateCertainty, 0.95f);
  EXPECT_TRUE(o.maxDistanceInsertion == 2.0f || o.maxDistanceInsertion == 3.5f || o.maxDistanceInsertion == 6.0f);
  // Evaluation seeds are refused.
  EXPECT_EQ(cli::run({"tune-mrpt", "--seeds", "1000", "--out", dir + "/no.ini"}), 2);
}

TEST(Commands, BenchPrintsEveryModelAndTheReplayRate) {
  const std::string dir = test::scratchDir("bench");
  ASSERT_EQ(cli::run({"bench", "--quick", "--repetitions", "1", "--exe", SONAR_NN_EXECUTABLE, "--work", dir + "/work", "--out",
                      dir + "/bench.md", "--json", dir + "/bench.json"}), 0);
  const std::string md = readTextFile(dir + "/bench.md");
  for (const auto& m : sensorModels()) EXPECT_NE(md.find("| " + m.name + " |"), std::string::npos) << m.name;
  EXPECT_NE(md.find("rings/s"), std::string::npos);
  EXPECT_NE(md.find("peak memory"), std::string::npos);
  // The same figures as JSON: per-model median times and their ratio to MRPT stock, the hour log.
  const auto js = nlohmann::json::parse(readTextFile(dir + "/bench.json"));
  for (const auto& m : sensorModels()) {
    ASSERT_TRUE(js["insertion_ms"].contains(m.name)) << m.name;
    EXPECT_GT(js["insertion_ms"][m.name].get<double>(), 0.0) << m.name;
    EXPECT_NEAR(js["insertion_ratio"][m.name].get<double>(),
                js["insertion_ms"][m.name].get<double>() / js["insertion_ms"]["mrpt"].get<double>(), 1e-9);
  }
  EXPECT_EQ(js["insertion_ratio"]["mrpt"].get<double>(), 1.0);
  EXPECT_EQ(js["hour_log_rings"].get<int>(), 14400);
  EXPECT_GT(js["hour_log_s"].get<double>(), 0.0);
  EXPECT_GT(js["hour_log_single_thread_s"].get<double>(), 0.0);
  EXPECT_GT(js["hour_log_cli_s"].get<double>(), js["hour_log_s"].get<double>() * 0.5);
  // Another network timed beside the shipped one.
  ASSERT_EQ(cli::run({"bench", "--insertion-only", "--repetitions", "1", "--nn-model", std::string(SONAR_NN_SOURCE_DIR) + "/params/b21_mlp.yaml", "--json",
                      dir + "/insertion.json"}), 0);
  const auto only = nlohmann::json::parse(readTextFile(dir + "/insertion.json"));
  EXPECT_TRUE(only["insertion_ms"].contains("mlp:b21_mlp"));
  EXPECT_FALSE(only.contains("hour_log_s"));
  // A mapping run that fails is an error, never a row of zeros.
  testing::internal::CaptureStderr();
  EXPECT_NE(cli::run({"bench", "--quick", "--repetitions", "1", "--exe", "/bin/false", "--work", dir + "/work2", "--out",
                      dir + "/bench2.md"}),
            0);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("/bin/false"), std::string::npos) << err;
  EXPECT_NE(err.find("failed"), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/bench2.md"));
}

// The same run written in MRPT's other rawlog format (an action with the odometry increment,
// then a sensory frame) maps to the same grid.
TEST(Commands, ActionAndSensoryFrameRawlogsMapLikeObservationOnlyOnes) {
  const SimulatedPlant r = simulatedPlant1();
  const auto observations = readRawlog(r.dir + "/run/run.rawlog");
  {
    mrpt::io::CFileGZOutputStream out(r.dir + "/run/frames.rawlog");
    auto archive = mrpt::serialization::archiveFrom(out);
    mrpt::poses::CPose2D previous;
    for (const auto& o : observations) {
      if (const auto* odo = dynamic_cast<const mrpt::obs::CObservationOdometry*>(o.get())) {
        mrpt::obs::CActionCollection actions;
        mrpt::obs::CActionRobotMovement2D move;
        mrpt::obs::CActionRobotMovement2D::TMotionModelOptions model;
        move.computeFromOdometry(odo->odometry - previous, model);
        move.timestamp = odo->timestamp;
        actions.insert(move);
        archive << actions;
        previous = odo->odometry;
      } else {
        mrpt::obs::CSensoryFrame frame;
        frame.insert(o);
        archive << frame;
      }
    }
  }
  ASSERT_EQ(cli::run({"map", "--rawlog", r.dir + "/run/run.rawlog", "--out", r.dir + "/m_obs"}), 0);
  ASSERT_EQ(cli::run({"map", "--rawlog", r.dir + "/run/frames.rawlog", "--out", r.dir + "/m_frames"}), 0);
  const auto a = nlohmann::json::parse(readTextFile(r.dir + "/m_obs/summary.json"));
  const auto b = nlohmann::json::parse(readTextFile(r.dir + "/m_frames/summary.json"));
  EXPECT_EQ(a["rings"], b["rings"]);
  EXPECT_EQ(a["readings_used"], b["readings_used"]);
  const MapScore sa = scoreOf(r, r.dir + "/m_obs"), sb = scoreOf(r, r.dir + "/m_frames");
  EXPECT_NEAR(sa.balanced_accuracy, sb.balanced_accuracy, 0.005);
  EXPECT_NEAR(sa.wall_recall, sb.wall_recall, 0.005);
}

}  // namespace
}  // namespace sonar_nn

namespace sonar_nn {
namespace {

// `map` with `option value` and --config refuses (the .ini decides there) and writes nothing.
void expectRefusedWithConfig(const SimulatedPlant& r, const std::string& option, const std::string& value) {
  EXPECT_EQ(cli::run({"map", "--rawlog", r.dir + "/run/run.rawlog", option, value, "--config",
                      std::string(SONAR_NN_SOURCE_DIR) + "/params/mlp_sonar_map.ini", "--out", r.dir + "/both"}),
            2)
      << option;
  EXPECT_FALSE(std::filesystem::exists(r.dir + "/both/map.yaml")) << option;
}

// The first line of a text file (a trajectory's header).
std::string firstLine(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

nlohmann::json evalJson(const std::vector<std::string>& args) {
  testing::internal::CaptureStdout();
  const int code = cli::run(args);
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_EQ(code, 0) << out;
  return nlohmann::json::parse(out);
}

// --max-ring-rotation drops the rings taken while the robot turns in place (the automatic
// path turns at every waypoint), and no others; with --config the .ini's key rules.
TEST(Commands, MaxRingRotationDropsTheTurningRings) {
  const SimulatedPlant r = simulatedPlant1();
  const auto summary = [&](const std::string& dir) {
    std::ifstream in(dir + "/summary.json");
    return nlohmann::json::parse(in);
  };
  ASSERT_EQ(cli::run({"map", "--rawlog", r.dir + "/run/run.rawlog", "--out", r.dir + "/all"}), 0);
  ASSERT_EQ(cli::run({"map", "--rawlog", r.dir + "/run/run.rawlog", "--max-ring-rotation", "5", "--out", r.dir + "/straight"}), 0);
  const auto all = summary(r.dir + "/all"), straight = summary(r.dir + "/straight");
  std::printf("[ figures  ] plant1: %zu rings, none dropped; with --max-ring-rotation 5: %zu rings, %zu dropped\n",
              all["rings"].get<size_t>(), straight["rings"].get<size_t>(), straight["rings_dropped_for_motion"].get<size_t>());
  EXPECT_EQ(all["rings_dropped_for_motion"].get<size_t>(), 0u);
  EXPECT_GT(straight["rings_dropped_for_motion"].get<size_t>(), 0u);
  EXPECT_EQ(straight["rings"].get<size_t>() + straight["rings_dropped_for_motion"].get<size_t>(), all["rings"].get<size_t>());
  EXPECT_GT(straight["rings"].get<size_t>(), all["rings"].get<size_t>() / 2);  // the straight legs stay
  expectRefusedWithConfig(r, "--max-ring-rotation", "5");
}

// Occlusion (on by default for the learned model) keeps readings from saying anything behind
// walls the map already holds: on plant1 the walls come out thinner, with no more free space
// through them; on a validation plant balanced accuracy rises; --occlusion 0 maps as the seed
// paper does.
TEST(Commands, OcclusionThinsTheWallsWithoutCarvingThroughThem) {
  const SimulatedPlant r = simulatedPlant1();
  ASSERT_EQ(cli::run({"map", "--rawlog", r.dir + "/run/run.rawlog", "--out", r.dir + "/occluded"}), 0);
  ASSERT_EQ(cli::run({"map", "--rawlog", r.dir + "/run/run.rawlog", "--occlusion", "0", "--out", r.dir + "/unoccluded"}), 0);
  const MapScore on = scoreOf(r, r.dir + "/occluded"), off = scoreOf(r, r.dir + "/unoccluded");
  std::printf("[ figures  ] plant1 occlusion on: wall precision %.3f recall %.3f false-free %.3f balanced %.3f; off: %.3f %.3f %.3f %.3f\n",
              on.wall_precision, on.wall_recall, on.false_free_rate, on.balanced_accuracy, off.wall_precision, off.wall_recall,
              off.false_free_rate, off.balanced_accuracy);
  EXPECT_GT(on.wall_precision, off.wall_precision + 0.05);
  EXPECT_LE(on.false_free_rate, off.false_free_rate + 0.002);
  // What it loses are walls no reading can reach: the cabinet's back, hidden behind its front.
  EXPECT_GT(on.wall_recall, off.wall_recall - 0.05);
  // Balanced accuracy is the validation plants' claim (RESULTS.md, "Occlusion"): on the first
  // of them, random seed 500 (mixed), occlusion must not lose any. On plant1, an evaluation
  // preset, the shipped model loses 0.0105 with it (wall recall 0.936 -> 0.890); that figure
  // is printed above, not asserted.
  SimulatedPlant v{test::scratchDir("commands")};
  ASSERT_EQ(cli::run({"plant", "--random", "500", "--surface", "mixed", "--out", v.dir + "/plant"}), 0);
  ASSERT_EQ(cli::run({"simulate", "--plant", v.dir + "/plant/plant.yaml", "--out", v.dir + "/run"}), 0);
  ASSERT_EQ(cli::run({"map", "--rawlog", v.dir + "/run/run.rawlog", "--out", v.dir + "/occluded"}), 0);
  ASSERT_EQ(cli::run({"map", "--rawlog", v.dir + "/run/run.rawlog", "--occlusion", "0", "--out", v.dir + "/unoccluded"}), 0);
  const MapScore von = scoreOf(v, v.dir + "/occluded"), voff = scoreOf(v, v.dir + "/unoccluded");
  std::printf("[ figures  ] validation plant 500 (mixed) balanced accuracy: occlusion on %.4f, off %.4f\n", von.balanced_accuracy,
              voff.balanced_accuracy);
  EXPECT_GT(von.balanced_accuracy, voff.balanced_accuracy);
  // The .ini decides with --config.
  expectRefusedWithConfig(r, "--occlusion", "1");
  EXPECT_EQ(cli::run({"map", "--rawlog", r.dir + "/run/run.rawlog", "--occlusion", "-1", "--out", r.dir + "/negative"}), 2);
}

// Footprint clearing (on by default for the learned model): no cell under the robot's body
// along its path comes out occupied, where the sonar alone leaves some; the map's scores are
// kept, and --footprint-clearing 0 maps as the seed paper does.
TEST(Commands, FootprintClearingFreesThePathAndKeepsTheScores) {
  const SimulatedPlant r = simulatedPlant1();
  ASSERT_EQ(cli::run({"map", "--rawlog", r.dir + "/run/run.rawlog", "--out", r.dir + "/cleared"}), 0);
  ASSERT_EQ(cli::run({"map", "--rawlog", r.dir + "/run/run.rawlog", "--footprint-clearing", "0", "--out", r.dir + "/uncleared"}), 0);
  EXPECT_TRUE(nlohmann::json::parse(readTextFile(r.dir + "/cleared/summary.json"))["footprint_clearing"].get<bool>());
  EXPECT_FALSE(nlohmann::json::parse(readTextFile(r.dir + "/uncleared/summary.json"))["footprint_clearing"].get<bool>());
  // Cells whose centres lie within the robot's radius of the path it mapped from, occupied.
  const RobotConfig robot = loadRobotConfig(std::string(SONAR_NN_SOURCE_DIR) + "/params/b21.yaml");
  auto occupiedUnderPath = [&](const std::string& dir, int& cells) {
    const LoadedMap map = loadMapServer(dir + "/map.yaml");
    const std::vector<Vec2> path = loadTrajectoryPoints(dir + "/trajectory.txt");
    int occupied = 0;
    cells = 0;
    const Raster<double>& p = map.occupancy_probability;
    for (int iy = 0; iy < p.height; ++iy)
      for (int ix = 0; ix < p.width; ++ix) {
        const Vec2 c = p.cellCentre(ix, iy);
        bool under = false;
        for (size_t k = 0; k + 1 < path.size() && !under; ++k) under = distanceToSegment(c, path[k], path[k + 1]) <= robot.robot_radius_m - 0.01;
        if (!under) continue;
        ++cells;
        occupied += p.at(ix, iy) >= 0.65;
      }
    return occupied;
  };
  int cells_on = 0, cells_off = 0;
  const int on = occupiedUnderPath(r.dir + "/cleared", cells_on), off = occupiedUnderPath(r.dir + "/uncleared", cells_off);
  const MapScore s_on = scoreOf(r, r.dir + "/cleared"), s_off = scoreOf(r, r.dir + "/uncleared");
  std::printf("[ figures  ] plant1 cells under the path occupied: clearing on %d of %d, off %d of %d; balanced accuracy %.4f / %.4f, "
              "wall precision %.3f / %.3f\n",
              on, cells_on, off, cells_off, s_on.balanced_accuracy, s_off.balanced_accuracy, s_on.wall_precision, s_off.wall_precision);
  ASSERT_GT(cells_on, 1000);
  EXPECT_EQ(on, 0);
  EXPECT_GT(s_on.balanced_accuracy, s_off.balanced_accuracy - 0.005);
  EXPECT_GT(s_on.wall_precision, s_off.wall_precision - 0.01);
  // The .ini decides with --config.
  expectRefusedWithConfig(r, "--footprint-clearing", "1");
  EXPECT_EQ(cli::run({"map", "--rawlog", r.dir + "/run/run.rawlog", "--footprint-clearing", "2", "--out", r.dir + "/two"}), 2);
}

// Explaining away is on by default for the learned model (kDefaultExplainAway) and off with
// --explain-away 0: it only ever lowers occupied evidence, so the map calls fewer cells
// occupied, and a stronger setting fewer still, with the balanced accuracy kept; the summary
// says which was used, and with --config the .ini decides.
TEST(Commands, ExplainAwayThinsTheOccupiedCells) {
  const SimulatedPlant r = simulatedPlant1();
  ASSERT_EQ(cli::run({"map", "--rawlog", r.dir + "/run/run.rawlog", "--explain-away", "0", "--out", r.dir + "/plain"}), 0);
  ASSERT_EQ(cli::run({"map", "--rawlog", r.dir + "/run/run.rawlog", "--out", r.dir + "/default"}), 0);
  ASSERT_EQ(cli::run({"map", "--rawlog", r.dir + "/run/run.rawlog", "--explain-away", "1", "--out", r.dir + "/explained"}), 0);
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(readTextFile(r.dir + "/plain/summary.json"))["explain_away"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(readTextFile(r.dir + "/default/summary.json"))["explain_away"].get<double>(), kDefaultExplainAway);
  EXPECT_GT(kDefaultExplainAway, 0.0);
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(readTextFile(r.dir + "/explained/summary.json"))["explain_away"].get<double>(), 1.0);
  auto occupied = [](const std::string& dir) {
    const Raster<double>& p = loadMapServer(dir + "/map.yaml").occupancy_probability;
    int n = 0;
    for (int iy = 0; iy < p.height; ++iy)
      for (int ix = 0; ix < p.width; ++ix) n += p.at(ix, iy) >= 0.65;
    return n;
  };
  const int plain = occupied(r.dir + "/plain"), by_default = occupied(r.dir + "/default"), explained = occupied(r.dir + "/explained");
  const MapScore s_plain = scoreOf(r, r.dir + "/plain"), s_default = scoreOf(r, r.dir + "/default"),
                 s_explained = scoreOf(r, r.dir + "/explained");
  std::printf("[ figures  ] plant1 occupied cells: %d off, %d by default, %d with --explain-away 1; balanced accuracy %.4f / %.4f / %.4f\n",
              plain, by_default, explained, s_plain.balanced_accuracy, s_default.balanced_accuracy, s_explained.balanced_accuracy);
  EXPECT_LT(by_default, plain);
  EXPECT_LT(explained, by_default);
  EXPECT_GT(s_default.balanced_accuracy, s_plain.balanced_accuracy - 0.01);
  EXPECT_GT(s_explained.balanced_accuracy, s_plain.balanced_accuracy - 0.01);
  expectRefusedWithConfig(r, "--explain-away", "1");
  EXPECT_EQ(cli::run({"map", "--rawlog", r.dir + "/run/run.rawlog", "--explain-away", "-1", "--out", r.dir + "/negative"}), 2);
}

// `map` writes the poses it inserted each ring at; `eval --estimated-trajectory` measures
// them against the true path: nothing with exact odometry, centimetres with a noisy one.
TEST(Commands, MapWritesItsTrajectoryAndEvalMeasuresItsError) {
  const std::string dir = test::scratchDir("trajectory");
  ASSERT_EQ(cli::run({"plant", "--preset", "plant2", "--out", dir + "/plant"}), 0);
  double rms[2] = {0, 0};
  for (int noisy = 0; noisy < 2; ++noisy) {
    const std::string run = dir + "/run" + std::to_string(noisy);
    ASSERT_EQ(cli::run({"simulate", "--plant", dir + "/plant/plant.yaml", "--out", run, "--odometry-noise",
                        noisy ? "0.03,0.03,0.03,0.03" : "0,0,0,0"}),
              0);
    ASSERT_EQ(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/map"}), 0);
    const auto poses = loadTimedTrajectory(run + "/map/trajectory.txt");
    std::ifstream summary(run + "/map/summary.json");
    EXPECT_EQ(poses.size(), nlohmann::json::parse(summary)["rings"].get<size_t>());  // one line per ring
    const auto j = evalJson({"eval", "--map", run + "/map/map.yaml", "--truth", dir + "/plant/truth.yaml", "--trajectory",
                             run + "/truth_path.txt", "--estimated-trajectory", run + "/map/trajectory.txt"});
    rms[noisy] = j["rms_position_error_m"].get<double>();
    std::printf("[ figures  ] odometry noise %s: rms position error %.4f m, max %.4f m, rms heading %.3f deg over %zu rings\n",
                noisy ? "0.03" : "0", rms[noisy], j["max_position_error_m"].get<double>(), j["rms_heading_error_deg"].get<double>(),
                j["trajectory_poses"].get<size_t>());
    EXPECT_EQ(j["trajectory_poses"].get<size_t>(), poses.size());
    // The best turn and shift can only take error away (no turn and no shift is one of them);
    // drifting odometry's path is bent, so some is left.
    const double aligned = j["rms_position_error_aligned_m"].get<double>();
    std::printf("[ figures  ] after the best turn (%.3f deg) and shift: rms position error %.4f m\n",
                j["alignment_turn_deg"].get<double>(), aligned);
    EXPECT_LE(aligned, rms[noisy] + 1e-9);
    if (noisy) {
      EXPECT_GT(aligned, 0.01);
    }
    // plant.yaml beside the truth names plant2's three doorways; the map leaves them open.
    ASSERT_EQ(j["doorways"].size(), 3u);
    if (!noisy) {
      EXPECT_GE(j["doorways_passable"].get<double>(), 0.66);
    }
  }
  EXPECT_LT(rms[0], 1e-4);  // exact odometry: the rings sit on the true path
  EXPECT_GT(rms[1], 0.02);  // 3% odometry noise drifts by centimetres over the run

  // The particle filter writes the best particle's poses, one per ring, in the map frame.
  {
    const std::string run = dir + "/run1";
    ASSERT_EQ(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/filtered", "--correct-poses", "--particles", "20"}), 0);
    const auto poses = loadTimedTrajectory(run + "/filtered/trajectory.txt");
    std::ifstream in(run + "/filtered/summary.json");
    const nlohmann::json summary = nlohmann::json::parse(in);
    EXPECT_EQ(poses.size(), summary["rings"].get<size_t>());
    EXPECT_EQ(summary["particles"].get<int>(), 20);
    EXPECT_TRUE(summary["pose_correction"].get<bool>());
    const std::string first_line = firstLine(run + "/filtered/trajectory.txt");
    EXPECT_NE(first_line.find("corrected"), std::string::npos) << first_line;
    const auto j = evalJson({"eval", "--map", run + "/filtered/map.yaml", "--truth", dir + "/plant/truth.yaml", "--trajectory",
                             run + "/truth_path.txt", "--estimated-trajectory", run + "/filtered/trajectory.txt"});
    std::printf("[ figures  ] odometry noise 0.03, --particles 20: rms position error %.4f m (odometry %.4f m)\n",
                j["rms_position_error_m"].get<double>(), rms[1]);
    // The filter's poses, or odometry's where the consistency check kept them.
    const nlohmann::json& check = summary["particle_filter"];
    EXPECT_TRUE(check["consistency_checked"].get<bool>());
    EXPECT_EQ(check["kept_odometry"].get<bool>(), !(check["consistency_corrected"].get<double>() > check["consistency_odometry"].get<double>()));
    if (check["kept_odometry"].get<bool>()) {
      EXPECT_DOUBLE_EQ(j["rms_position_error_m"].get<double>(), rms[1]);
    } else {
      EXPECT_NE(j["rms_position_error_m"].get<double>(), rms[1]);
    }
    ASSERT_EQ(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/filtered_unchecked", "--correct-poses", "--particles",
                        "20", "--no-consistency-check"}), 0);
    const auto unchecked = evalJson({"eval", "--map", run + "/filtered_unchecked/map.yaml", "--truth", dir + "/plant/truth.yaml",
                                     "--trajectory", run + "/truth_path.txt", "--estimated-trajectory",
                                     run + "/filtered_unchecked/trajectory.txt"});
    EXPECT_NE(unchecked["rms_position_error_m"].get<double>(), rms[1]);  // the filter's poses, not odometry's
    // The check is only for the filter and the graph.
    EXPECT_NE(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/bad", "--correct-poses", "--no-consistency-check"}), 0);
    // Its options need --correct-poses, and the weight needs --particles.
    EXPECT_NE(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/bad", "--particles", "20"}), 0);
    EXPECT_NE(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/bad", "--correct-poses", "--particle-weight", "0.1"}), 0);
    EXPECT_FALSE(std::filesystem::exists(run + "/bad"));
  }

  // --pose-graph: the poses of the second pass, one per ring in the map frame; the summary
  // says what the graph did, and the readings are counted once. It excludes the particle filter
  // and the matcher's own settings.
  {
    const std::string run = dir + "/run1";
    ASSERT_EQ(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/graph", "--correct-poses", "--pose-graph"}), 0);
    const auto poses = loadTimedTrajectory(run + "/graph/trajectory.txt");
    std::ifstream in(run + "/graph/summary.json");
    const nlohmann::json summary = nlohmann::json::parse(in);
    std::ifstream raw_in(run + "/map/summary.json");
    const nlohmann::json raw_summary = nlohmann::json::parse(raw_in);
    EXPECT_EQ(poses.size(), summary["rings"].get<size_t>());
    EXPECT_EQ(summary["rings"], raw_summary["rings"]);
    EXPECT_EQ(summary["readings_used"], raw_summary["readings_used"]);
    EXPECT_TRUE(summary["pose_correction"].get<bool>());
    ASSERT_TRUE(summary.contains("pose_graph"));
    EXPECT_GT(summary["pose_graph"]["submaps"].get<int>(), 1);
    const std::string first_line = firstLine(run + "/graph/trajectory.txt");
    EXPECT_NE(first_line.find("corrected"), std::string::npos) << first_line;
    const auto j = evalJson({"eval", "--map", run + "/graph/map.yaml", "--truth", dir + "/plant/truth.yaml", "--trajectory",
                             run + "/truth_path.txt", "--estimated-trajectory", run + "/graph/trajectory.txt"});
    std::printf("[ figures  ] odometry noise 0.03, --pose-graph (%d sub-maps, %d loop matches): rms position error %.4f m "
                "(odometry %.4f m)\n",
                summary["pose_graph"]["submaps"].get<int>(), summary["pose_graph"]["loop_matches"].get<int>(),
                j["rms_position_error_m"].get<double>(), rms[1]);
    // Odometry's poses where the check kept them, else the graph's.
    if (summary["pose_graph"]["kept_odometry"].get<bool>()) {
      EXPECT_DOUBLE_EQ(j["rms_position_error_m"].get<double>(), rms[1]);
    } else {
      EXPECT_NE(j["rms_position_error_m"].get<double>(), rms[1]);
    }
    // pose_graph.g2o: a vertex per sub-map and per frame of its walls, the first fixed, and every
    // constraint the summary counts as used, besides odometry's between consecutive sub-maps and
    // each frame's tie to its sub-map. A sub-map's vertex is its middle ring's corrected pose.
    {
      std::ifstream g2o(run + "/graph/pose_graph.g2o");
      ASSERT_TRUE(g2o.good());
      std::map<int, Pose2> vertices;
      std::map<int, int> anchor_ring;  // sub-map -> its middle ring
      int edges = 0, fixed = -1, submap = -1;
      for (std::string line; std::getline(g2o, line);) {
        std::istringstream in(line);
        std::string tag;
        in >> tag;
        if (tag == "VERTEX_SE2") {
          int id = 0;
          Pose2 p;
          ASSERT_TRUE(static_cast<bool>(in >> id >> p.x >> p.y >> p.phi)) << line;
          vertices[id] = p;
        } else if (tag == "EDGE_SE2") {
          int from = 0, to = 0;
          double v[9];
          ASSERT_TRUE(static_cast<bool>(in >> from >> to >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5] >> v[6] >> v[7] >> v[8])) << line;
          EXPECT_TRUE(vertices.count(from) && vertices.count(to)) << line;
          EXPECT_GT(v[3] + v[6] + v[8], 0.0) << line;  // information on some axis
          ++edges;
        } else if (tag == "FIX") {
          in >> fixed;
        } else if (line.rfind("# sub-map ", 0) == 0 && std::sscanf(line.c_str(), "# sub-map %d: rings around ring", &submap) == 1) {
          anchor_ring[submap] = std::stoi(line.substr(line.rfind(' ') + 1));
        }
      }
      const nlohmann::json& pg = summary["pose_graph"];
      const int submaps = pg["submaps"].get<int>(), frames = static_cast<int>(vertices.size()) - submaps;
      EXPECT_EQ(fixed, 0);
      EXPECT_EQ(static_cast<int>(anchor_ring.size()), submaps);
      EXPECT_GT(frames, 0);
      EXPECT_EQ(edges, (submaps - 1) + frames + pg["sequential_matches"].get<int>() + pg["loop_matches"].get<int>() +
                           pg["direction_matches"].get<int>() + pg["plane_matches"].get<int>());
      EXPECT_EQ(anchor_ring.at(0), pg["first_anchor_ring"].get<int>());
      if (!pg["kept_odometry"].get<bool>()) {
        for (const auto& [k, ring] : anchor_ring) {
          ASSERT_LT(static_cast<size_t>(ring), poses.size());
          const Pose2& a = poses[ring].pose;
          const Pose2& v = vertices.at(k);
          EXPECT_NEAR(a.x, v.x, 2e-6) << "sub-map " << k;
          EXPECT_NEAR(a.y, v.y, 2e-6) << "sub-map " << k;
          EXPECT_NEAR(std::remainder(a.phi - v.phi, 2 * M_PI), 0.0, 2e-6) << "sub-map " << k;
        }
      }
      std::printf("[ figures  ] pose_graph.g2o: %d sub-maps, %d frames, %d constraints\n", submaps, frames, edges);
    }
    EXPECT_NE(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/bad", "--pose-graph"}), 0);
    EXPECT_NE(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/bad", "--correct-poses", "--pose-graph", "--particles", "20"}), 0);
    EXPECT_NE(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/bad", "--correct-poses", "--pose-graph", "--correction-lag", "5"}), 0);
    EXPECT_NE(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/bad", "--correct-poses", "--submap-rings", "30"}), 0);
    EXPECT_NE(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/bad", "--correct-poses", "--submap-window", "3"}), 0);
    EXPECT_NE(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/bad", "--correct-poses", "--pose-graph", "--submap-window", "-1"}), 0);
    EXPECT_FALSE(std::filesystem::exists(run + "/bad"));
    // --submap-window 0: every match in the fixed window.
    EXPECT_EQ(summary["pose_graph"]["window_sigmas"].get<double>(), 3.0);
    ASSERT_EQ(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/fixed", "--correct-poses", "--pose-graph", "--submap-window", "0"}), 0);
    std::ifstream fixed_in(run + "/fixed/summary.json");
    const nlohmann::json fixed = nlohmann::json::parse(fixed_in);
    EXPECT_EQ(fixed["pose_graph"]["widened_matches"].get<int>(), 0);
    EXPECT_EQ(fixed["pose_graph"]["window_sigmas"].get<double>(), 0.0);
    // Headings from the walls' directions by default; --direction-sigma 0: none.
    EXPECT_NEAR(summary["pose_graph"]["direction_sigma_deg"].get<double>(), PoseGraphOptions{}.direction_sigma_rad * 180.0 / M_PI, 1e-9);
    EXPECT_GT(summary["pose_graph"]["direction_matches"].get<int>(), 0);
    EXPECT_EQ(fixed["pose_graph"]["direction_matches"], summary["pose_graph"]["direction_matches"]);
    ASSERT_EQ(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/no_directions", "--correct-poses", "--pose-graph",
                        "--direction-sigma", "0"}), 0);
    std::ifstream no_directions_in(run + "/no_directions/summary.json");
    const nlohmann::json no_directions = nlohmann::json::parse(no_directions_in);
    EXPECT_EQ(no_directions["pose_graph"]["direction_matches"].get<int>(), 0);
    EXPECT_EQ(no_directions["pose_graph"]["rejected_directions"].get<int>(), 0);
    // Given odometry this noisy, the sub-maps are made again as short as --min-submap-rings
    // allows; --min-submap-rings 0 keeps --submap-rings.
    for (const auto& [min_rings, expected] : {std::pair<std::string, int>{"20", 20}, {"0", PoseGraphOptions{}.submap_rings}}) {
      const std::string out = run + "/noisy_" + min_rings;
      ASSERT_EQ(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", out, "--correct-poses", "--pose-graph", "--correction-noise",
                          "0.03,0.03,0.03,0.03", "--min-submap-rings", min_rings}), 0);
      std::ifstream in_summary(out + "/summary.json");
      EXPECT_EQ(nlohmann::json::parse(in_summary)["pose_graph"]["submap_rings"].get<int>(), expected) << min_rings;
    }
    EXPECT_NE(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/bad", "--correct-poses", "--min-submap-rings", "20"}), 0);
    EXPECT_NE(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/bad", "--correct-poses", "--direction-sigma", "3"}), 0);
    EXPECT_NE(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/bad", "--correct-poses", "--no-echo-directions"}), 0);
    EXPECT_NE(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/bad", "--correct-poses", "--no-echo-planes"}), 0);
    EXPECT_NE(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/bad", "--correct-poses", "--pose-graph", "--direction-sigma", "-1"}), 0);
    EXPECT_FALSE(std::filesystem::exists(run + "/bad"));
    // The consistency check: reported, and its verdict follows its figures; off on request. With
    // the echoes' planes the noise of this drifting run is estimated above check_below_noise, and
    // the check is skipped; with the learned maps' directions alone it runs.
    const nlohmann::json& pg = summary["pose_graph"];
    EXPECT_TRUE(pg["echo_directions"].get<bool>());
    EXPECT_TRUE(pg["echo_planes"].get<bool>());
    EXPECT_GT(pg["plane_matches"].get<int>(), 0);
    EXPECT_GE(pg["odometry_noise"][0].get<double>(), PoseGraphOptions{}.check_below_noise);
    EXPECT_FALSE(pg["consistency_checked"].get<bool>());
    EXPECT_FALSE(pg["kept_odometry"].get<bool>());
    const auto poseGraphSummary = [&](const std::string& name) {
      return nlohmann::json::parse(readTextFile(run + "/" + name + "/summary.json"))["pose_graph"];
    };
    ASSERT_EQ(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/learned", "--correct-poses", "--pose-graph",
                        "--no-echo-directions"}), 0);
    const nlohmann::json learned = poseGraphSummary("learned");
    EXPECT_FALSE(learned["echo_directions"].get<bool>());
    EXPECT_FALSE(learned["echo_planes"].get<bool>());
    EXPECT_EQ(learned["plane_matches"].get<int>(), 0);
    EXPECT_NEAR(learned["direction_sigma_deg"].get<double>(), 1.2, 1e-9);
    EXPECT_TRUE(learned["consistency_checked"].get<bool>());
    EXPECT_EQ(learned["kept_odometry"].get<bool>(),
              !(learned["consistency_corrected"].get<double>() > learned["consistency_odometry"].get<double>()));
    ASSERT_EQ(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/no_planes", "--correct-poses", "--pose-graph",
                        "--no-echo-planes"}), 0);
    const nlohmann::json no_planes = poseGraphSummary("no_planes");
    EXPECT_TRUE(no_planes["echo_directions"].get<bool>());
    EXPECT_FALSE(no_planes["echo_planes"].get<bool>());
    EXPECT_EQ(no_planes["plane_matches"].get<int>(), 0);
    ASSERT_EQ(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/unchecked", "--correct-poses", "--pose-graph",
                        "--no-consistency-check"}), 0);
    std::ifstream unchecked_in(run + "/unchecked/summary.json");
    const nlohmann::json unchecked = nlohmann::json::parse(unchecked_in);
    EXPECT_FALSE(unchecked["pose_graph"]["consistency_checked"].get<bool>());
    EXPECT_FALSE(unchecked["pose_graph"]["kept_odometry"].get<bool>());
    const auto unchecked_j = evalJson({"eval", "--map", run + "/unchecked/map.yaml", "--truth", dir + "/plant/truth.yaml", "--trajectory",
                                       run + "/truth_path.txt", "--estimated-trajectory", run + "/unchecked/trajectory.txt"});
    EXPECT_NE(unchecked_j["rms_position_error_m"].get<double>(), rms[1]);  // the graph's poses, not odometry's
    EXPECT_FALSE(std::filesystem::exists(run + "/bad"));
  }

  // --poses: each ring at the pose a file gives at the ring's time. At the true path the
  // drifting run maps about as well as the exact one, and trajectory.txt is the true path; at
  // the pose graph's own trajectory.txt, the graph's map comes out again. A file that is not a
  // trajectory, or that leaves rings without a pose, is refused before anything is written.
  {
    const std::string run = dir + "/run1";
    ASSERT_EQ(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/at_truth", "--poses", run + "/truth_path.txt"}), 0);
    const auto score = [&](const std::string& name) {
      return evalJson({"eval", "--map", name + "/map.yaml", "--truth", dir + "/plant/truth.yaml", "--trajectory", run + "/truth_path.txt",
                       "--estimated-trajectory", name + "/trajectory.txt"});
    };
    const auto at_truth = score(run + "/at_truth"), raw = score(run + "/map"), exact = score(dir + "/run0/map");
    const auto graph = score(run + "/graph");
    std::printf("[ figures  ] odometry noise 0.03, balanced accuracy at odometry's poses %.4f, at the true path (--poses) %.4f, "
                "exact odometry's run %.4f\n",
                raw["balanced_accuracy"].get<double>(), at_truth["balanced_accuracy"].get<double>(), exact["balanced_accuracy"].get<double>());
    EXPECT_LT(at_truth["rms_position_error_m"].get<double>(), 1e-4);
    EXPECT_LT(at_truth["rms_heading_error_deg"].get<double>(), 1e-3);
    EXPECT_GT(at_truth["balanced_accuracy"].get<double>(), raw["balanced_accuracy"].get<double>() + 0.05);
    EXPECT_NEAR(at_truth["balanced_accuracy"].get<double>(), exact["balanced_accuracy"].get<double>(), 0.01);
    EXPECT_EQ(at_truth["trajectory_poses"], raw["trajectory_poses"]);  // every ring, once
    EXPECT_NE(firstLine(run + "/at_truth/trajectory.txt").find("given by"), std::string::npos);
    const nlohmann::json summary = nlohmann::json::parse(readTextFile(run + "/at_truth/summary.json"));
    EXPECT_EQ(summary["poses_file"].get<std::string>(), run + "/truth_path.txt");
    EXPECT_EQ(summary["readings_used"], nlohmann::json::parse(readTextFile(run + "/map/summary.json"))["readings_used"]);
    // The same path with stamps as ROS writes them (seconds since 1970): the same poses.
    {
      const std::string header = firstLine(run + "/map/trajectory.txt");
      const double start = std::stod(header.substr(header.rfind(" at ") + 4));
      ASSERT_GT(start, 1e8) << header;
      std::ofstream stamped(run + "/truth_stamped.txt");
      stamped << std::fixed << std::setprecision(6);
      for (const TimedPose& p : loadTimedTrajectory(run + "/truth_path.txt"))
        stamped << start + p.t << " " << p.pose.x << " " << p.pose.y << " " << p.pose.phi << "\n";
    }
    ASSERT_EQ(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/at_stamps", "--poses", run + "/truth_stamped.txt"}), 0);
    const auto at_stamps = score(run + "/at_stamps");
    EXPECT_LT(at_stamps["rms_position_error_m"].get<double>(), 1e-4);
    EXPECT_NEAR(at_stamps["balanced_accuracy"].get<double>(), at_truth["balanced_accuracy"].get<double>(), 1e-4);
    ASSERT_EQ(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/at_graph", "--poses", run + "/graph/trajectory.txt"}), 0);
    const auto at_graph = score(run + "/at_graph");
    EXPECT_NEAR(at_graph["balanced_accuracy"].get<double>(), graph["balanced_accuracy"].get<double>(), 1e-4);
    EXPECT_NEAR(at_graph["rms_position_error_m"].get<double>(), graph["rms_position_error_m"].get<double>(), 1e-5);
    // Refused: no such file, a line that is not 't x y phi', time going backwards, rings beyond
    // the file's times, and --poses with --correct-poses.
    const auto truth = loadTimedTrajectory(run + "/truth_path.txt");
    const std::string bad_dir = test::scratchDir("bad_poses");
    auto write = [&](const std::string& name, const std::string& text) {
      std::ofstream(bad_dir + "/" + name) << text;
      return bad_dir + "/" + name;
    };
    std::ostringstream first_half;
    for (size_t k = 0; k < truth.size() / 2; ++k)
      first_half << truth[k].t << " " << truth[k].pose.x << " " << truth[k].pose.y << " " << truth[k].pose.phi << "\n";
    for (const std::string& file : {bad_dir + "/missing.txt", write("three.txt", "0 1 2\n"), write("word.txt", "0 1 2 north\n"),
                                    write("backwards.txt", "1 0 0 0\n0.5 0 0 0\n"), write("half.txt", first_half.str())}) {
      EXPECT_NE(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/bad", "--poses", file}), 0) << file;
      EXPECT_FALSE(std::filesystem::exists(run + "/bad")) << file;
    }
    EXPECT_NE(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/bad", "--correct-poses", "--poses", run + "/truth_path.txt"}), 0);
    EXPECT_FALSE(std::filesystem::exists(run + "/bad"));
  }

  // --correction-lag reaches the matcher: the lagged match places the rings elsewhere than the
  // match against the map as it is; without --correct-poses it is refused.
  {
    const std::string run = dir + "/run1";
    ASSERT_EQ(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/matched", "--correct-poses"}), 0);
    ASSERT_EQ(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/lagged", "--correct-poses", "--correction-lag", "10"}), 0);
    const auto matched = loadTimedTrajectory(run + "/matched/trajectory.txt");
    const auto lagged = loadTimedTrajectory(run + "/lagged/trajectory.txt");
    ASSERT_EQ(matched.size(), lagged.size());
    double apart = 0.0;
    for (size_t k = 0; k < matched.size(); ++k) {
      apart = std::max(apart, std::hypot(matched[k].pose.x - lagged[k].pose.x, matched[k].pose.y - lagged[k].pose.y));
    }
    std::printf("[ figures  ] --correction-lag 10 against 0: poses up to %.4f m apart over %zu rings\n", apart, matched.size());
    EXPECT_GT(apart, 0.001);
    EXPECT_NE(cli::run({"map", "--rawlog", run + "/run.rawlog", "--out", run + "/bad", "--correction-lag", "10"}), 0);
    EXPECT_FALSE(std::filesystem::exists(run + "/bad"));
  }

  // The network asked on a finer local grid (6 cm, 48 x 48, the footprint still 48 cm) maps
  // the same plant as well, with walls at least as thin; a cell size out of range is refused.
  const std::string run = dir + "/run0";
  ASSERT_EQ(cli::run({"map", "--rawlog", run + "/run.rawlog", "--local-map-cell-size", "0.06", "--out", run + "/map_fine"}), 0);
  const auto coarse = evalJson({"eval", "--map", run + "/map/map.yaml", "--truth", dir + "/plant/truth.yaml", "--trajectory",
                                run + "/truth_path.txt"});
  const auto fine = evalJson({"eval", "--map", run + "/map_fine/map.yaml", "--truth", dir + "/plant/truth.yaml", "--trajectory",
                              run + "/truth_path.txt"});
  std::printf("[ figures  ] plant2, local map 12 cm / 6 cm: balanced accuracy %.3f / %.3f, wall precision %.3f / %.3f\n",
              coarse["balanced_accuracy"].get<double>(), fine["balanced_accuracy"].get<double>(),
              coarse["wall_precision"].get<double>(), fine["wall_precision"].get<double>());
  EXPECT_NEAR(fine["balanced_accuracy"].get<double>(), coarse["balanced_accuracy"].get<double>(), 0.02);
  EXPECT_GE(fine["wall_precision"].get<double>(), coarse["wall_precision"].get<double>() - 0.005);
  EXPECT_NE(cli::run({"map", "--rawlog", run + "/run.rawlog", "--local-map-cell-size", "0", "--out", run + "/map_bad"}), 0);
}


// Starts SONAR_NN_EXECUTABLE with `args`.
pid_t start(const std::vector<std::string>& args) {
  std::vector<char*> argv{const_cast<char*>(SONAR_NN_EXECUTABLE)};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    if (!freopen("/dev/null", "w", stdout)) _exit(126);
    execv(SONAR_NN_EXECUTABLE, argv.data());
    _exit(127);
  }
  return pid;
}

// Runs it to the end; returns its exit status.
int runToEnd(const std::vector<std::string>& args) {
  int status = 0;
  waitpid(start(args), &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Runs it and kills it (SIGKILL) as soon as a temporary file (name.tmp.PID) whose name is
// not in `seen` shows up in `dir`: mid-write. Returns that file's name (then in `seen`), or
// "" when it finished first.
std::string killMidWrite(const std::vector<std::string>& args, const std::string& dir, std::set<std::string>& seen) {
  const pid_t pid = start(args);
  const std::string suffix = ".tmp." + std::to_string(pid);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) != pid) {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      const size_t at = name.find(suffix);
      if (at == std::string::npos || seen.count(name.substr(0, at))) continue;
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      seen.insert(name.substr(0, at));
      std::filesystem::remove(e.path());  // what a killed writer leaves behind
      return name.substr(0, at);
    }
  }
  return "";
}

// A `map` or `train` killed while it writes an output leaves every output it had written
// before intact: each file is the previous run's (byte for byte: the same input gives the same
// output), never a part. Each run is killed the moment it starts writing a file it had not
// been killed on yet.
TEST(Commands, KilledMidWriteLeavesThePreviousOutputsIntact) {
  const std::string dir = test::scratchDir("kill");
  ASSERT_EQ(cli::run({"plant", "--preset", "plant2", "--out", dir + "/plant"}), 0);
  ASSERT_EQ(cli::run({"simulate", "--plant", dir + "/plant/plant.yaml", "--out", dir + "/run"}), 0);
  // A large, fine map (7.6 M cells), so that the big files take a while to write.
  const std::vector<std::string> map_args{"map", "--rawlog", dir + "/run/run.rawlog", "--margin", "25", "--resolution", "0.02",
                                          "--out", dir + "/map"};
  ASSERT_EQ(runToEnd(map_args), 0);
  const std::vector<std::string> files{"map.png", "map.yaml", "map.pgm", "map.gridmap.gz", "trajectory.txt"};
  std::map<std::string, std::string> reference;
  for (const auto& f : files) reference[f] = readTextFile(dir + "/map/" + f);
  std::set<std::string> seen;
  std::string killed_on;
  int intact = 0;
  // A kill can come too late on a loaded machine (the file was renamed first): the run then
  // finished, its outputs are the same again, and the next run tries the same file anew.
  for (int attempt = 0; attempt < 12 && seen.size() < files.size() + 1; ++attempt) {
    const std::string f = killMidWrite(map_args, dir + "/map", seen);
    if (!f.empty()) killed_on += " " + f;
    bool all = true;
    for (const auto& g : files) all &= readTextFile(dir + "/map/" + g) == reference[g];
    all &= nlohmann::json::accept(readTextFile(dir + "/map/summary.json"));
    if (!f.empty()) intact += all;
    EXPECT_TRUE(all) << (f.empty() ? "after a complete run" : "after a kill while writing " + f);
  }
  // The model file of `train`, killed while writing it, is a whole model.
  const std::string model_dir = dir + "/model";
  makeDirectories(model_dir);
  const std::vector<std::string> train_args{"train",        "--plants", "2", "--epochs", "2", "--test-plants", "0",
                                            "--out", model_dir + "/model.yaml"};
  ASSERT_EQ(runToEnd(train_args), 0);
  bool train_killed = false;
  for (int attempt = 0; attempt < 10 && !train_killed; ++attempt) {
    const std::string before = readTextFile(model_dir + "/model.yaml");  // its provenance dates each run
    std::set<std::string> seen_train;
    train_killed = !killMidWrite(train_args, model_dir, seen_train).empty();
    if (!train_killed) continue;
    // The previous model, or (the kill landing just after the rename) the whole new one.
    const std::string after = readTextFile(model_dir + "/model.yaml");
    EXPECT_NO_THROW(loadSensorNet(model_dir + "/model.yaml"));
    std::printf("[ figures  ] train killed while writing: the file is %s\n", after == before ? "the previous model" : "the new model, whole");
  }
  std::printf("[ figures  ] map killed while writing:%s; %d of %zu left every file intact; train killed while writing: %s\n",
              killed_on.c_str(), intact, seen.size(), train_killed ? "yes" : "no");
  EXPECT_GE(seen.size(), 2u);  // at least the big ones: map.pgm, map.gridmap.gz
  EXPECT_EQ(intact, static_cast<int>(seen.size()));
  EXPECT_TRUE(train_killed);
  EXPECT_NO_THROW(loadSensorNet(model_dir + "/model.yaml"));
}

}  // namespace
}  // namespace sonar_nn
