#include "cli.h"

#include <iostream>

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

}  // namespace sonar_nn::cli
