// sonar_nn eval: score a map against ground truth; sonar_nn montage: pictures side by side.
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.h"
#include "sonar_nn_mapping/eval/map_picture.h"
#include "sonar_nn_mapping/eval/map_score.h"
#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/io/map_server.h"
#include "sonar_nn_mapping/common/picture.h"
#include "sonar_nn_mapping/common/params_path.h"
#include "sonar_nn_mapping/sensor/robot_config.h"
#include "sonar_nn_mapping/world/plant_io.h"

namespace sonar_nn::cli {
namespace {

struct EvalOptions {
  std::string map;
  std::string truth;
  std::string trajectory;
  ScoreOptions score;
  std::string picture;
  std::string title;
  std::string reference_map;
  std::string estimated_trajectory;
  std::string plant;  ///< the plant's doorways; empty: plant.yaml beside the truth, if there is one
  std::string robot;  ///< its footprint radius
};

void runEval(const EvalOptions& o) {
  const LoadedMap map = loadMapServer(o.map);
  const TruthGrid truth = loadTruth(o.truth);
  const std::vector<Vec2> path = loadTrajectoryPoints(o.trajectory);
  if (!(o.score.radius_m > 0)) throw InputError("--radius: must be > 0");
  if (!(o.score.free_threshold < o.score.occupied_threshold)) throw InputError("--free-threshold must be below --occupied-threshold");
  const MapScore s = scoreMap(map.occupancy_probability, truth, path, o.score);
  nlohmann::json j;
  j["wall_recall"] = s.wall_recall;
  j["wall_precision"] = s.wall_precision;
  j["free_recall"] = s.free_recall;
  j["false_free_rate"] = s.false_free_rate;
  j["balanced_accuracy"] = s.balanced_accuracy;
  j["auc"] = s.auc;
  j["brier"] = s.brier;
  j["cells_scored"] = s.cells_scored;
  // Doorways: from the plant given, else from plant.yaml beside the truth (as `sonar_nn plant` writes them).
  std::string plant_file = o.plant;
  if (plant_file.empty()) {
    const std::filesystem::path beside = std::filesystem::path(o.truth).parent_path() / "plant.yaml";
    if (std::filesystem::exists(beside)) plant_file = beside.string();
  }
  std::vector<DoorwayScore> doorways;
  if (!plant_file.empty()) {
    const RobotConfig robot = loadRobotConfig(givenOrShipped(o.robot, kShippedRobotFile));
    doorways = scoreDoorways(map.occupancy_probability, loadPlant(plant_file), robot.robot_radius_m, o.score.free_threshold);
    j["doorways_plant"] = plant_file;
  }
  const double passable = passableShare(doorways);
  j["doorways_passable"] = std::isnan(passable) ? nlohmann::json() : nlohmann::json(passable);
  j["doorways"] = nlohmann::json::array();
  for (const DoorwayScore& d : doorways) j["doorways"].push_back({{"name", d.name}, {"width_m", d.width_m}, {"passable", d.passable}});
  if (!o.estimated_trajectory.empty()) {
    const TrajectoryError t = trajectoryError(loadTimedTrajectory(o.estimated_trajectory), loadTimedTrajectory(o.trajectory));
    if (t.poses == 0) {
      throw InputError("--estimated-trajectory: " + o.estimated_trajectory + ": no pose within the time span of " + o.trajectory);
    }
    j["trajectory_poses"] = t.poses;
    j["rms_position_error_m"] = t.rms_position_m;
    j["max_position_error_m"] = t.max_position_m;
    j["rms_heading_error_deg"] = t.rms_heading_deg;
    j["rms_position_error_aligned_m"] = t.rms_position_aligned_m;
    j["alignment_turn_deg"] = t.alignment_turn_deg;
  }
  if (!o.reference_map.empty()) {
    MapAgreement a;
    try {
      a = compareMaps(map.occupancy_probability, loadMapServer(o.reference_map).occupancy_probability);
    } catch (const InputError& e) {
      throw InputError("--reference-map: " + o.reference_map + " and " + o.map + ": " + e.what());
    }
    j["reference"] = {{"map", o.reference_map}, {"cells_known", a.cells_known}, {"mean_abs_dp", a.mean_abs_dp}, {"max_abs_dp", a.max_abs_dp}};
  }
  std::cout << j.dump(2) << std::endl;
  std::cerr << std::fixed << std::setprecision(3) << "map " << o.map << " (radius " << o.score.radius_m << " m)\n"
            << "  wall recall       " << s.wall_recall << "\n  wall precision    " << s.wall_precision
            << "\n  free recall       " << s.free_recall << "\n  false-free rate   " << s.false_free_rate
            << "\n  balanced accuracy " << s.balanced_accuracy << "\n  AUC               " << s.auc
            << "\n  Brier             " << s.brier << "\n  cells scored      " << s.cells_scored << std::endl;
  if (!doorways.empty()) {
    size_t open = 0;
    for (const DoorwayScore& d : doorways) open += d.passable;
    std::cerr << "  doorways passable " << open << " of " << doorways.size();
    for (const DoorwayScore& d : doorways) {
      if (!d.passable) std::cerr << "\n    closed: " << d.name;
    }
    std::cerr << std::endl;
  }
  if (!o.picture.empty()) {
    std::ostringstream title;
    title << (o.title.empty() ? o.map : o.title) << std::fixed << std::setprecision(2) << "  bal.acc " << s.balanced_accuracy
          << "  false-free " << s.false_free_rate;
    if (!doorways.empty()) {
      size_t open = 0;
      for (const DoorwayScore& d : doorways) open += d.passable;
      title << "  doorways " << open << "/" << doorways.size();
    }
    writePng(o.picture, mapPicture(map.occupancy_probability, truth, path, title.str(), doorways));
  }
}

void runMontage(const std::vector<std::string>& inputs, const std::string& out) {
  std::vector<cv::Mat> pictures;
  for (const auto& f : inputs) {
    cv::Mat m = cv::imread(f, cv::IMREAD_COLOR);
    if (m.empty()) throw InputError(f + ": not a readable image");
    pictures.push_back(m);
  }
  // Scale every picture to the first one's height.
  const int height = pictures.front().rows;
  for (auto& p : pictures) {
    if (p.rows != height) cv::resize(p, p, cv::Size(p.cols * height / p.rows, height), 0, 0, cv::INTER_AREA);
  }
  writePng(out, sideBySide(pictures, 12));
  std::cout << "wrote " << out << "\n";
}

}  // namespace

void addEvalCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Score a map (map_server YAML) against a plant's ground truth near the true trajectory: prints JSON\n"
      "(wall_recall, wall_precision, free_recall, false_free_rate, balanced_accuracy, auc, brier, cells_scored)\n"
      "on stdout and a table on stderr. Map and truth may differ in resolution and origin.");
  cmd->add_option("--map", o->map, "Map YAML (map_server format), e.g. DIR/map.yaml from 'sonar_nn map'")->required();
  cmd->add_option("--truth", o->truth, "Ground truth YAML from 'sonar_nn plant' (truth.yaml)")->required();
  cmd->add_option("--trajectory", o->trajectory, "True path 't x y phi' per line (truth_path.txt)")->required();
  cmd->add_option("--radius", o->score.radius_m, "Score cells within this distance of the path (m); default the local map's half width")
      ->capture_default_str();
  cmd->add_option("--occupied-threshold", o->score.occupied_threshold, "P(occ) at or above: occupied")->capture_default_str();
  cmd->add_option("--free-threshold", o->score.free_threshold, "P(occ) at or below: free")->capture_default_str();
  cmd->add_option("--wall-tolerance", o->score.wall_tolerance_m, "Wall match tolerance in metres (default: one truth cell)");
  cmd->add_option("--plant", o->plant,
                  "Plant file whose doorways are checked (default: plant.yaml beside --truth, if there is one)");
  cmd->add_option("--robot", o->robot, "Robot config for the footprint radius (default: the shipped params/b21.yaml)");
  cmd->add_option("--picture", o->picture, "Also write a PNG of the map on the truth's frame (missed walls in red)");
  cmd->add_option("--title", o->title, "Title for --picture");
  cmd->add_option("--estimated-trajectory", o->estimated_trajectory,
                  "The poses a map was made with ('t x y phi', e.g. DIR/trajectory.txt from 'sonar_nn map'): adds\n"
                  "rms_position_error_m, max_position_error_m and rms_heading_error_deg against --trajectory, and\n"
                  "rms_position_error_aligned_m, the position error left after the turn and shift that best fit the\n"
                  "estimated path onto the true one (alignment_turn_deg, counter-clockwise positive): the path's own\n"
                  "shape error, without the turn of the whole map");
  cmd->add_option("--reference-map", o->reference_map,
                  "Another map of the same recording (same size and resolution): adds 'reference' with the mean and\n"
                  "max |P - P_ref| over the cells either map knows");
  cmd->callback([&action, o] { action = [o] { runEval(*o); }; });

  auto inputs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  CLI::App* montage = app.add_subcommand("montage", "Put PNG pictures side by side (scaled to the first one's height).");
  montage->add_option("--out", *out, "Output PNG")->required();
  montage->add_option("pictures", *inputs, "Input pictures, left to right")->required();
  montage->callback([&action, inputs, out] { action = [inputs, out] { runMontage(*inputs, *out); }; });
}

}  // namespace sonar_nn::cli
