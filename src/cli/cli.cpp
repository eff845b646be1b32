#include "cli.h"

#include <iostream>
#include <sstream>

#include "sonar_nn_mapping/common/error.h"

namespace sonar_nn::cli {

int run(int argc, const char* const* argv) {
  // Named here, so that usage lines say "sonar_nn" and not the installed binary's path.
  CLI::App app{
      "sonar_nn: occupancy-grid mapping from sonar with a learned sensor model.\n"
      "Run 'sonar_nn <command> --help' for the options of each command.",
      "sonar_nn"};
  app.require_subcommand(1);
  Action action;
  addPlantCommand(app, action);
  addSimulateCommand(app, action);
  addTrainCommand(app, action);
  addMapCommand(app, action);
  addEvalCommand(app, action);
  addCompareCommand(app, action);
  addBenchCommand(app, action);
  addConvertCommand(app, action);
  // A first word that is neither an option nor a command: name it and the valid ones
  // (CLI11 alone would only say that a subcommand is required).
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      names += (names.empty() ? "" : ", ") + sub->get_name();
      known = known || sub->get_name() == argv[1];
    }
    if (!known) {
      std::cerr << "error: unknown command '" << argv[1] << "' (commands: " << names << "; see sonar_nn --help)" << std::endl;
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    action();
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}

int run(const std::vector<std::string>& args) {
  std::vector<const char*> argv{"sonar_nn"};
  for (const auto& a : args) argv.push_back(a.c_str());
  return run(static_cast<int>(argv.size()), argv.data());
}

void addModelSettingOptions(CLI::App& cmd, ModelSettings& settings) {
  cmd.add_option("--dead-zone", settings.dead_zone,
                 "Replace the network's output dead zone (0: the seed paper's configuration; default: the model file's)")
      ->check(CLI::Range(0.0, 0.49));
  cmd.add_option("--dead-zone-occupied", settings.dead_zone_occupied,
                 "Replace the dead zone of the network's outputs above 0.5 only (default: the model file's, else --dead-zone's)")
      ->check(CLI::Range(0.0, 0.49));
  std::ostringstream default_text;
  default_text << kDefaultOcclusionLogOdds;
  cmd.add_option("--occlusion", settings.occlusion_log_odds,
                 "Occlusion threshold in log-odds: a local cell whose line of sight from the robot crosses a map cell this\n"
                 "sure of being occupied is not fused, so readings say nothing behind known walls (0: off, the seed paper's\n"
                 "configuration; default " + default_text.str() + " for the learned model, off for the other models)")
      ->check(CLI::Range(0.0, 10.0));
  cmd.add_option("--footprint-clearing", settings.footprint_clearing,
                 "1: the cells under the robot's body along its path (its config's clearing_radius, else robot_radius)\n"
                 "are free and stay free, as the robot stood there; 0: the sonar alone decides there (the seed paper's\n"
                 "configuration); default 1 for the learned model, 0 for the other models")
      ->check(CLI::Range(0, 1));
  std::ostringstream explain_text;
  explain_text << kDefaultExplainAway;
  cmd.add_option("--explain-away", settings.explain_away,
                 "Explaining-away strength: where the map already holds a confident surface on a reading's arc, that\n"
                 "surface explains the echo and the arc's other cells get less occupied evidence, so gaps beside known\n"
                 "obstacles stay open (0: off, the seed paper's configuration; default " + explain_text.str() + " for the learned\n"
                 "model, off for the other models, which are mapped as published)")
      ->check(CLI::Range(0.0, 10.0));
}

}  // namespace sonar_nn::cli
