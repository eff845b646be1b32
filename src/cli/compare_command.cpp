// sonar_nn compare: every sensor model on the same log, scored on the same cells.
// sonar_nn tune-mrpt: grid-search MRPT's stock insertion options on training plants.

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli.h"
#include "options.h"
#include "sonar_nn_mapping/eval/map_picture.h"
#include "sonar_nn_mapping/eval/model_comparison.h"
#include "sonar_nn_mapping/eval/mrpt_tuning.h"
#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/io/map_server.h"
#include "sonar_nn_mapping/common/params_path.h"
#include "sonar_nn_mapping/common/picture.h"
#include "sonar_nn_mapping/io/rawlog.h"
#include "sonar_nn_mapping/mapping/sensor_model_registry.h"
#include "sonar_nn_mapping/nn/training.h"
#include "sonar_nn_mapping/sim/simulator.h"
#include "sonar_nn_mapping/world/floorplan_import.h"
#include "sonar_nn_mapping/world/plant_io.h"
#include "sonar_nn_mapping/world/presets.h"

namespace sonar_nn::cli {
namespace {

struct CompareOptions {
  std::string rawlog, truth, trajectory, plant, robot, nn_model, out;
  ModelSettings settings;
  std::string models;
  std::uint64_t seed = kDefaultSimulationSeed;
};

// A plant's simulated run, held in memory.
struct Scenario {
  std::vector<mrpt::obs::CObservation::Ptr> observations;
  TruthGrid truth;
  std::vector<Vec2> path;
  std::unique_ptr<Plant> plant;
  std::string name;
};

Scenario simulateScenario(const Plant& plant, const RobotConfig& robot, std::uint64_t seed, const std::string& dir) {
  Scenario s;
  s.name = plant.name;
  s.plant = std::make_unique<Plant>(plant);
  s.truth = rasteriseTruth(plant, RasterOptions{0.05, 0.5});
  const Trajectory t = planAutoTrajectory(plant, robot);
  SimulationOptions sim;
  sim.seed = seed;
  const SimulatedRun run = simulateRun(plant, robot, t, sim);
  for (const auto& f : run.firings) s.path.emplace_back(f.true_pose.x, f.true_pose.y);
  makeDirectories(dir);
  writeRunRawlog(dir + "/run.rawlog", run, robot);
  s.observations = readRawlog(dir + "/run.rawlog");
  return s;
}

Raster<double> truthAsProbability(const TruthGrid& truth) {
  return truth.transformed<double>([](TruthCell c) { return c == TruthCell::kOcc ? 1.0 : c == TruthCell::kFree ? 0.0 : 0.5; });
}

std::string f3(double v) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(3) << v;
  return s.str();
}

void runCompare(const CompareOptions& o) {
  const RobotConfig robot = loadRobotConfig(givenOrShipped(o.robot, kShippedRobotFile));
  checkOutputDirectory(o.out, "--out");
  const bool from_rawlog = !o.rawlog.empty();
  if (from_rawlog && (o.truth.empty() || o.trajectory.empty())) {
    throw InputError("--rawlog needs --truth and --trajectory (or give --plant alone to simulate)");
  }
  if (!from_rawlog && o.plant.empty()) throw InputError("give --rawlog with --truth and --trajectory, or --plant");
  const std::vector<std::string> models = o.models.empty() ? comparedModels() : splitList(o.models);

  Scenario s;
  if (from_rawlog) {
    s.name = o.rawlog;
    s.observations = readRawlog(o.rawlog);
    s.truth = loadTruth(o.truth);
    s.path = loadTrajectoryPoints(o.trajectory);
    // The oracle ray-casts a plant: the given one, else the walls imported from the truth raster.
    s.plant = std::make_unique<Plant>(o.plant.empty() ? importFloorplanFile(o.truth, Surface{}) : loadPlant(o.plant));
  } else {
    const Plant plant = loadPlant(o.plant);
    std::cout << "compare: simulating " << plant.name << std::endl;
    s = simulateScenario(plant, robot, o.seed, o.out);
  }

  std::vector<ModelRun> runs;
  for (const auto& m : models) {
    std::cout << "compare: mapping with " << m << std::endl;
    runs.push_back(mapAndScore(s.observations, m, robot, o.nn_model, s.plant.get(), s.truth, s.path, 0.05, 3.0, o.settings));
  }

  nlohmann::json j;
  j["source"] = s.name;
  j["cells_scored"] = runs.empty() ? 0 : runs.front().score.cells_scored;
  std::ostringstream md;
  md << "Comparison on " << s.name << " (" << (runs.empty() ? 0 : runs.front().rings) << " rings; cells within 1.44 m of the true path)\n\n"
     << "| model | wall_recall | wall_precision | free_recall | false_free_rate | balanced_accuracy | auc | brier | doorways_passable | seconds |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  std::vector<cv::Mat> pictures{mapPicture(truthAsProbability(s.truth), s.truth, s.path, "ground truth")};
  for (const auto& r : runs) {
    const MapScore& c = r.score;
    const std::vector<DoorwayScore> doors = scoreDoorways(r.p_occ, *s.plant, robot.robot_radius_m, kMapFreeThreshold);
    const double passable = passableShare(doors);
    j["models"][r.model] = {{"wall_recall", c.wall_recall}, {"wall_precision", c.wall_precision}, {"free_recall", c.free_recall},
                            {"false_free_rate", c.false_free_rate}, {"balanced_accuracy", c.balanced_accuracy},
                            {"auc", c.auc}, {"brier", c.brier}, {"cells_scored", c.cells_scored}, {"seconds", r.seconds},
                            {"rings", r.rings},
                            {"doorways_passable", std::isnan(passable) ? nlohmann::json() : nlohmann::json(passable)},
                            {"doorways", doors.size()}};
    md << "| " << r.model << " | " << f3(c.wall_recall) << " | " << f3(c.wall_precision) << " | " << f3(c.free_recall) << " | "
       << f3(c.false_free_rate) << " | " << f3(c.balanced_accuracy) << " | " << f3(c.auc) << " | " << f3(c.brier) << " | "
       << (std::isnan(passable) ? std::string("-") : f3(passable)) << " | " << f3(r.seconds) << " |\n";
    pictures.push_back(mapPicture(r.p_occ, s.truth, s.path,
                                  r.model + "  bal.acc " + f3(c.balanced_accuracy) + "  false-free " + f3(c.false_free_rate), doors));
  }
  makeDirectories(o.out);
  writeFileAtomically(o.out + "/compare.json", j.dump(2) + "\n");
  writeFileAtomically(o.out + "/compare.md", md.str());
  writePng(o.out + "/compare.png", sideBySide(pictures, 12));
  std::cout << md.str() << "wrote " << o.out << "/compare.md, compare.json, compare.png\n";
}

struct TuneOptions {
  std::string robot, out;
  std::string seeds = "20,21,22";
};

void runTune(const TuneOptions& o) {
  const RobotConfig robot = loadRobotConfig(givenOrShipped(o.robot, kShippedRobotFile));
  checkOutputFile(o.out, "--out");
  std::vector<Scenario> plants;
  std::string seed_list;
  for (const long long seed : parseWholeNumberList(o.seeds, "--seeds")) {
    const std::string text = std::to_string(seed);
    if (seed < 0 || seed >= static_cast<long long>(kFirstEvaluationSeed)) {
      throw InputError("--seeds: '" + text + "': tuning uses training seeds in [0, " + std::to_string(kFirstEvaluationSeed - 1) + "] only");
    }
    const Plant p = makeRandomPlant(static_cast<std::uint64_t>(seed), surfaceForSeed(static_cast<std::uint64_t>(seed)));
    std::cout << "tune-mrpt: simulating " << p.name << std::endl;
    plants.push_back(simulateScenario(p, robot, 1, "/tmp/sonar_nn_tune_" + std::to_string(seed)));
    seed_list += (seed_list.empty() ? "" : ", ") + text;
  }
  std::vector<MrptTuningScenario> scenarios;
  for (const auto& s : plants) scenarios.push_back(MrptTuningScenario{&s.observations, &s.truth, &s.path});
  const std::vector<MrptTuningResult> results = tuneMrptInsertion(scenarios, robot, [](size_t done, size_t total) {
    std::cout << "  tuned " << done << " of " << total << " option sets" << std::endl;
  });
  // MRPT 2.5 cannot save these options itself: write the keys its loader reads.
  const auto& best = results.front().options;
  std::ostringstream ini;
  ini << "[mrpt_tuned_insertOpts]\nmaxOccupancyUpdateCertainty=" << best.maxOccupancyUpdateCertainty
      << "\nmaxFreenessUpdateCertainty=" << best.maxFreenessUpdateCertainty << "\nmaxDistanceInsertion="
      << best.maxDistanceInsertion << "\nconsiderInvalidRangesAsFreeSpace=" << (best.considerInvalidRangesAsFreeSpace ? "true" : "false")
      << "\n";
  std::ostringstream text;
  text << "# MRPT's stock sonar insertion options, grid-searched on training plants (random seeds " << seed_list
       << "),\n# maximising the mean balanced accuracy (ties: the lower false-free rate). Made by:\n"
       << "#   sonar_nn tune-mrpt --seeds " << o.seeds << " --out " << o.out << "\n# Best five:\n";
  for (size_t i = 0; i < std::min<size_t>(5, results.size()); ++i) {
    const auto& r = results[i];
    text << "#   occ " << r.options.maxOccupancyUpdateCertainty << ", free " << r.options.maxFreenessUpdateCertainty
         << ", maxDistanceInsertion " << r.options.maxDistanceInsertion << ", invalid ranges free "
         << r.options.considerInvalidRangesAsFreeSpace << ": balanced accuracy " << f3(r.balanced) << ", false-free "
         << f3(r.false_free) << "\n";
  }
  text << ini.str();
  makeDirectories(parentDirectory(o.out));
  writeFileAtomically(o.out, text.str());
  std::cout << text.str() << "wrote " << o.out << "\n" << readerNotice(o.out, "mrpt_tuned.ini", "the mrpt-tuned model");
}

}  // namespace

void addCompareCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand(
      "compare",
      "Map one log with every sensor model (" + sensorModelNames() + "), score all on the same cells,\n"
      "and write compare.md, compare.json and compare.png (every map beside the ground truth).");
  cmd->add_option("--rawlog", o->rawlog, "Rawlog to map (with --truth and --trajectory)");
  cmd->add_option("--truth", o->truth, "Ground truth YAML (truth.yaml)");
  cmd->add_option("--trajectory", o->trajectory, "True path (truth_path.txt)");
  cmd->add_option("--plant", o->plant,
                  "Plant file: alone, simulate it (auto trajectory) and compare; with --rawlog, the oracle's geometry "
                  "(default: walls imported from --truth)");
  cmd->add_option("--models", o->models, "Comma-separated subset of the models (default: all):\n" + sensorModelHelp());
  cmd->add_option("--robot", o->robot, "Robot config (default: the shipped params/b21.yaml; a bare name such as p3dx.yaml: the shipped file)");
  addModelSettingOptions(*cmd, o->settings);
  cmd->add_option("--nn-model", o->nn_model, "Learned model (default: the shipped params/<robot name>_mlp.yaml, else b21_mlp.yaml)");
  cmd->add_option("--seed", o->seed, "Simulation seed with --plant")->capture_default_str();
  cmd->add_option("--out", o->out, "Output directory")->required();
  cmd->callback([&action, o] { action = [o] { runCompare(*o); }; });

  auto t = std::make_shared<TuneOptions>();
  CLI::App* tune = app.add_subcommand(
      "tune-mrpt", "Grid-search MRPT's stock sonar insertion options on training plants (seeds < 1000) for the mrpt-tuned model.");
  tune->add_option("--seeds", t->seeds, "Training plant seeds, comma-separated (0-999 only)")->capture_default_str();
  tune->add_option("--robot", t->robot, "Robot config (default: the shipped params/b21.yaml; a bare name such as p3dx.yaml: the shipped file)");
  tune->add_option("--out", t->out, "Options file to write (MRPT .ini), e.g. params/mrpt_tuned.ini")->required();
  tune->callback([&action, t] { action = [t] { runTune(*t); }; });
}

}  // namespace sonar_nn::cli
