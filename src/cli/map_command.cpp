// sonar_nn map: replay a rawlog into an occupancy grid with a chosen sensor model.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <array>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "bag_input.h"
#include "cli.h"
#include "options.h"
#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/common/params_path.h"
#include "sonar_nn_mapping/eval/map_score.h"
#include "sonar_nn_mapping/io/rawlog.h"
#include "sonar_nn_mapping/io/map_files.h"
#include "sonar_nn_mapping/mapping/map_raster.h"
#include "sonar_nn_mapping/mapping/pose_correction.h"
#include "sonar_nn_mapping/mapping/pose_graph.h"
#include "sonar_nn_mapping/mapping/replay.h"
#include "sonar_nn_mapping/mapping/sensor_model_registry.h"
#include "sonar_nn_mapping/world/plant_io.h"

namespace sonar_nn::cli {
namespace {

// This process's peak resident memory (VmHWM), MiB; 0 when unknown.
double peakMemoryMiB() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0.0;
}

struct MapOptions {
  std::string rawlog;
  BagInput bag;
  std::string model = "mlp";
  std::string nn_model;
  std::string robot;
  std::string config;
  std::string plant;
  double resolution_m = 0.05;
  double margin_m = 3.0;
  ModelSettings settings;
  int local_map_cells = 0;       ///< 0: LocalMapGeometry's (24, the seed paper's)
  double local_map_cell_m = 0.0;  ///< 0: LocalMapGeometry's (0.12 m)
  double max_ring_rotation_deg = 0.0;  ///< 0: RingPolicy's
  bool keep_partial = false;
  bool correct_poses = false;
  std::string correction_noise;  ///< a1,a2,a3,a4; empty: PoseCorrectionOptions' defaults
  double correction_weight = -1.0;
  int correction_steps = 0;
  int correction_window = 0;
  int correction_lag = -1;  // -1: the default
  bool pose_graph = false;        ///< with correct_poses: sub-maps and a pose graph, offline
  int submap_rings = 0;           ///< 0: PoseGraphOptions' default
  int min_submap_rings = -1;      ///< < 0: PoseGraphOptions' default; 0: always submap_rings
  double submap_window = -1.0;    ///< < 0: PoseGraphOptions' default window_sigmas
  double direction_sigma_deg = -1.0;  ///< < 0: PoseGraphOptions' default direction_sigma_rad; 0: none
  bool no_consistency_check = false;
  bool no_echo_directions = false;
  bool no_echo_planes = false;
  int bias_rounds = -1;  ///< < 0: PoseGraphOptions' default
  int particles = 0;              ///< with correct_poses: > 0 runs the particle filter
  double particle_weight = -1.0;
  std::string poses;              ///< --poses: fuse each ring at the pose this file gives at its time
  std::string out;
};

// What the first pass found: the odometry's extent (to size the map), how many
// observations can be read, and where the recording starts.
struct FirstPass {
  PoseExtent extent;
  size_t observations = 0;
  std::string damage;  ///< why the log ended early (empty: read to the end)
  nlohmann::json recording;  ///< for bags: what was read, how
  std::optional<double> start_s;  ///< the first observation's time (trajectory.txt counts from it)

  void see(const mrpt::obs::CObservation& obs) {
    growExtent(extent, obs);
    ++observations;
    if (!start_s) start_s = mrpt::Clock::toDouble(obs.timestamp);
  }
};

// --poses: a file's times from this on are stamps (seconds since 1970, as ROS writes them), not
// seconds from the recording's first observation (3 years of recording).
constexpr double kAbsoluteStampS = 1e8;

// trajectory.txt: `t x y phi` per ring, the pose each ring was inserted at, t from the
// recording's first observation. Streamed to a temporary file while mapping (memory does not
// grow with the log) and copied beside the map at the end.
class TrajectoryWriter {
 public:
  /// `frame`: where the poses come from, for the header line.
  TrajectoryWriter(double start_s, const std::string& frame) : start_s_(start_s), file_(std::tmpfile()) {
    if (!file_) throw std::runtime_error("cannot open a temporary file for trajectory.txt");
    std::fprintf(file_, "# t x y phi: the pose each ring was inserted at (%s; s from the first observation at %.6f)\n",
                 frame.c_str(), start_s);
  }
  ~TrajectoryWriter() { std::fclose(file_); }
  void add(const SonarRing& ring) {
    std::fprintf(file_, "%.6f %.6f %.6f %.6f\n", ring.time_s - start_s_, ring.pose.x, ring.pose.y, ring.pose.phi);
  }
  void writeTo(const std::string& path) {
    replaceFileAtomically(path, [&](const std::string& tmp) {
      std::fflush(file_);
      std::rewind(file_);
      std::ofstream out(tmp, std::ios::binary);
      char buffer[1 << 16];
      for (size_t n; (n = std::fread(buffer, 1, sizeof buffer, file_)) > 0;) out.write(buffer, static_cast<std::streamsize>(n));
      if (!out) throw std::runtime_error(path + ": cannot be written");
    });
  }

