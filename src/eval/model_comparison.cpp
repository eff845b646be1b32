#include "sonar_nn_mapping/eval/model_comparison.h"

#include <chrono>

#include "sonar_nn_mapping/mapping/map_raster.h"
#include "sonar_nn_mapping/mapping/replay.h"
#include "sonar_nn_mapping/mapping/sensor_model_registry.h"

namespace sonar_nn {

std::vector<std::string> comparedModels() {
  std::vector<std::string> names;
  for (const auto& e : sensorModels()) names.push_back(e.name);
  return names;
}

ModelRun mapAndScoreWith(const std::vector<mrpt::obs::CObservation::Ptr>& observations, std::shared_ptr<RingInserter> inserter,
                         const RobotConfig& robot, const TruthGrid& truth, const std::vector<Vec2>& path,
                         double resolution_m, double margin_m) {
  const PoseExtent e = odometryExtent(observations, margin_m);
  SonarGridMap map(e.lo.x(), e.hi.x(), e.lo.y(), e.hi.y(), static_cast<float>(resolution_m));
  ModelRun run;
  run.model = inserter->name();
  map.configure(robot, std::move(inserter));
  const auto start = std::chrono::steady_clock::now();
  replayObservations(observations, map);
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.rings = map.stats().rings;
  run.p_occ = occupancyRaster(map);
  run.score = scoreMap(run.p_occ, truth, path);
  return run;
}

ModelRun mapAndScore(const std::vector<mrpt::obs::CObservation::Ptr>& observations, const std::string& model,
                     const RobotConfig& robot, const std::string& nn_model_file, const Plant* plant, const TruthGrid& truth,
                     const std::vector<Vec2>& path, double resolution_m, double margin_m, const ModelSettings& settings) {
  auto inserter = makeInserter(model, robot, nn_model_file, LocalMapGeometry{}, plant, settings);
  ModelRun run = mapAndScoreWith(observations, inserter, robot, truth, path, resolution_m, margin_m);
  run.model = model;
  return run;
}

}  // namespace sonar_nn
