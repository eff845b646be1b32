// The `sonar_nn` command line: one executable, git-style subcommands.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "sonar_nn_mapping/mapping/sensor_model_registry.h"

namespace sonar_nn::cli {

/// Runs the command line; returns the process exit code (0 success, 2 bad input or usage,
/// 1 any other failure). Used by main() and by the tests, in process.
int run(int argc, const char* const* argv);

/// Convenience for tests: run({"plant", "--preset", "plant2", ...}).
int run(const std::vector<std::string>& args);

/// Each subcommand adds itself to the app and sets `action` to what runs when chosen.
using Action = std::function<void()>;
void addPlantCommand(CLI::App& app, Action& action);
void addSimulateCommand(CLI::App& app, Action& action);
void addTrainCommand(CLI::App& app, Action& action);
void addMapCommand(CLI::App& app, Action& action);
void addEvalCommand(CLI::App& app, Action& action);
void addCompareCommand(CLI::App& app, Action& action);
void addBenchCommand(CLI::App& app, Action& action);
void addConvertCommand(CLI::App& app, Action& action);

/// --dead-zone, --dead-zone-occupied and --occlusion, as `map` and `compare` share them.
void addModelSettingOptions(CLI::App& cmd, ModelSettings& settings);

}  // namespace sonar_nn::cli
