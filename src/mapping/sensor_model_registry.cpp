#include "sonar_nn_mapping/mapping/sensor_model_registry.h"

#include <mrpt/config/CConfigFile.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>

#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/params_path.h"
#include "sonar_nn_mapping/mapping/cone_model.h"
#include "sonar_nn_mapping/mapping/mlp_model.h"
#include "sonar_nn_mapping/mapping/oracle_model.h"
#include "sonar_nn_mapping/mapping/rsl_model.h"
#include "sonar_nn_mapping/mapping/sonar_grid_map.h"

namespace sonar_nn {
namespace {

// The occlusion a request asks for, or the model's default.
double occlusionFor(const SensorModelRequest& r, double model_default) {
  return r.settings.occlusion_log_odds >= 0.0 ? r.settings.occlusion_log_odds : model_default;
}

// Footprint clearing as a request asks for it, or the model's default.
bool clearingFor(const SensorModelRequest& r, bool model_default) {
  return r.settings.footprint_clearing >= 0 ? r.settings.footprint_clearing > 0 : model_default;
}

// A local-map inserter with the request's settings, the model's defaults elsewhere: the
// learned model's are kDefaultOcclusionLogOdds, footprint clearing and kDefaultExplainAway,
// the other models are mapped as published (all three off).
std::shared_ptr<RingInserter> localMapInserter(std::shared_ptr<const InverseSensorModel> model, const SensorModelRequest& r,
                                               bool learned) {
  auto inserter = std::make_shared<LocalMapInserter>(std::move(model), occlusionFor(r, learned ? kDefaultOcclusionLogOdds : 0.0),
                                                     clearingFor(r, learned));
  const double explain = r.settings.explain_away >= 0.0 ? r.settings.explain_away : (learned ? kDefaultExplainAway : 0.0);
  inserter->setExplainAway(explain, r.robot.beam.main_lobe_half_angle_rad);
  return inserter;
}

template <typename Model>
std::shared_ptr<RingInserter> onLocalMap(const SensorModelRequest& r) {
  return localMapInserter(std::make_shared<Model>(r.robot, r.geometry), r, false);
}

// The network of a file, parsed once while the file is unchanged: copies of a map (a
// particle filter makes one per particle) configure themselves from the same file.
SensorNet loadSensorNetCached(const std::string& file) {
  namespace fs = std::filesystem;
  static std::mutex mutex;
  static std::map<std::string, std::pair<fs::file_time_type, SensorNet>> cache;
  std::error_code ec;
  const fs::file_time_type stamp = fs::last_write_time(file, ec);
  if (ec) return loadSensorNet(file);  // let the loader name the problem
  const std::lock_guard<std::mutex> lock(mutex);
  const auto it = cache.find(file);
  if (it != cache.end() && it->second.first == stamp) return it->second.second;
  SensorNet net = loadSensorNet(file);
  cache[file] = {stamp, net};
  return net;
}

std::string networkFileFor(const RobotConfig& robot, const std::string& nn_model_file) {
  return nn_model_file.empty() ? shippedNetworkFor(robot.name) : givenOrShipped(nn_model_file, kShippedNetworkFile);
}

std::shared_ptr<RingInserter> makeMlp(const SensorModelRequest& r) {
  const std::string file = networkFileFor(r.robot, r.nn_model_file);
  SensorNet net = loadSensorNetCached(file);
  if (r.settings.dead_zone >= 0.0) {
    // A dead zone given alone replaces the file's on both sides.
    net.output_dead_zone = r.settings.dead_zone;
    net.output_dead_zone_occupied = -1.0;
  }
  if (r.settings.dead_zone_occupied >= 0.0) net.output_dead_zone_occupied = r.settings.dead_zone_occupied;
  return localMapInserter(std::make_shared<MlpInverseModel>(std::move(net), r.robot, r.geometry, file), r, true);
}

std::shared_ptr<RingInserter> makeMrptTuned(const SensorModelRequest& r) {
  const std::string file = shippedParamsFile("mrpt_tuned.ini");
  if (!std::filesystem::exists(file)) throw InputError(file + ": no such file (run 'sonar_nn tune-mrpt' to make it)");
  mrpt::maps::COccupancyGridMap2D::TInsertionOptions options;
  options.loadFromConfigFile(mrpt::config::CConfigFile(file), "mrpt_tuned_insertOpts");
  return std::make_shared<MrptStockInserter>(r.robot, options, "mrpt-tuned");
}

std::shared_ptr<RingInserter> makeOracle(const SensorModelRequest& r) {
  return localMapInserter(std::make_shared<OracleInverseModel>(*r.plant, r.robot, r.geometry), r, false);
}

// The built-in models, in the order tables list them.
std::vector<SensorModelEntry> builtinModels() {
  return {
      {"mlp", "the learned model: the network on the 24 x 24 local map, Eq. 4, Bayes", true, false, "", makeMlp},
      {"mrpt", "MRPT's stock sonar insertion (COccupancyGridMap2D, CObservationRange) with its default options", false,
       false, "", [](const SensorModelRequest& r) { return std::make_shared<MrptStockInserter>(r.robot); }},
      {"mrpt-tuned", "MRPT's stock insertion with options tuned on training plants", false, false, "mrpt_tuned.ini",
       makeMrptTuned},
      {"rsl", "ROS costmap range_sensor_layer's analytic cone model (Ribo & Pinz)", false, false, "",
       onLocalMap<RangeSensorLayerModel>},
      {"cone", "the classic cone model (Elfes / Moravec, Probabilistic Robotics Table 9.2)", false, false, "",
       onLocalMap<ConeInverseModel>},
      {"oracle", "ideal ranges ray-cast in the true plant: the upper limit of a path's map", false, true, "", makeOracle},
  };
}

std::vector<SensorModelEntry>& registry() {
  static std::vector<SensorModelEntry> models = builtinModels();
  return models;
}

// The entry of that name, or nullptr.
const SensorModelEntry* lookup(const std::string& name) {
  for (const auto& e : registry()) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

std::string needsText(const SensorModelEntry& e) {
  std::vector<std::string> needs;
  if (e.needs_network) needs.push_back("a network file");
  if (e.needs_plant) needs.push_back("the true plant");
  if (!e.params_file.empty()) needs.push_back("params/" + e.params_file);
  std::string s;
  for (const auto& n : needs) s += (s.empty() ? "" : ", ") + n;
  return s.empty() ? "" : " (needs " + s + ")";
}

}  // namespace

void registerSensorModel(SensorModelEntry entry) {
  if (entry.name.empty() || !entry.make) throw std::logic_error("a sensor model needs a name and a factory");
  if (lookup(entry.name)) throw std::logic_error("sensor model '" + entry.name + "' is registered twice");
  registry().push_back(std::move(entry));
}

const std::vector<SensorModelEntry>& sensorModels() { return registry(); }

const SensorModelEntry& findSensorModel(const std::string& name) {
  if (const SensorModelEntry* e = lookup(name)) return *e;
  throw InputError("unknown sensor model '" + name + "' (known: " + sensorModelNames() + ")");
}

std::string sensorModelNames(bool live_only) {
  std::string s;
  for (const auto& e : registry()) {
    if (live_only && e.needs_plant) continue;
    s += (s.empty() ? "" : ", ") + e.name;
  }
  return s;
}

void checkLiveSensorModel(const std::string& name, const std::string& where) {
  const SensorModelEntry* e = lookup(name);
  if (!e) {
    throw InputError(where + ": unknown sensor model '" + name + "' (live mapping accepts: " + sensorModelNames(true) + ")");
  }
  if (e->needs_plant) {
    throw InputError(where + ": sensor model '" + name + "' needs the true plant, which a live robot does not have; use one of: " +
                     sensorModelNames(true));
  }
}

std::string sensorModelHelp(const std::string& indent) {
  std::string s;
  for (const auto& e : registry()) s += indent + e.name + ": " + e.description + needsText(e) + "\n";
  return s;
}

std::shared_ptr<RingInserter> makeInserter(const std::string& model, const RobotConfig& robot,
                                           const std::string& nn_model_file, const LocalMapGeometry& geometry,
                                           const Plant* plant, const ModelSettings& settings) {
  const SensorModelEntry& e = findSensorModel(model);
  if (!(settings.dead_zone < 0.5)) throw InputError("the output dead zone must be in [0, 0.5)");
  if (!(settings.dead_zone_occupied < 0.5)) throw InputError("the occupied side's output dead zone must be in [0, 0.5)");
  if (!std::isfinite(settings.occlusion_log_odds)) throw InputError("the occlusion threshold must be a finite log-odds");
  if (!std::isfinite(settings.explain_away)) throw InputError("the explaining-away strength must be a finite number");
  if (e.needs_plant && !plant) {
    throw InputError("sensor model '" + model + "' needs the true plant (--plant FILE): it ray-casts the true geometry");
  }
  return e.make(SensorModelRequest{robot, nn_model_file, geometry, plant, settings});
}

std::shared_ptr<const InverseSensorModel> makeLearnedModel(const RobotConfig& robot, const std::string& nn_model_file,
                                                           const LocalMapGeometry& geometry) {
  const std::string file = networkFileFor(robot, nn_model_file);
  return std::make_shared<MlpInverseModel>(loadSensorNetCached(file), robot, geometry, file);
}

}  // namespace sonar_nn