 private:
  double start_s_;
  std::FILE* file_;
};

std::string inputName(const MapOptions& o) {
  if (!o.rawlog.empty()) return o.rawlog;
  std::string s;
  for (const auto& f : o.bag.files) s += (s.empty() ? "" : " ") + f;
  return s;
}

// What one pass over a recording gives: its observations in order (odometry observations
// set the pose of the ranges after them), ranges that have no pose (bags: TF had none at the
// message's stamp) and readings of frames that name no sonar of the robot config.
struct RecordingVisitor {
  std::function<void(const mrpt::obs::CObservation::Ptr&)> observation;
  std::function<void(const mrpt::obs::CObservationRange::Ptr&)> without_pose;
  std::function<void(size_t)> unknown_sensor_readings;
};

// One streaming pass over the rawlog or the bags. Damage is DamagedInputError, after visiting
// what came before; `recording` gets the bag's part of the summary.
void forEachInRecording(const MapOptions& o, const RobotConfig& robot, bool describe, const RecordingVisitor& v,
                        nlohmann::json* recording) {
  if (!o.rawlog.empty()) return forEachRawlogObservation(o.rawlog, v.observation);
  const nlohmann::json j = streamBag(
      o.bag, robot,
      [&](const mrpt::obs::CObservationOdometry::Ptr& odo, const mrpt::obs::CObservationRange::Ptr& range, size_t unknown) {
        if (odo) {
          v.observation(odo);
          v.observation(range);
        } else {
          v.without_pose(range);
        }
        if (unknown) v.unknown_sensor_readings(unknown);
      },
      describe);
  if (recording) *recording = j;
}

// The first pass: the odometry's extent (to size the map) and how many observations can be
// read; a damaged recording ends the pass early only with --keep-partial.
FirstPass scanRecording(const MapOptions& o, const RobotConfig& robot) {
  FirstPass p;
  RecordingVisitor v;
  v.observation = [&](const mrpt::obs::CObservation::Ptr& obs) { p.see(*obs); };
  v.without_pose = [&](const mrpt::obs::CObservationRange::Ptr&) { ++p.observations; };
  v.unknown_sensor_readings = [](size_t) {};
  try {
    forEachInRecording(o, robot, true, v, &p.recording);
  } catch (const DamagedInputError& e) {
    if (!o.keep_partial) throw InputError(std::string(e.what()) + " (use --keep-partial to map what was read)");
    p.damage = e.what();
    std::cout << "warning: " << p.damage << "; mapping the " << p.observations << " observations read before it (--keep-partial)"
              << std::endl;
  }
  p.extent = withMargin(p.extent, o.margin_m);
  if (p.extent.poses == 0) {
    throw InputError(inputName(o) + (o.rawlog.empty() ? ": no robot pose for any sonar message"
                                                      : ": no odometry in the rawlog: no pose for any reading"));
  }
  return p;
}

// The second pass: the replay itself, stopping where the first pass stopped (partial
// recordings), with progress in tenths.
void replayRecording(const MapOptions& o, const RobotConfig& robot, const FirstPass& first, SonarGridMap& map) {
  ObservationReplayer replayer(map);
  size_t fed = 0;
  int last_decile = -1;
  auto progress = [&] {
    const int decile = static_cast<int>(10.0 * fed / std::max<size_t>(first.observations, 1));
    if (decile != last_decile) std::cout << "  replay: " << decile * 10 << "%" << std::endl;
    last_decile = decile;
  };
  RecordingVisitor v;
  v.observation = [&](const mrpt::obs::CObservation::Ptr& obs) {
    if (fed++ >= first.observations) return;
    replayer.feed(*obs);
    progress();
  };
  v.without_pose = [&](const mrpt::obs::CObservationRange::Ptr& r) {
    if (fed++ >= first.observations) return;
    map.insertObservation(*r, std::nullopt);  // counted as without a pose
    progress();
  };
  v.unknown_sensor_readings = [&](size_t n) {
    for (size_t k = 0; k < n; ++k) map.offerReading(-1, 0.0, std::nullopt, 0.0);  // counted as unknown sensor
  };
  try {
    forEachInRecording(o, robot, false, v, nullptr);
  } catch (const DamagedInputError&) {
    if (first.damage.empty()) throw;  // the file changed between the passes
  }
}

nlohmann::json summaryOf(const MapOptions& o, const RobotConfig& robot, const FirstPass& first, const InsertionStats& s,
                         SonarGridMap& map, double seconds) {
  nlohmann::json summary;
  if (!o.rawlog.empty()) summary["rawlog"] = o.rawlog;
  if (!first.recording.is_null()) summary["bag"] = first.recording;
  summary["model"] = map.inserter().name();
  summary["nn_model"] = map.inserter().name() == "mlp" ? (o.nn_model.empty() ? shippedNetworkFor(robot.name) : givenOrShipped(o.nn_model, kShippedNetworkFile)) : "";
  summary["robot"] = robot.name;
  summary["observations"] = first.observations;
  summary["readings_used"] = s.readings_used;
  nlohmann::json reasons = nlohmann::json::object();
  for (std::size_t k = 0; k < static_cast<std::size_t>(SkipReason::kCount); ++k) {
    reasons[skipReasonName(static_cast<SkipReason>(k))] = s.skipped.counts[k];
  }
  summary["readings_skipped"] = s.skipped.total();
  summary["skipped_reasons"] = reasons;
  summary["readings_no_echo"] = s.no_echo;
  summary["readings_too_close"] = s.too_close;
  summary["rings"] = s.rings;
  summary["rings_dropped_for_motion"] = s.rings_dropped_for_motion;
  summary["resolution_m"] = map.getResolution();
  summary["size_cells"] = {map.getSizeX(), map.getSizeY()};
  summary["wall_clock_s"] = seconds;
  summary["peak_memory_mib"] = peakMemoryMiB();
  summary["partial"] = !first.damage.empty();
  const auto* local = dynamic_cast<const LocalMapInserter*>(&map.inserter());
  summary["footprint_clearing"] = local != nullptr && local->footprintClearing();
  summary["explain_away"] = local != nullptr ? local->explainAwayStrength() : 0.0;
  summary["pose_correction"] = o.correct_poses;
  if (const ParticleFilter* filter = map.particleFilter()) {
    summary["particles"] = filter->particles();
    summary["resamplings"] = filter->resamplings();
  }
  if (!first.damage.empty()) summary["error"] = first.damage;
  return summary;
}

void runMap(const MapOptions& o) {
  const auto started = std::chrono::steady_clock::now();
  checkOutputDirectory(o.out, "--out");
  if (!(o.resolution_m > 0.0 && o.resolution_m <= 1.0)) throw InputError("--resolution: must be in (0, 1] metres");
  const RobotConfig robot = loadRobotConfig(givenOrShipped(o.robot, kShippedRobotFile));
  std::unique_ptr<Plant> plant;
  if (!o.plant.empty()) plant = std::make_unique<Plant>(loadPlant(o.plant));

  // Two streaming passes: the odometry's extent sizes the map, then the replay. Neither keeps
  // the observations, so memory follows the mapped area, not the log's length.
  if (o.rawlog.empty() == o.bag.files.empty()) throw InputError("map: give --rawlog or --bag (one of them)");
  // --poses: read (and checked) before the recording, so that a bad file costs no replay.
  std::optional<std::vector<TimedPose>> given_poses;
  if (!o.poses.empty()) given_poses = loadTimedTrajectory(o.poses);
  std::cout << "map: reading " << inputName(o) << std::endl;
  const FirstPass first = scanRecording(o, robot);
  // The map, sized to an extent (a pose graph's second pass sizes it to the corrected poses).
  auto makeMap = [&](const PoseExtent& e) {
    std::shared_ptr<SonarGridMap> made;
    if (!o.config.empty()) {
      if (o.max_ring_rotation_deg > 0.0) throw InputError("--max-ring-rotation: with --config, set max_ring_rotation_deg in " + o.config);
      if (o.settings.dead_zone >= 0.0 || o.settings.dead_zone_occupied >= 0.0) {
        throw InputError("--dead-zone, --dead-zone-occupied: with --config, the model file named in " + o.config + " decides");
      }
      if (o.settings.occlusion_log_odds >= 0.0) throw InputError("--occlusion: with --config, set occlusion_log_odds in " + o.config);
      if (o.settings.footprint_clearing >= 0) throw InputError("--footprint-clearing: with --config, set footprint_clearing in " + o.config);
      if (o.settings.explain_away >= 0.0) throw InputError("--explain-away: with --config, set explain_away in " + o.config);
      return loadSonarMapDefinition(o.config);
    }
    made = std::make_shared<SonarGridMap>(e.lo.x(), e.hi.x(), e.lo.y(), e.hi.y(), o.resolution_m);
    // The local map: the same square (and the same footprint in metres) at another cell size
    // when only that is given, so that a finer grid asks the network at more points.
    LocalMapGeometry geometry;
    const double side = geometry.cells * geometry.cell_m, footprint = geometry.footprint_cells * geometry.cell_m;
    if (o.local_map_cell_m > 0.0) {
      geometry.cell_m = o.local_map_cell_m;
      geometry.cells = o.local_map_cells > 0 ? o.local_map_cells : static_cast<int>(std::lround(side / geometry.cell_m));
    } else if (o.local_map_cells > 0) {
      geometry.cells = o.local_map_cells;
    }
    geometry.footprint_cells = std::max(1, static_cast<int>(std::lround(footprint / geometry.cell_m)));
    if ((geometry.cells - geometry.footprint_cells) % 2 != 0) ++geometry.footprint_cells;  // centred
    if (geometry.cells < 4 || geometry.cells > 400) throw InputError("--local-map-cells: the local map must have 4 to 400 cells a side");
    if (o.max_ring_rotation_deg > 0.0) made->sonarOptions.ring.max_ring_rotation_rad = o.max_ring_rotation_deg * M_PI / 180.0;
    made->configure(robot, makeInserter(o.model, robot, o.nn_model, geometry, plant.get(), o.settings));
    return made;
  };
  std::shared_ptr<SonarGridMap> map = makeMap(first.extent);
  const bool graph = o.correct_poses && o.pose_graph;
  std::optional<std::array<double, 4>> given_noise;  // --correction-noise, for whichever correction runs
  if (!o.correction_noise.empty()) {
    const auto a = parseNumbers(o.correction_noise, 4, "--correction-noise");
    given_noise.emplace();
    for (int k = 0; k < 4; ++k) {
      if (!(a[k] >= 0.0)) throw InputError("--correction-noise: each of a1..a4 must be >= 0");
      (*given_noise)[k] = a[k];
    }
  }
  if (o.no_consistency_check && !graph && o.particles <= 0) {
    throw InputError("--no-consistency-check: only the pose graph (--pose-graph) and the particle filter (--particles) are checked");
  }
  if (o.correct_poses) {
    PoseCorrectionOptions c;
    if (given_noise) c.odometry_noise = *given_noise;
    if (o.correction_weight >= 0.0) c.score_weight = o.correction_weight;
    if (o.correction_steps > 0) c.search_steps = o.correction_steps;
    if (o.correction_window > 0) c.window_rings = o.correction_window;
    if (o.correction_lag >= 0) c.lag_rings = o.correction_lag;
    if (o.particles > 0) {
      ParticleFilterOptions f;
      f.particles = o.particles;
      if (given_noise) f.odometry_noise = *given_noise;
      if (o.particle_weight >= 0.0) f.likelihood_weight = o.particle_weight;
      map->setParticleFilter(std::make_unique<ParticleFilter>(*map, f));
    } else if (!graph) {  // the graph works offline, after the replay below
      map->setPoseCorrector(std::make_unique<PoseCorrector>(makeLearnedModel(robot, o.nn_model), c));
    }
  }
  TrajectoryWriter trajectory(first.start_s.value_or(0.0), o.correct_poses ? "corrected from the sonar, map frame"
                                                         : given_poses  ? "given by " + o.poses
                                                                        : "odometry frame");
  // With the pose graph or the particle filter: every ring at odometry's pose, for the second
  // pass or the consistency check; with --poses, for the second pass at the given poses.
  std::vector<SonarRing> rings;
  const bool filtered = o.correct_poses && o.particles > 0;
  if (graph || filtered || given_poses) {
    map->setRingObserver([&rings](const SonarRing& ring) { rings.push_back(ring); });
    // The graph and --poses fuse every ring in a second pass: this one only collects them.
    map->setCollectOnly(graph || given_poses);
  } else {
    map->setRingObserver([&trajectory](const SonarRing& ring) { trajectory.add(ring); });
  }
  std::cout << "map: " << first.observations << " observations, model " << map->inserter().name() << ", " << map->getSizeX()
            << " x " << map->getSizeY() << " cells of " << map->getResolution() << " m" << std::endl;
  map->setPipelined(true);  // local maps filled on a second core, fused here in order
  replayRecording(o, robot, first, *map);
  map->finishInsertions();
  const InsertionStats stats = map->stats();
  nlohmann::json graph_summary;
  std::string graph_g2o;  // with the pose graph: the graph as optimised (pose_graph.g2o)
  // The map again, with every ring at its pose in `poses`, sized to take them in as well.
  auto mapAgainAt = [&](const std::vector<Pose2>& poses) {
    PoseExtent e = first.extent;
    for (const Pose2& p : poses) {
      e.lo = e.lo.cwiseMin(Vec2(p.x - o.margin_m, p.y - o.margin_m));
      e.hi = e.hi.cwiseMax(Vec2(p.x + o.margin_m, p.y + o.margin_m));
    }
    map = makeMap(e);
    map->setRingObserver([&trajectory](const SonarRing& ring) { trajectory.add(ring); });
    map->setPipelined(true);
    insertRingsAt(rings, poses, *map);
  };
  if (given_poses) {
    // t counts from the first observation, as in trajectory.txt (written to the microsecond,
    // hence the millisecond allowed at either end), or, from 1e8 s on, is a stamp as ROS
    // writes them (seconds since 1970).
    const double t0 = given_poses->front().t, t1 = given_poses->back().t, slack = 1e-3;
    const bool absolute = t0 >= kAbsoluteStampS;
    const double start = absolute ? 0.0 : first.start_s.value_or(0.0);
    std::vector<Pose2> poses;
    poses.reserve(rings.size());
    size_t hint = 0;
    for (const SonarRing& ring : rings) {
      double t = ring.time_s - start;
      if (t < t0 && t >= t0 - slack) t = t0;
      if (t > t1 && t <= t1 + slack) t = t1;
      const std::optional<Pose2> p = poseAtTime(*given_poses, t, hint);
      if (!p) {
        std::ostringstream m;
        m << o.poses << ": no pose for the ring at " << std::fixed << std::setprecision(3) << ring.time_s - start
          << (absolute ? " s (its stamp)" : " s (from the recording's first observation)") << "; the file's poses span " << t0
          << " to " << t1 << " s";
        throw InputError(m.str());
      }
      poses.push_back(*p);
    }
    std::cout << "map: mapping again at the " << poses.size() << " poses " << o.poses << " gives at the rings' times" << std::endl;
    mapAgainAt(poses);
  }
  if (graph) {
    PoseGraphOptions g;
    if (given_noise) {
      g.odometry_noise = *given_noise;
      g.estimate_odometry_noise = false;  // given: not estimated from the run
    }
    if (o.submap_rings > 0) g.submap_rings = o.submap_rings;
    if (o.min_submap_rings >= 0) g.min_submap_rings = o.min_submap_rings;
    if (o.submap_window >= 0.0) g.window_sigmas = o.submap_window;
    if (o.no_echo_directions) g.learnedDirectionsOnly();  // and their error model
    if (o.no_echo_planes) g.echo_planes = false;
    if (o.bias_rounds >= 0) g.bias_rounds = o.bias_rounds;
    if (o.direction_sigma_deg >= 0.0) g.direction_sigma_rad = o.direction_sigma_deg * M_PI / 180.0;
    g.check_consistency = !o.no_consistency_check;
    std::cout << "map: pose graph over " << rings.size() << " rings" << std::endl;
    if (const double coverage = bearingCoverage(robot); coverage < 0.75) {
      // Measured on validation rooms with the P3-DX's front array (docs/RESULTS.md, "Pose graph").
      std::cout << "map: note: the sonars look along " << std::lround(100.0 * coverage)
                << "% of the bearings around the robot; the pose graph's settings were chosen with full rings, and with a "
                   "front array alone it corrected less on validation rooms (README, \"Pose correction\")"
                << std::endl;
    }
    // The sub-maps are the learned model's with its defaults, whichever model fills the map.
    const std::shared_ptr<RingInserter> learned = makeInserter("mlp", robot, o.nn_model, LocalMapGeometry{});
    const PoseGraphResult result = optimiseTrajectory(rings, *learned, robot, g);
    std::ostringstream g2o;
    writeG2o(result.graph, g2o);
    graph_g2o = g2o.str();
    std::cout << "map: " << result.submaps << " sub-maps of " << result.submap_rings << " rings, " << result.sequential_matches << " sequential and " << result.loop_matches
              << " loop-closing matches (" << result.rejected_matches << " rejected), " << result.direction_matches
              << " headings from the walls' directions (" << result.rejected_directions << " rejected), "
              << result.plane_matches << " offsets from echo planes (" << result.rejected_planes << " rejected), odometry noise "
              << std::setprecision(2) << result.odometry_noise[0] << std::setprecision(6)
              << (result.noise_estimated ? " (estimated)" : g.estimate_odometry_noise ? " (too few directions or matches to estimate it)" : "")
              << std::endl;
    if (result.bias_rounds > 0) {
      const OdometryBias& b = result.bias_applied;
      std::ostringstream what;
      what << std::setprecision(3);
      if (b.rotation_scale != 0.0) what << "every turn " << 100.0 * b.rotation_scale << "% long";
      if (b.rotation_scale != 0.0 && b.drift_rad_per_m != 0.0) what << ", ";
      if (b.drift_rad_per_m != 0.0) what << b.drift_rad_per_m * 180.0 / M_PI << " degrees gained per metre driven";
      std::cout << "map: odometry's systematic error, fitted to the graph: " << what.str()
                << "; the graph ran again from odometry corrected for it (" << result.bias_rounds
                << (result.bias_rounds == 1 ? " round)" : " rounds)") << std::endl;
    }
    if (result.consistency.checked) {
      std::cout << "map: the run's halves agree " << std::setprecision(4) << result.consistency.corrected << " at the corrected poses, "
                << result.consistency.odometry << " at odometry's" << std::setprecision(6)
                << (result.consistency.kept_odometry ? ": odometry's poses stand" : ": mapping again at the corrected poses") << std::endl;
    } else if (g.check_consistency) {
      std::cout << "map: odometry drifts (noise above " << g.check_below_noise
                << "), so no consistency check: mapping again at the corrected poses" << std::endl;
    } else {
      std::cout << "map: mapping again at the corrected poses" << std::endl;
    }
    graph_summary = {{"submaps", result.submaps},
                     {"submap_rings", result.submap_rings},
                     {"first_anchor_ring", result.first_anchor_ring},
                     {"odometry_noise", result.odometry_noise},
                     {"odometry_noise_estimated", result.noise_estimated},
                     {"sequential_matches", result.sequential_matches},
                     {"loop_matches", result.loop_matches},
                     {"rejected_matches", result.rejected_matches},
                     {"window_sigmas", g.window_sigmas},
                     {"widened_matches", result.widened_matches},
                     {"direction_sigma_deg", g.direction_sigma_rad * 180.0 / M_PI},
                     {"direction_matches", result.direction_matches},
                     {"rejected_directions", result.rejected_directions},
                     {"consistency_checked", result.consistency.checked},
                     {"echo_directions", g.echo_directions},
                     {"echo_planes", g.echo_directions && g.echo_planes},
                     {"plane_matches", result.plane_matches},
                     {"rejected_planes", result.rejected_planes},
                     {"consistency_odometry", result.consistency.odometry},
                     {"consistency_corrected", result.consistency.corrected},
                     {"kept_odometry", result.consistency.kept_odometry},
                     {"odometry_bias",
                      {{"rounds", result.bias_rounds},
                       {"rotation_scale", result.bias_applied.rotation_scale},
                       {"drift_deg_per_m", result.bias_applied.drift_rad_per_m * 180.0 / M_PI},
                       {"last_fit",
                        {{"intervals", result.bias_fit.intervals},
                         {"rotation_scale", result.bias_fit.rotation_scale},
                         {"rotation_scale_sd", result.bias_fit.rotation_scale_sd},
                         {"drift_deg_per_m", result.bias_fit.drift_rad_per_m * 180.0 / M_PI},
                         {"drift_sd_deg_per_m", result.bias_fit.drift_sd * 180.0 / M_PI}}}}}};
    // The corrected poses may reach beyond odometry's extent; where the check kept odometry's,
    // `result.poses` are those.
    mapAgainAt(result.poses);
  }
  nlohmann::json filter_summary;
  if (const ParticleFilter* filter = map->particleFilter()) {
    const std::vector<ParticleFilter::Stamped> best = filter->trajectory(filter->best());
    if (best.size() != rings.size()) throw std::logic_error("map: the particle filter's trajectory does not cover every ring");
    filter_summary = {{"particles", filter->particles()}, {"resamplings", filter->resamplings()},
                      {"consistency_checked", !o.no_consistency_check}};
    bool kept_odometry = false;
    if (!o.no_consistency_check) {
      // As after the pose graph: the filter's poses stand only if the run's halves agree better at
      // them than at odometry's.
      std::vector<Pose2> corrected;
      for (const ParticleFilter::Stamped& s : best) corrected.push_back(s.pose);
      const std::shared_ptr<RingInserter> learned = makeInserter("mlp", robot, o.nn_model, LocalMapGeometry{});
      const ConsistencyVerdict v = checkConsistency(rings, corrected, *learned, robot, PoseGraphOptions{});
      kept_odometry = v.kept_odometry;
      filter_summary["consistency_odometry"] = v.odometry;
      filter_summary["consistency_corrected"] = v.corrected;
      std::cout << "map: the run's halves agree " << std::setprecision(4) << v.corrected << " at the filter's poses, " << v.odometry
                << " at odometry's" << std::setprecision(6)
                << (kept_odometry ? ": odometry's poses stand, mapping again at them" : "") << std::endl;
    }
    filter_summary["kept_odometry"] = kept_odometry;
    if (kept_odometry) {
      map = makeMap(first.extent);
      map->setRingObserver([&trajectory](const SonarRing& ring) { trajectory.add(ring); });
      map->setPipelined(true);
      std::vector<Pose2> odometry;
      for (const SonarRing& r : rings) odometry.push_back(r.pose);
      insertRingsAt(rings, odometry, *map);
    } else {
      SonarRing ring;
      for (const ParticleFilter::Stamped& s : best) {
        ring.time_s = s.time_s;
        ring.pose = s.pose;
        trajectory.add(ring);
      }
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  nlohmann::json summary = summaryOf(o, robot, first, stats, *map, seconds);
  if (graph) summary["pose_graph"] = graph_summary;
  if (given_poses) summary["poses_file"] = o.poses;
  if (!filter_summary.is_null()) {
    summary["particles"] = filter_summary["particles"];
    summary["resamplings"] = filter_summary["resamplings"];
    summary["particle_filter"] = filter_summary;
  }

  makeDirectories(o.out);
  writeMapFiles(o.out, *map);
  trajectory.writeTo(o.out + "/trajectory.txt");
  if (graph) writeFileAtomically(o.out + "/pose_graph.g2o", graph_g2o);
  writeFileAtomically(o.out + "/summary.json", summary.dump(2) + "\n");
  std::cout << "map: " << describeStats(stats) << "\nmap: " << std::fixed << std::setprecision(2) << seconds
            << " s, peak memory " << std::setprecision(1) << summary["peak_memory_mib"].get<double>() << " MiB; wrote " << o.out
            << "/map.png, map.yaml, map.pgm, map.gridmap.gz, trajectory.txt, " << (graph ? "pose_graph.g2o, " : "") << "summary.json\n";
}

}  // namespace

void addMapCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<MapOptions>();
  CLI::App* cmd = app.add_subcommand(
      "map",
      "Map a recording into an occupancy grid: an MRPT rawlog (observation-only or action/sensory-frame), or\n"
      "ROS bags read directly (sensor_msgs/Range or sonar PointClouds, poses from TF or an odometry topic).");
  CLI::Option* rawlog = cmd->add_option("--rawlog", o->rawlog, "Rawlog to replay");
  CLI::Option* bag = addBagOptions(*cmd, o->bag);
  rawlog->excludes(bag);
  cmd->add_option("--model", o->model, "Sensor model, one of:\n" + sensorModelHelp())->capture_default_str();
  addModelSettingOptions(*cmd, o->settings);
  cmd->add_option("--local-map-cell-size", o->local_map_cell_m,
                  "Local map cell size in metres (default 0.12, the seed paper's); alone it keeps the 2.88 m square")
      ->check(CLI::Range(0.01, 1.0));
  cmd->add_option("--max-ring-rotation", o->max_ring_rotation_deg,
                  "Rings whose readings span more robot rotation than this (degrees) are dropped, for every sensor model\n"
                  "(default " + std::to_string(static_cast<int>(std::lround(RingPolicy{}.max_ring_rotation_rad * 180.0 / M_PI))) + ")")
      ->check(CLI::Range(0.5, 180.0));
  cmd->add_option("--local-map-cells", o->local_map_cells, "Local map cells a side (default 24, the seed paper's)")
      ->check(CLI::Range(4, 400));
  cmd->add_option("--nn-model", o->nn_model, "Learned model file (default: the shipped params/<robot name>_mlp.yaml, else b21_mlp.yaml)");
  cmd->add_option("--robot", o->robot, "Robot config (default: the shipped params/b21.yaml; a bare name such as p3dx.yaml: the shipped file)");
  cmd->add_option("--config", o->config,
                  "MRPT .ini with the map list in section [map] (mlpSonarGrid_count=1 ...); overrides --model and --resolution");
  cmd->add_option("--plant", o->plant, "Plant file: required by --model oracle (ideal ranges ray-cast in its geometry)");
  cmd->add_option("--resolution", o->resolution_m, "Grid resolution in metres")->capture_default_str();
  cmd->add_option("--margin", o->margin_m, "Map margin around the odometry's extent, metres")->capture_default_str();
  CLI::Option* correct = cmd->add_flag("--correct-poses", o->correct_poses,
                "Correct odometry drift from the sonar: each ring's learned local map is matched against the map around\n"
                "the odometry prediction before it is fused (trajectory.txt then holds the corrected poses)");
  cmd->add_option("--poses", o->poses,
                  "Fuse each ring at the pose this file gives at the ring's time instead of odometry's: 't x y phi' per line\n"
                  "('#' comments), t in seconds from the recording's first observation, as map's own trajectory.txt and\n"
                  "simulate's truth_path.txt count it, or stamps (seconds since 1970, as ROS writes them: times from 1e8 s on);\n"
                  "linear between the file's poses. For poses from another localiser, a sonar map at a corrected\n"
                  "trajectory.txt with another model, or at the true path. Every ring must fall within the file's times")
      ->excludes(correct);
  cmd->add_option("--correction-noise", o->correction_noise,
                  "With --correct-poses: the odometry error assumed between rings, a1,a2,a3,a4 as in simulate's\n"
                  "--odometry-noise (default 0.003 each; with --particles, the noise each particle draws, default 0.001 each;\n"
                  "with --pose-graph, estimated from the run when not given); larger trusts the sonar more")
      ->needs("--correct-poses");
  cmd->add_option("--correction-weight", o->correction_weight,
                  "With --correct-poses: the match score's weight as a log-likelihood (default 0.01)")
      ->check(CLI::Range(0.0, 100.0))
      ->needs("--correct-poses");
  cmd->add_option("--correction-steps", o->correction_steps,
                  "With --correct-poses: search candidates each side per axis, one prior sigma apart (default 3)")
      ->check(CLI::Range(1, 10))
      ->needs("--correct-poses");
  CLI::Option* particles =
      cmd->add_option("--particles", o->particles,
                      "With --correct-poses: a Rao-Blackwellised particle filter of this many particles (50 is the tested\n"
                      "number), each with a map of its own, instead of matching each ring against one map (0, the default).\n"
                      "Better under drifting odometry, worse when odometry is good: docs/RESULTS.md, \"Pose correction\"")
          ->check(CLI::Range(0, 1000))
          ->needs("--correct-poses");
  cmd->add_option("--particle-weight", o->particle_weight,
                  "With --particles: the match score's weight as a log-likelihood (default " +
                      std::to_string(ParticleFilterOptions{}.likelihood_weight).substr(0, 4) + ")")
      ->check(CLI::Range(0.0, 10.0))
      ->needs(particles);
  cmd->add_option("--correction-window", o->correction_window,
                  "With --correct-poses: rings matched together, the newest and those before it placed by odometry (default 1)")
      ->check(CLI::Range(1, 100))
      ->needs("--correct-poses");
  cmd->add_option("--correction-lag", o->correction_lag,
                  "With --correct-poses: match against the map as it was this many rings before or more, not the rings\n"
                  "just fused from the poses being corrected (default " +
                      std::to_string(PoseCorrectionOptions{}.lag_rings) + "; 0: the map as it is)")
      ->check(CLI::Range(0, 100000))
      ->needs("--correct-poses");
  CLI::Option* pose_graph = cmd->add_flag(
      "--pose-graph", o->pose_graph,
      "With --correct-poses: offline, group the rings into sub-maps, match each against the sub-maps near it (the\n"
      "last ones and, closing loops, older ones), optimise the sub-maps' poses as a graph (the odometry noise\n"
      "estimated from the run unless --correction-noise is given) and map again at the corrected poses (the rings\n"
      "are kept in memory meanwhile). Better than the matcher under drifting odometry; with good odometry the\n"
      "consistency check mostly keeps odometry's poses: docs/RESULTS.md, \"Pose correction\"")
      ->needs("--correct-poses")
      ->excludes(particles)
      ->excludes("--correction-weight")
      ->excludes("--correction-steps")
      ->excludes("--correction-window")
      ->excludes("--correction-lag");
  cmd->add_option("--submap-rings", o->submap_rings,
                  "With --pose-graph: rings per sub-map (default " + std::to_string(PoseGraphOptions{}.submap_rings) + ")")
      ->check(CLI::Range(2, 10000))
      ->needs(pose_graph);
  cmd->add_option("--min-submap-rings", o->min_submap_rings,
                  "With --pose-graph: where the odometry noise (estimated or given) says odometry drifts, sub-maps are\n"
                  "made again shorter, as long as its heading error from a sub-map's middle to either end stays within a\n"
                  "match's, down to this many rings; 0: always --submap-rings (default " +
                      std::to_string(PoseGraphOptions{}.min_submap_rings) + ")")
      ->check(CLI::Range(0, 10000))
      ->needs(pose_graph);
  {
    std::ostringstream d;
    d << "With --pose-graph: a match between sub-maps adjacent in time searches this many standard deviations of "
         "odometry's relative pose between them, when that is wider than the fixed window (+-"
      << PoseGraphOptions{}.search_xy_m << " m, +-" << std::lround(PoseGraphOptions{}.search_phi_rad * 180.0 / M_PI)
      << " deg), up to +-" << PoseGraphOptions{}.max_search_xy_m << " m and +-"
      << std::lround(PoseGraphOptions{}.max_search_phi_rad * 180.0 / M_PI) << " deg; 0: the fixed window (default "
      << PoseGraphOptions{}.window_sigmas << ")";
    cmd->add_option("--submap-window", o->submap_window, d.str())->check(CLI::Range(0.0, 10.0))->needs(pose_graph);
  }
  {
    std::ostringstream d;
    d << "With --pose-graph: headings from the walls' directions. Each sub-map's histogram of wall directions (its "
         "learned map's walls, and the planes its echoes fit) is "
         "correlated with those of the sub-maps 1, 2, 4, 8, ... before it (they need not overlap: the walls of one "
         "building keep their directions), and where the correlation peaks within +-"
      << std::lround(PoseGraphOptions{}.direction_window_rad * 180.0 / M_PI)
      << " deg of the graph's estimate, the relative heading becomes a constraint of this standard deviation in degrees, "
         "beyond each sub-map's own error ("
      << PoseGraphOptions{}.direction_bias_sigma_rad * 180.0 / M_PI << " deg); 0: none (default "
      << PoseGraphOptions{}.direction_sigma_rad * 180.0 / M_PI << ")";
    cmd->add_option("--direction-sigma", o->direction_sigma_deg, d.str())->check(CLI::Range(0.0, 90.0))->needs(pose_graph);
  }
  cmd->add_flag("--no-echo-directions", o->no_echo_directions,
                "With --pose-graph: the walls' directions from the learned maps alone, not also from the echoes (runs of one "
                "sonar's readings that fit a plane), with the error model measured for them (each sub-map's own 1.8 deg, each "
                "pair's 1.2 deg unless --direction-sigma says otherwise), and no offsets from the echoes' planes")
      ->needs(pose_graph);
  cmd->add_flag("--no-echo-planes", o->no_echo_planes,
                "With --pose-graph: no offsets from the echoes' planes (a wall two sub-maps' runs both fit places them along "
                "its normal to the range noise); the walls' directions still use the echoes")
      ->needs(pose_graph);
  {
    std::ostringstream d;
    d << "With --pose-graph: odometry's systematic error (every turn a few per cent long or short, a heading gained "
         "per metre: a differential drive's calibration) is fitted to the graph's headings between consecutive "
         "sub-maps; where it is beyond "
      << PoseGraphOptions{}.bias_min_z << " standard errors, odometry is corrected for it and the graph run again, up to "
         "this many times; 0: never (default "
      << PoseGraphOptions{}.bias_rounds << ")";
    cmd->add_option("--odometry-bias-rounds", o->bias_rounds, d.str())->check(CLI::Range(0, 10))->needs(pose_graph);
  }
  {
    std::ostringstream d;
    d << "With --pose-graph or --particles: keep the corrected poses even when the maps of the run's two halves agree no "
         "better at them than at odometry's (by default odometry's poses then stand; where the pose graph estimates the "
         "odometry noise from the walls' directions with the echoes' planes, it checks only below a noise of "
      << PoseGraphOptions{}.check_below_noise << ", odometry that looks good)";
    cmd->add_flag("--no-consistency-check", o->no_consistency_check, d.str())->needs("--correct-poses");
  }
  cmd->add_flag("--keep-partial", o->keep_partial,
                "On a truncated or corrupt recording, map what was read (summary.json says partial) instead of failing");
  cmd->add_option("--out", o->out,
                  "Output directory: map.png, map.yaml + map.pgm, map.gridmap.gz, trajectory.txt (the pose of each ring), summary.json; with --pose-graph also pose_graph.g2o (the graph as optimised, in g2o's format)")
      ->required();
  cmd->callback([&action, o] { action = [o] { runMap(*o); }; });
}

}  // namespace sonar_nn::cli
