// sonar_nn plant: build, import or check a plant and write its ground truth.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli.h"
#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/io/map_server.h"
#include "sonar_nn_mapping/common/picture.h"
#include "sonar_nn_mapping/world/plant_picture.h"
#include "sonar_nn_mapping/world/floorplan_import.h"
#include "sonar_nn_mapping/world/ground_truth.h"
#include "sonar_nn_mapping/world/plant_io.h"
#include "sonar_nn_mapping/world/presets.h"
#include "sonar_nn_mapping/world/targets.h"

namespace sonar_nn::cli {
namespace {

struct PlantOptions {
  std::string preset;
  long long random_seed = -1;
  std::string surface;
  std::string from_map;
  std::string check;
  bool list = false;
  std::string out;
  double resolution_m = 0.05;
  FloorplanImportOptions import;
};

std::string describe(const Plant& plant, const TruthGrid& truth) {
  const auto targets = derivePointTargets(plant);
  size_t corners = 0;
  for (const auto& t : targets) corners += t.kind == PointTarget::Kind::kCorner;
  const InteriorReport interior = analyseInterior(truth, plant);
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << plant.name << ": " << plant.walls.size() << " walls, "
    << plant.cylinders.size() << " cylinders, " << plant.polygons.size() << " polygons, " << plant.solids.size()
    << " solid regions; " << corners
    << " corners, " << targets.size() - corners << " edges; interior "
    << interior.free_cells * truth.resolution_m * truth.resolution_m << " m^2 in " << interior.components
    << (interior.components == 1 ? " region" : " regions");
  return s.str();
}

void runPlant(const PlantOptions& o) {
  if (o.list) {
    for (const auto& p : listPresets()) std::cout << std::left << std::setw(10) << p.name << " " << p.summary << "\n";
    return;
  }
  if (!(o.resolution_m > 0.0 && o.resolution_m <= 1.0)) throw InputError("--resolution: must be in (0, 1] metres");
  Plant plant;
  std::string source;
  if (!o.check.empty()) {
    plant = loadPlant(o.check);
    source = o.check;
  } else if (!o.preset.empty()) {
    plant = makePreset(o.preset);
    source = "preset " + o.preset;
  } else if (o.random_seed >= 0) {
    plant = makeRandomPlant(static_cast<std::uint64_t>(o.random_seed),
                            parseSurfaceMix(o.surface.empty() ? "smooth" : o.surface, "--surface"));
    source = plant.name;
  } else if (!o.from_map.empty()) {
    plant = importFloorplanFile(o.from_map, parseSurface(o.surface.empty() ? "smooth" : o.surface, "--surface"),
                                o.import);
    source = o.from_map;
  } else {
    throw InputError("give one of --preset, --random, --from-map, --check or --list (see --help)");
  }

  RasterOptions raster;
  raster.resolution_m = o.resolution_m;
  TruthGrid truth = rasteriseTruth(plant, raster);
  if (!o.from_map.empty()) {
    if (analyseInterior(truth, plant).free_cells == 0) {
      throw InputError(o.from_map + ": the imported walls enclose no interior; close the plan's gaps (or raise --gap-close)");
    }
    placeStartInOpenSpace(plant, truth);
  }
  // An imported plan passes the same validation as --check before anything is written.
  checkClosedAndConnected(plant, source, raster);
  std::cout << describe(plant, truth) << "\n";
  if (o.out.empty()) {
    if (o.check.empty()) std::cout << "(no --out given: nothing written)\n";
    return;
  }

  // Everything is computed; now write.
  const std::string plant_yaml = plantToYaml(plant);
  const cv::Mat picture = plantPicture(plant, truth);
  makeDirectories(o.out);
  writeFileAtomically(o.out + "/plant.yaml", plant_yaml);
  MapServerMeta meta;
  meta.resolution_m = truth.resolution_m;
  meta.origin = truth.origin;
  writeMapServer(o.out + "/truth.yaml", truthToGrey(truth), meta);
  writePng(o.out + "/truth.png", picture);
  std::cout << "wrote " << o.out << "/plant.yaml, truth.yaml, truth.pgm, truth.png\n";
}

}  // namespace

void addPlantCommand(CLI::App& app, Action& action) {
  auto opts = std::make_shared<PlantOptions>();
  CLI::App* cmd = app.add_subcommand("plant",
                                     "Build a plant (preset, random or imported floor plan) and write its ground truth,\n"
                                     "or check a hand-written plant file.");
  cmd->add_option("--preset", opts->preset, "A built-in plant: plant1, plant2, plant3, corridor1, corridor2 (see --list)");
  cmd->add_option("--random", opts->random_seed,
                  "A random plant from this seed (>= 0). Seeds 0-999 are for training and tuning, 1000 and up for evaluation");
  cmd->add_option("--from-map", opts->from_map, "Import a ROS map_server floor plan (YAML + PGM/PNG): occupied pixels become walls");
  cmd->add_option("--check", opts->check, "Validate a plant YAML file (format, closed and connected interior) and summarise it");
  cmd->add_flag("--list", opts->list, "List the presets, one line each");
  cmd->add_option("--surface", opts->surface,
                  "Surfaces: with --random smooth|rough|mixed; with --from-map smooth|rough|roughness in [0,1] (default: smooth)");
  cmd->add_option("--out", opts->out, "Output directory: plant.yaml, truth.yaml + truth.pgm (map_server), truth.png");
  cmd->add_option("--resolution", opts->resolution_m, "Ground-truth raster resolution in metres")->capture_default_str();
  cmd->add_option("--speckle", opts->import.speckle_m, "--from-map: drop occupied blobs smaller than this (m)")->capture_default_str();
  cmd->add_option("--gap-close", opts->import.gap_close_m, "--from-map: close gaps in walls up to this (m)")->capture_default_str();
  cmd->add_option("--simplify", opts->import.simplify_tolerance_m,
                  "--from-map: outline simplification tolerance (m)")->capture_default_str();
  auto exclusive = {cmd->get_option("--preset"), cmd->get_option("--random"), cmd->get_option("--from-map"),
                    cmd->get_option("--check"), cmd->get_option("--list")};
  for (auto* a : exclusive) {
    for (auto* b : exclusive) {
      if (a != b) a->excludes(b);
    }
  }
  cmd->callback([&action, opts] { action = [opts] { runPlant(*opts); }; });
}

}  // namespace sonar_nn::cli
