// sonar_nn train: learn the inverse sensor model from simulated plants.
#include <chrono>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli.h"
#include "options.h"
#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/common/params_path.h"
#include "sonar_nn_mapping/mapping/cone_model.h"
#include "sonar_nn_mapping/mapping/mlp_model.h"
#include "sonar_nn_mapping/eval/local_map_quality.h"
#include "sonar_nn_mapping/nn/training.h"
#include "sonar_nn_mapping/world/presets.h"

namespace sonar_nn::cli {
namespace {

constexpr std::uint64_t kFirstTestSeed = kFirstEvaluationSeed;

struct TrainCliOptions {
  std::string robot;
  std::string out;
  std::uint64_t seed = 1;
  int epochs = TrainingOptions{}.epochs;
  std::string hidden = "32,32";
  std::string activation = "tanh";
  std::string encoding = "mirrored";
  int plants = TrainingOptions{}.train_plants;
  int views = TrainingOptions{}.views_per_plant;
  int near_wall_obstacles = TrainingOptions{}.near_wall_obstacles;
  int test_plants = 5;
  double dead_zone = kDefaultOutputDeadZone;
};

std::vector<int> parseHidden(const std::string& text) {
  std::vector<int> sizes;
  for (long long v : parseWholeNumberList(text, "--hidden")) sizes.push_back(static_cast<int>(v));
  return sizes;
}

std::string fixed(double v, int digits = 3) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

void runTrain(const TrainCliOptions& c) {
  const RobotConfig robot = loadRobotConfig(givenOrShipped(c.robot, kShippedRobotFile));
  if (c.views < 1) throw InputError("--views: must be >= 1");
  if (c.near_wall_obstacles < 0 || c.near_wall_obstacles > 20) throw InputError("--near-wall-obstacles: must be in [0, 20]");
  if (c.test_plants < 0 || c.test_plants > 100) throw InputError("--test-plants: must be in [0, 100]");
  TrainingOptions o;
  o.seed = c.seed;
  o.epochs = c.epochs;
  o.hidden = parseHidden(c.hidden);
  o.activation = parseActivation(c.activation);
  o.encoding = parseEncoding(c.encoding);
  o.train_plants = c.plants;
  o.validation_plants = std::max(2, c.plants / 4);
  o.views_per_plant = c.views;
  o.near_wall_obstacles = c.near_wall_obstacles;
  checkOutputFile(c.out, "--out");

  const auto started = std::chrono::steady_clock::now();
  std::cout << "train: robot " << robot.name << " (" << robot.sonars.size() << " sonars), encoding "
            << encodingName(o.encoding) << ", hidden " << c.hidden << " " << c.activation << ", seed " << o.seed << std::endl;
  SensorNet model = trainSensorNet(
      robot, o, [](const std::string& s) { std::cout << s << std::endl; },
      [&](const EpochReport& r) {
        std::cout << "  epoch " << std::setw(2) << r.epoch << "/" << o.epochs << ": train loss " << fixed(r.train_loss, 4)
                  << ", validation loss " << fixed(r.validation_loss, 4) << ", validation accuracy "
                  << fixed(r.validation_accuracy) << (r.improved ? "  *" : "") << std::endl;
      });

  if (c.test_plants > 0) {
    // Held-out test plants (seeds from 1000, never used in training or model selection),
    // the same layouts once with smooth and once with rough walls.
    const MlpInverseModel mlp(model, robot, o.geometry);
    const ConeInverseModel cone(robot, o.geometry);
    std::cout << "test plants: random seeds " << kFirstTestSeed << "-" << kFirstTestSeed + c.test_plants - 1
              << ", smooth and rough; observable cells of the local map\n";
    std::cout << "  surface  model  accuracy  balanced  AUC    cells\n";
    for (const HeldOutScore& s : scoreOnTestPlants({&mlp, &cone}, robot, o.geometry, c.test_plants, o.views_per_plant)) {
      const LocalMapQuality& q = s.quality;
      const std::string key = "test_" + surfaceMixName(s.surface) + "_" + s.model;
      model.provenance.emplace_back(key + "_accuracy", fixed(q.accuracy, 4));
      model.provenance.emplace_back(key + "_balanced_accuracy", fixed(q.balanced_accuracy, 4));
      model.provenance.emplace_back(key + "_auc", fixed(q.auc, 4));
      std::cout << "  " << std::left << std::setw(8) << surfaceMixName(s.surface) << " " << std::setw(6) << s.model << std::right
                << " " << fixed(q.accuracy) << "     " << fixed(q.balanced_accuracy) << "     " << fixed(q.auc) << "  " << q.cells
                << "\n";
    }
    model.provenance.emplace_back("test_plants", "random seeds " + std::to_string(kFirstTestSeed) + "-" +
                                                     std::to_string(kFirstTestSeed + c.test_plants - 1) + ", smooth and rough");
  }
  std::ostringstream command;
  command << "sonar_nn train --robot " << (c.robot.empty() ? "params/b21.yaml" : c.robot) << " --seed " << c.seed
          << " --epochs " << c.epochs << " --hidden " << c.hidden << " --plants " << c.plants << " --views " << c.views
          << " --near-wall-obstacles " << c.near_wall_obstacles
          << " --activation " << c.activation << " --encoding " << c.encoding << " --dead-zone " << c.dead_zone;
  model.provenance.emplace_back("command", command.str());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  model.provenance.emplace_back("total_seconds", fixed(seconds, 1));
  model.output_dead_zone = c.dead_zone;
  makeDirectories(parentDirectory(c.out));
  saveSensorNet(c.out, model);
  std::cout << "wrote " << c.out << " (" << fixed(seconds, 1) << " s)\n"
            << readerNotice(c.out, robot.name + "_mlp.yaml", "the mlp model for robot " + robot.name);
}

}  // namespace

void addTrainCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<TrainCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "train",
      "Train the learned inverse sensor model (MLP) from simulated random plants (seeds 0-999),\n"
      "report it on held-out test plants (seeds from 1000) next to the classic cone model, and save it.");
  cmd->add_option("--robot", o->robot, "Robot config (default: the shipped params/b21.yaml; a bare name such as p3dx.yaml: the shipped file)");
  cmd->add_option("--out", o->out, "Model file to write (YAML)")->required();
  cmd->add_option("--seed", o->seed, "Seed for initial weights, shuffling and the simulated readings")->capture_default_str();
  cmd->add_option("--epochs", o->epochs, "Maximum epochs (early stopping on validation loss)")->capture_default_str();
  cmd->add_option("--hidden", o->hidden, "Sizes of the hidden layers, comma-separated")->capture_default_str();
  cmd->add_option("--activation", o->activation, "Hidden activation: tanh, relu or sigmoid")->capture_default_str();
  cmd->add_option("--encoding", o->encoding, "Feature encoding: mirrored or ordered (see README)")->capture_default_str();
  cmd->add_option("--plants", o->plants, "Training plants (random seeds 0..N-1); validation uses N/4 from seed 500")
      ->capture_default_str();
  cmd->add_option("--views", o->views, "Robot poses sampled per plant")->capture_default_str();
  cmd->add_option("--near-wall-obstacles", o->near_wall_obstacles,
                  "Obstacles added to each training and validation plant, each a narrow passage (the robot's diameter\n"
                  "plus 0.05-0.55 m) from a wall: random plants keep theirs 0.9 m from walls")
      ->capture_default_str();
  cmd->add_option("--dead-zone", o->dead_zone,
                  "Output dead zone written into the model (outputs this near 0.5 fuse as 0.5; 0: the seed paper's)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.49));
  cmd->add_option("--test-plants", o->test_plants, "Held-out test plants per surface (seeds from 1000); 0 skips")
      ->capture_default_str();
  cmd->callback([&action, o] { action = [o] { runTrain(*o); }; });
}

}  // namespace sonar_nn::cli
