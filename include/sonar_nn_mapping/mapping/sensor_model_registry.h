// The sensor models the mapper can drive, by name: one registry that the command line, the
// MRPT plugin, the comparison and the ROS node all read.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sonar_nn_mapping/sensor/local_map.h"
#include "sonar_nn_mapping/sensor/robot_config.h"
#include "sonar_nn_mapping/world/plant.h"

namespace sonar_nn {

class RingInserter;
class InverseSensorModel;

/// The learned model's occlusion threshold (log-odds; P = 0.924) unless a caller gives one:
/// see LocalMapInserter::occlude(). Chosen on validation plants (scripts/ablate_occlusion.sh).
constexpr double kDefaultOcclusionLogOdds = 2.5;

/// The learned model's explaining-away strength unless a caller gives one (see
/// LocalMapInserter::explainAway()); the other models are mapped without it, as published. On
/// validation plants (scripts/ablate_explain_away.sh) 0.3 raised the B21's balanced accuracy on
/// every surface and kept the P3-DX's within 0.001 or better, for at most 0.005 of wall recall;
/// strengths 1 and 2 open more gaps beside obstacles but cost smooth walls up to 0.014 of it.
/// Like occlusion it assumes good odometry: with drifting, uncorrected odometry 0.3 cost 0.004
/// to 0.007 of balanced accuracy.
constexpr double kDefaultExplainAway = 0.3;

/// Settings that replace a model's defaults; a negative value keeps the default.
struct ModelSettings {
  double dead_zone = -1.0;           ///< the network's output dead zone (0: the seed paper's configuration)
  double dead_zone_occupied = -1.0;  ///< that of its outputs above 0.5 only
  /// Occlusion (LocalMapInserter::occlude()): 0 off; the default is kDefaultOcclusionLogOdds
  /// for the learned model and off for the others, which are mapped as published.
  double occlusion_log_odds = -1.0;
  /// Footprint clearing (SonarGridMap::clearFootprint()): 1 on, 0 off, -1 the model's
  /// default: on for the learned model, off for the others, which are mapped as published.
  int footprint_clearing = -1;
  /// Explaining away (LocalMapInserter::explainAway()): its strength, 0 off; the default is
  /// kDefaultExplainAway for the learned model and off for the others.
  double explain_away = -1.0;
};

/// What a factory is given to build a model.
struct SensorModelRequest {
  const RobotConfig& robot;
  std::string nn_model_file;  ///< empty: the shipped network
  LocalMapGeometry geometry;
  const Plant* plant = nullptr;  ///< the true geometry, when the caller has it
  ModelSettings settings;
};

/// One sensor model: its name, a one-line description, what it needs and its factory.
struct SensorModelEntry {
  std::string name;
  std::string description;
  bool needs_network = false;  ///< reads a trained network file (--nn-model, ~nn_model)
  bool needs_plant = false;    ///< ray-casts the true plant: offline evaluation only, never live
  std::string params_file;     ///< a shipped params/ file it reads, if any
  std::function<std::shared_ptr<RingInserter>(const SensorModelRequest&)> make;
};

/// Adds a model; throws std::logic_error when the name is taken or the entry is incomplete.
void registerSensorModel(SensorModelEntry entry);

/// Registers a model from a namespace-scope object: the one line a new model needs.
struct SensorModelRegistration {
  explicit SensorModelRegistration(SensorModelEntry entry) { registerSensorModel(std::move(entry)); }
};

/// Every registered model, built-in ones first, in registration order.
const std::vector<SensorModelEntry>& sensorModels();

/// The model of that name; InputError naming the known ones otherwise.
const SensorModelEntry& findSensorModel(const std::string& name);

/// The names, comma-separated; with `live_only`, only those usable without the true plant.
std::string sensorModelNames(bool live_only = false);

/// Checks that a model can map live (it exists and needs no true plant); InputError
/// "where: ..." naming the models that can otherwise. Used by the ROS node.
void checkLiveSensorModel(const std::string& name, const std::string& where);

/// One line per model, "name: description (needs ...)", for --help texts.
std::string sensorModelHelp(const std::string& indent = "  ");

/// Builds the inserter for a model name (see sensorModels()). Throws InputError for an
/// unknown name, a missing requirement (a plant for the oracle) or a setting out of range.
std::shared_ptr<RingInserter> makeInserter(const std::string& model, const RobotConfig& robot,
                                           const std::string& nn_model_file, const LocalMapGeometry& geometry,
                                           const Plant* plant = nullptr, const ModelSettings& settings = {});

/// The learned model on its own, as an inverse sensor model (what pose correction matches,
/// whichever model fills the map): the network file given, or the robot's shipped one.
std::shared_ptr<const InverseSensorModel> makeLearnedModel(const RobotConfig& robot, const std::string& nn_model_file,
                                                           const LocalMapGeometry& geometry = {});

}  // namespace sonar_nn
