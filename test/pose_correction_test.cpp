// Pose correction from the sonar: the matcher puts an offset ring back in a room, leaves the
// along-axis position to odometry in a featureless corridor, and mapping with it keeps the
// map of an exact-odometry run and reduces a drifting run's error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <set>
#include <memory>
#include <vector>

#include "sonar_nn_mapping/eval/map_score.h"
#include "sonar_nn_mapping/mapping/kernels.h"
#include "sonar_nn_mapping/mapping/map_raster.h"
#include "sonar_nn_mapping/mapping/oracle_model.h"
#include "sonar_nn_mapping/mapping/particle_filter.h"
#include "sonar_nn_mapping/mapping/pose_correction.h"
#include "sonar_nn_mapping/mapping/pose_graph.h"
#include "sonar_nn_mapping/mapping/sensor_model_registry.h"
#include "sonar_nn_mapping/mapping/sonar_grid_map.h"
#include "sonar_nn_mapping/sim/simulator.h"
#include "sonar_nn_mapping/sim/trajectory.h"
#include "sonar_nn_mapping/world/ground_truth.h"
#include "sonar_nn_mapping/world/presets.h"

namespace sonar_nn {
namespace {

const std::string kParams = std::string(SONAR_NN_SOURCE_DIR) + "/params/";

struct MappedRun {
  std::unique_ptr<SonarGridMap> map;
  std::vector<SonarRing> rings;  ///< as inserted (corrected poses when correcting)
  double rms_error_m = 0.0, max_error_m = 0.0, rms_heading_deg = 0.0;  ///< the rings' poses against the truth
};

// Maps a simulated run with the learned model from its odometry (or, with `true_poses`, from
// the exact path); with `corrector`, the poses are corrected.
MappedRun mapRun(const RobotConfig& robot, const SimulatedRun& run, bool true_poses,
                 std::unique_ptr<PoseCorrector> corrector = nullptr, double extent_m = 14.0,
                 const Plant* oracle_plant = nullptr, const ParticleFilterOptions* filter = nullptr) {
  MappedRun m;
  m.map = std::make_unique<SonarGridMap>(-3, extent_m, -3, 10, 0.05f);
  m.map->configure(robot, makeInserter(oracle_plant ? "oracle" : "mlp", robot, "", LocalMapGeometry{}, oracle_plant));
  if (corrector) m.map->setPoseCorrector(std::move(corrector));
  if (filter) m.map->setParticleFilter(std::make_unique<ParticleFilter>(*m.map, *filter));
  m.map->setRingObserver([&m](const SonarRing& r) { m.rings.push_back(r); });
  std::map<double, Pose2> truth;
  for (const auto& f : run.firings) {
    truth[f.t] = f.true_pose;
    for (const auto& r : f.readings) m.map->addReading(r.sonar_index, r.range_m, true_poses ? f.true_pose : f.odometry, f.t);
  }
  m.map->finishInsertions();
  if (const ParticleFilter* pf = m.map->particleFilter()) {  // the best particle's poses, known at the end
    EXPECT_EQ(m.rings.size(), pf->rings());  // observed as inserted, at odometry's poses
    m.rings.clear();
    for (const ParticleFilter::Stamped& p : pf->trajectory(pf->best())) {
      SonarRing r;
      r.time_s = p.time_s;
      r.pose = p.pose;
      m.rings.push_back(r);
    }
    EXPECT_EQ(m.rings.size(), pf->rings());
  }
  double sq = 0.0, sq_h = 0.0;
  for (const SonarRing& r : m.rings) {
    const Pose2& t = truth.at(r.time_s);
    const double e = std::hypot(r.pose.x - t.x, r.pose.y - t.y);
    sq += e * e;
    sq_h += std::pow(wrapPi(r.pose.phi - t.phi) * 180.0 / M_PI, 2);
    m.max_error_m = std::max(m.max_error_m, e);
  }
  m.rms_error_m = std::sqrt(sq / m.rings.size());
  m.rms_heading_deg = std::sqrt(sq_h / m.rings.size());
  return m;
}

// The B21 round the plant on its automatic trajectory with exact odometry (simulator seed 3).
SimulatedRun exactRun(const Plant& plant, const RobotConfig& robot) {
  SimulationOptions sim;
  sim.seed = 3;
  return simulateRun(plant, robot, planAutoTrajectory(plant, robot), sim);
}

double balancedAccuracy(const SonarGridMap& map, const Plant& plant, const SimulatedRun& run) {
  std::vector<Vec2> path;
  for (const auto& f : run.firings) path.emplace_back(f.true_pose.x, f.true_pose.y);
  return scoreMap(occupancyRaster(map), rasteriseTruth(plant), path).balanced_accuracy;
}

// In a room mapped with the true poses, rings whose pose is off by a known offset are put back
// towards the truth: with ten rings matched together and a strong weight, the learned local
// maps remove most of the offset. The oracle's local maps (the true geometry) bound what a
// sharper model gives.
TEST(PoseCorrection, RecoversAnInjectedOffsetInARoom) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  const Plant plant = makePreset("plant2");
  const SimulatedRun run = exactRun(plant, robot);
  MappedRun truth = mapRun(robot, run, true);
  MappedRun oracle_truth = mapRun(robot, run, true, nullptr, 14.0, &plant);
  const double dx = 0.06, dy = -0.04, dphi = 3.0 * M_PI / 180.0;
  PoseCorrectionOptions o;
  o.score_weight = 0.2;
  o.window_rings = 10;
  o.search_steps = 5;
  struct Recovered {
    double xy = 0, phi = 0;
    int n = 0;
  };
  auto recover = [&](std::shared_ptr<const InverseSensorModel> model, PoseCorrectionOptions options, const MappedRun& truth) {
    PoseCorrector corrector(model, options);
    Recovered r;
    for (size_t k = 20; k < truth.rings.size(); k += 7) {
      for (size_t q = k - options.window_rings + 1; q <= k; ++q) corrector.addToWindow(truth.rings[q]);
      const SonarRing& ring = truth.rings[k];
      const Pose2 off{ring.pose.x + dx, ring.pose.y + dy, ring.pose.phi + dphi};
      const PoseCorrection c = corrector.match(ring, off, 0.05, 3.0 * M_PI / 180.0, *truth.map);
      if (!c.matched) continue;
      r.xy += std::hypot(c.corrected.x - ring.pose.x, c.corrected.y - ring.pose.y);
      r.phi += std::abs(wrapPi(c.corrected.phi - ring.pose.phi));
      ++r.n;
    }
    r.xy /= r.n;
    r.phi /= r.n;
    return r;
  };
  const Recovered learned = recover(makeLearnedModel(robot, ""), o, truth);
  PoseCorrectionOptions single = o;
  single.window_rings = 1;
  const Recovered one = recover(makeLearnedModel(robot, ""), single, truth);
  PoseCorrectionOptions sharp = single;  // the oracle's certain cells: a weight for its score's scale
  sharp.score_weight = 2.0;
  const Recovered oracle = recover(std::make_shared<OracleInverseModel>(plant, robot), sharp, oracle_truth);
  std::printf("[ figures  ] offset (%.2f m, %.2f m, %.1f deg) = %.4f m: mean error after the match, %d rings: "
              "learned, 10 rings %.4f m %.2f deg; learned, 1 ring %.4f m %.2f deg; oracle (its own map), 1 ring %.4f m %.2f deg\n",
              dx, dy, dphi * 180 / M_PI, std::hypot(dx, dy), learned.n, learned.xy, learned.phi * 180 / M_PI, one.xy,
              one.phi * 180 / M_PI, oracle.xy, oracle.phi * 180 / M_PI);
  ASSERT_GT(learned.n, 30);
  EXPECT_LT(learned.xy, 0.6 * std::hypot(dx, dy));
  EXPECT_LT(learned.phi, 0.7 * dphi);
  EXPECT_LT(oracle.xy, 0.5 * std::hypot(dx, dy));
  EXPECT_LT(oracle.phi, 0.2 * dphi);
}

// With a lag, correct() matches against a copy of the map taken lag_rings rings or more before:
// what was fused since does not pull the pose. Rings off the truth by a known offset are fed
// with an empty map for the first copy, then with the room's map: until the copy of the room's
// map is lag_rings old, the poses stay where odometry puts them (a corrector without the lag
// moves them at once); from then on they are pulled towards the truth.
TEST(PoseCorrection, ALaggedMatchIgnoresWhatWasFusedSince) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  const Plant plant = makePreset("plant2");
  const MappedRun truth = mapRun(robot, exactRun(plant, robot), true);
  SonarGridMap empty(-3, 14.0, -3, 10, 0.05f);
  const int lag = 4;
  PoseCorrectionOptions o;
  o.score_weight = 0.2;
  o.odometry_noise = {0.05, 0.05, 0.05, 0.05};
  o.lag_rings = lag;
  PoseCorrectionOptions now = o;
  now.lag_rings = 0;
  PoseCorrector lagged(makeLearnedModel(robot, ""), o), current(makeLearnedModel(robot, ""), now);
  const Pose2 offset{0.08, -0.05, 0.0};
  const size_t first = 40, rings = 4 * lag;
  ASSERT_GT(truth.rings.size(), first + rings);
  double moved_before = 0.0, moved_now = 0.0, moved_first = 0.0, error_after = 0.0;
  for (size_t k = 0; k < rings; ++k) {
    SonarRing ring = truth.rings[first + k];
    const Pose2 true_pose = ring.pose;
    ring.pose = Pose2{true_pose.x + offset.x, true_pose.y + offset.y, true_pose.phi};  // odometry's motion stays exact
    const SonarGridMap& grid = k < static_cast<size_t>(lag) ? empty : *truth.map;
    const PoseCorrection a = lagged.correct(ring, grid);
    const PoseCorrection b = current.correct(ring, grid);
    const double error = std::hypot(a.corrected.x - true_pose.x, a.corrected.y - true_pose.y);
    if (k < 2 * static_cast<size_t>(lag)) {
      // The copy matched is of the empty map: nothing to pull the pose.
      moved_before = std::max(moved_before, std::hypot(a.corrected.x - a.predicted.x, a.corrected.y - a.predicted.y));
      if (k >= static_cast<size_t>(lag)) moved_now = std::max(moved_now, std::hypot(b.corrected.x - b.predicted.x, b.corrected.y - b.predicted.y));
    } else {
      if (k == 2 * static_cast<size_t>(lag)) moved_first = std::hypot(a.corrected.x - a.predicted.x, a.corrected.y - a.predicted.y);
      error_after += error / (rings - 2 * lag);
    }
  }
  const double off = std::hypot(offset.x, offset.y);
  std::printf("[ figures  ] lag %d rings, offset %.3f m: largest move while the copy is of the empty map %.4f m (without the lag "
              "%.4f m); the first ring matched against the room's copy moved %.4f m; mean error of the %zu rings from then on "
              "%.4f m\n",
              lag, off, moved_before, moved_now, moved_first, rings - 2 * lag, error_after);
  EXPECT_LT(moved_before, 1e-9);
  EXPECT_GT(moved_now, 0.005);
  EXPECT_GT(moved_first, 0.02);
  EXPECT_LT(error_after, 0.75 * off);
}

// The B21 down a straight corridor 14 m long and 1.8 m wide, rough walls and nothing else, from
// x = 1 to 13 m with exact odometry (simulator seed 4).
SimulatedRun straightCorridorRun(const RobotConfig& robot) {
  Plant plant;
  plant.name = "straight-corridor";
  const std::vector<Vec2> v{Vec2(0, 0), Vec2(14, 0), Vec2(14, 1.8), Vec2(0, 1.8)};
  for (size_t i = 0; i < v.size(); ++i) plant.walls.push_back(Wall{v[i], v[(i + 1) % v.size()], Surface{Surface::kRough}});
  plant.start = Pose2{1.0, 0.9, 0.0};
  Trajectory t;
  t.points = {Vec2(1.0, 0.9), Vec2(13.0, 0.9)};
  SimulationOptions sim;
  sim.seed = 4;
  return simulateRun(plant, robot, t, sim);
}

// A straight corridor, 12 m of parallel walls and nothing else: across the axis and in heading
// the walls say where the robot is, along it nothing does, so with exact odometry the corrected
// along-axis position must stay with odometry's.
TEST(PoseCorrection, FeaturelessCorridorLeavesTheAxisToOdometry) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  const SimulatedRun run = straightCorridorRun(robot);
  PoseCorrectionOptions strong;  // five times the default weight, a looser prior: shown, not held to the bound
  strong.score_weight = 0.05;
  strong.odometry_noise = {0.01, 0.01, 0.01, 0.01};
  const std::vector<PoseCorrectionOptions> settings{PoseCorrectionOptions{}, strong};
  for (size_t s = 0; s < settings.size(); ++s) {
    const PoseCorrectionOptions& o = settings[s];
    const bool is_default = s == 0;
    MappedRun m = mapRun(robot, run, true, std::make_unique<PoseCorrector>(makeLearnedModel(robot, ""), o), 16.0);
    double along = 0.0, across = 0.0, heading = 0.0;
    int n = 0;
    // The map's poses are the corrected ones; odometry is the truth here.
    std::map<double, Pose2> truth;
    for (const auto& f : run.firings) truth[f.t] = f.true_pose;
    for (const SonarRing& r : m.rings) {
      const Pose2& p = truth.at(r.time_s);
      if (p.x < 3.0 || p.x > 11.0) continue;  // away from the end walls
      ++n;
      along = std::max(along, std::abs(r.pose.x - p.x));
      across = std::max(across, std::abs(r.pose.y - p.y));
      heading = std::max(heading, std::abs(wrapPi(r.pose.phi - p.phi)) * 180.0 / M_PI);
    }
    std::printf("[ figures  ] corridor, weight %.3f, %d rings in the middle 8 m: largest correction along the axis %.4f m, "
                "across %.4f m, heading %.2f deg\n",
                o.score_weight, n, along, across, heading);
    ASSERT_GT(n, 50);
    if (!is_default) continue;
    EXPECT_LT(along, 0.05);
    EXPECT_LT(across, 0.02);
    EXPECT_LT(heading, 1.0);
  }
}

// Mapping with correction: on exact odometry the map stays as good (balanced accuracy within
// 0.005) and the poses stay near the truth; on drifting odometry the poses are no further
// from the truth than odometry's.
TEST(PoseCorrection, MappingKeepsExactRunsAndDoesNotAddDrift) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  const Plant plant = makePreset("plant2");
  const Trajectory trajectory = planAutoTrajectory(plant, robot);
  SimulationOptions exact;
  exact.seed = 7;
  const SimulatedRun clean = simulateRun(plant, robot, trajectory, exact);
  const MappedRun raw = mapRun(robot, clean, false);
  const MappedRun corrected = mapRun(robot, clean, false, std::make_unique<PoseCorrector>(makeLearnedModel(robot, "")));
  const double ba_raw = balancedAccuracy(*raw.map, plant, clean), ba_corrected = balancedAccuracy(*corrected.map, plant, clean);
  SimulationOptions noisy = exact;
  noisy.odometry_noise = {0.03, 0.03, 0.03, 0.03};
  const SimulatedRun drifting = simulateRun(plant, robot, trajectory, noisy);
  const MappedRun drift_raw = mapRun(robot, drifting, false);
  const MappedRun drift_corrected =
      mapRun(robot, drifting, false, std::make_unique<PoseCorrector>(makeLearnedModel(robot, "")));
  std::printf("[ figures  ] plant2, exact odometry: balanced accuracy %.4f without, %.4f with correction; corrected poses "
              "rms %.4f m, %.2f deg from the truth\n",
              ba_raw, ba_corrected, corrected.rms_error_m, corrected.rms_heading_deg);
  std::printf("[ figures  ] plant2, odometry noise 0.03: rms position error %.4f m raw, %.4f m corrected; heading %.2f, %.2f deg; "
              "balanced accuracy %.4f, %.4f\n",
              drift_raw.rms_error_m, drift_corrected.rms_error_m, drift_raw.rms_heading_deg, drift_corrected.rms_heading_deg,
              balancedAccuracy(*drift_raw.map, plant, drifting), balancedAccuracy(*drift_corrected.map, plant, drifting));
  EXPECT_EQ(raw.rings.size(), corrected.rings.size());
  EXPECT_EQ(raw.rms_error_m, 0.0);
  EXPECT_GT(ba_corrected, ba_raw - 0.005);
  EXPECT_LT(corrected.rms_error_m, 0.05);
  EXPECT_LT(drift_corrected.rms_error_m, 1.05 * drift_raw.rms_error_m);
}

// The B21 round plant2 with odometry noise 0.03 on all four parameters.
SimulatedRun driftingRun(const Plant& plant, const RobotConfig& robot) {
  SimulationOptions noisy;
  noisy.seed = 7;
  noisy.odometry_noise = {0.03, 0.03, 0.03, 0.03};
  return simulateRun(plant, robot, planAutoTrajectory(plant, robot), noisy);
}

// With one particle and no odometry noise the filter is plain mapping: the same cells, the
// odometry's poses.
TEST(ParticleFilter, OneExactParticleMakesThePlainMap) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  const Plant plant = makePreset("plant2");
  const SimulatedRun run = driftingRun(plant, robot);
  const MappedRun plain = mapRun(robot, run, false);
  ParticleFilterOptions one;
  one.particles = 1;
  one.odometry_noise = {0, 0, 0, 0};
  const MappedRun filtered = mapRun(robot, run, false, nullptr, 14.0, nullptr, &one);
  ASSERT_EQ(filtered.rings.size(), plain.rings.size());
  for (size_t k = 0; k < plain.rings.size(); ++k) {
    ASSERT_EQ(filtered.rings[k].time_s, plain.rings[k].time_s);
    ASSERT_NEAR(filtered.rings[k].pose.x, plain.rings[k].pose.x, 1e-9);
    ASSERT_NEAR(filtered.rings[k].pose.phi, plain.rings[k].pose.phi, 1e-9);
  }
  EXPECT_EQ(filtered.map->exactLayerValues(), plain.map->exactLayerValues());
  // A local-map model is needed; bad settings are refused.
  SonarGridMap stock(-3, 14, -3, 10, 0.05f);
  stock.configure(robot, makeInserter("mrpt", robot, "", LocalMapGeometry{}, nullptr));
  EXPECT_THROW(ParticleFilter(stock, {}), std::invalid_argument);
  ParticleFilterOptions bad;
  bad.particles = 0;
  EXPECT_THROW(ParticleFilter(*plain.map, bad), std::invalid_argument);
  bad = {};
  bad.odometry_noise[2] = -0.1;
  EXPECT_THROW(ParticleFilter(*plain.map, bad), std::invalid_argument);
}

// Under drifting odometry the filter's best particle is nearer the true path than odometry,
// and its map better; the trajectory read back crosses the history's compaction (every 100
// rings here) intact.
TEST(ParticleFilter, ReducesTheDriftOfNoisyOdometry) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  const Plant plant = makePreset("plant2");
  const SimulatedRun run = driftingRun(plant, robot);
  const MappedRun raw = mapRun(robot, run, false);
  // The filter samples: its figures are the mean of three of its seeds.
  double rms = 0.0, heading = 0.0, ba = 0.0;
  MappedRun filtered;
  ParticleFilterOptions defaults;
  defaults.history_compaction_rings = 100;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    defaults.seed = seed;
    filtered = mapRun(robot, run, false, nullptr, 14.0, nullptr, &defaults);
    rms += filtered.rms_error_m / 3.0;
    heading += filtered.rms_heading_deg / 3.0;
    ba += balancedAccuracy(*filtered.map, plant, run) / 3.0;
    std::printf("[ figures  ] filter seed %d: rms position error %.4f m, balanced accuracy %.4f\n", static_cast<int>(seed),
                filtered.rms_error_m, balancedAccuracy(*filtered.map, plant, run));
  }
  const double ba_raw = balancedAccuracy(*raw.map, plant, run);
  std::printf("[ figures  ] plant2, odometry noise 0.03, %zu rings: rms position error %.4f m raw, %.4f m filtered (%d particles); "
              "heading %.2f, %.2f deg; balanced accuracy %.4f, %.4f\n",
              raw.rings.size(), raw.rms_error_m, rms, defaults.particles, raw.rms_heading_deg, heading, ba_raw, ba);
  EXPECT_LT(rms, 0.85 * raw.rms_error_m);
  EXPECT_GT(ba, ba_raw + 0.03);
  // Consecutive poses of the trajectory read back are one ring's motion apart, across the
  // history's compaction.
  ASSERT_GT(filtered.rings.size(), 200u);
  double largest = 0.0;
  for (size_t k = 1; k < filtered.rings.size(); ++k) {
    largest = std::max(largest, std::hypot(filtered.rings[k].pose.x - filtered.rings[k - 1].pose.x,
                                           filtered.rings[k].pose.y - filtered.rings[k - 1].pose.y));
  }
  EXPECT_LT(largest, 0.3);
}

// The rings of a run with their odometry poses (as `map` collects them for the pose graph).
std::vector<SonarRing> odometryRings(const RobotConfig& robot, const SimulatedRun& run) {
  return mapRun(robot, run, false).rings;
}

// RMS position and heading error of poses given per ring against the truth at the rings' times.
std::pair<double, double> poseErrors(const std::vector<SonarRing>& rings, const std::vector<Pose2>& poses, const SimulatedRun& run) {
  std::map<double, Pose2> truth;
  for (const auto& f : run.firings) truth[f.t] = f.true_pose;
  double sq = 0.0, sq_h = 0.0;
  for (size_t k = 0; k < rings.size(); ++k) {
    const Pose2& t = truth.at(rings[k].time_s);
    sq += std::pow(poses[k].x - t.x, 2) + std::pow(poses[k].y - t.y, 2);
    sq_h += std::pow(wrapPi(poses[k].phi - t.phi) * 180.0 / M_PI, 2);
  }
  return {std::sqrt(sq / rings.size()), std::sqrt(sq_h / rings.size())};
}

// plant2's tour driven there and back, so that places are seen again.
Trajectory thereAndBack(const Plant& plant, const RobotConfig& robot) {
  Trajectory t = planAutoTrajectory(plant, robot);
  t.points.insert(t.points.end(), t.points.rbegin() + 1, t.points.rend());
  return t;
}

// The rings of plant2's tour driven there and back with exact odometry (their poses the true ones).
std::vector<SonarRing> exactThereAndBackRings(const RobotConfig& robot, unsigned seed) {
  const Plant plant = makePreset("plant2");
  SimulationOptions sim;
  sim.seed = seed;
  return odometryRings(robot, simulateRun(plant, robot, thereAndBack(plant, robot), sim));
}

// Sub-map matching: a sub-map matched against itself from an offset guess comes back to the
// identity, to the fine search's step; against the sub-map that follows it (exact poses), an
// offset guess is pulled back towards the true relative pose.
TEST(PoseGraph, SubmapMatchPullsAnOffsetGuessBack) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  const std::vector<SonarRing> rings = exactThereAndBackRings(robot, 3);
  const auto inserter = makeInserter("mlp", robot, "", LocalMapGeometry{});
  const PoseGraphOptions o;
  const Pose2 offset{0.15, -0.10, 4.0 * M_PI / 180.0};
  const Submap first = buildSubmap(rings, 40, 40 + o.submap_rings, *inserter, robot, o);
  const SubmapMatch self = matchSubmaps(first, first, offset, o);
  EXPECT_TRUE(self.accepted);
  // Within one step of the fine search (a quarter of the coarse one).
  EXPECT_LE(std::abs(self.pose.x), o.coarse_step_xy_m / 4.0 + 1e-9);
  EXPECT_LE(std::abs(self.pose.y), o.coarse_step_xy_m / 4.0 + 1e-9);
  EXPECT_LE(std::abs(self.pose.phi), o.coarse_step_phi_rad / 4.0 + 1e-9);
  EXPECT_GT(self.agreement, 0.99);

  double before_xy = 0, after_xy = 0, before_phi = 0, after_phi = 0;
  int n = 0;
  const int step = o.submap_rings;  // sub-maps that follow each other, as the graph builds them
  for (int a = 0; a + o.submap_rings + step <= static_cast<int>(rings.size()); a += step / 2) {
    const Submap target = buildSubmap(rings, a, a + o.submap_rings, *inserter, robot, o);
    const Submap source = buildSubmap(rings, a + step, a + step + o.submap_rings, *inserter, robot, o);
    const Pose2 truth = between(target.anchor_odometry, source.anchor_odometry);
    const SubmapMatch m = matchSubmaps(target, source, compose(truth, offset), o);
    if (!m.accepted) continue;
    ++n;
    const Pose2 guess = compose(truth, offset);
    before_xy += std::hypot(guess.x - truth.x, guess.y - truth.y);
    after_xy += std::hypot(m.pose.x - truth.x, m.pose.y - truth.y);
    before_phi += std::abs(wrapPi(guess.phi - truth.phi)) * 180.0 / M_PI;
    after_phi += std::abs(wrapPi(m.pose.phi - truth.phi)) * 180.0 / M_PI;
  }
  ASSERT_GE(n, 4);
  std::printf("[ figures  ] plant2, %d pairs of consecutive sub-maps of %d rings, guess offset (%.2f m, %.2f m, %.1f deg): mean error "
              "%.4f m, %.2f deg before the match, %.4f m, %.2f deg after\n",
              n, o.submap_rings, offset.x, offset.y, offset.phi * 180 / M_PI, before_xy / n, before_phi / n, after_xy / n, after_phi / n);
  EXPECT_LT(after_xy, 0.5 * before_xy);
  EXPECT_LT(after_phi, 0.7 * before_phi);

  // A heading 9 degrees off lies beyond the narrow window (6 degrees): that match is refused
  // or stays off. Given odometry's covariance of the guess (4 degrees, 10 cm), the window
  // widens to 12 degrees and the match pulls the heading back.
  const Pose2 far_off{0.05, 0.05, 9.0 * M_PI / 180.0};
  const Eigen::Matrix3d guess_cov = Eigen::Vector3d(0.01, 0.01, std::pow(4.0 * M_PI / 180.0, 2)).asDiagonal();
  int narrow_good = 0, wide_used = 0;
  double wide_phi = 0;
  for (int a = 0; a + o.submap_rings + step <= static_cast<int>(rings.size()); a += step / 2) {
    const Submap target = buildSubmap(rings, a, a + o.submap_rings, *inserter, robot, o);
    const Submap source = buildSubmap(rings, a + step, a + step + o.submap_rings, *inserter, robot, o);
    const Pose2 truth = between(target.anchor_odometry, source.anchor_odometry);
    const SubmapMatch narrow = matchSubmaps(target, source, compose(truth, far_off), o);
    if (narrow.accepted && std::abs(wrapPi(narrow.pose.phi - truth.phi)) < 3.0 * M_PI / 180.0) ++narrow_good;
    const SubmapMatch wide = matchSubmaps(target, source, compose(truth, far_off), o, &guess_cov);
    if (!wide.accepted) continue;
    ++wide_used;
    wide_phi += std::abs(wrapPi(wide.pose.phi - truth.phi)) * 180.0 / M_PI;
  }
  ASSERT_GE(wide_used, 4);
  std::printf("[ figures  ] guess 9 deg off: %d pairs within 3 deg with the narrow window; %d matched with the wide one, mean heading "
              "error %.2f deg\n", narrow_good, wide_used, wide_phi / wide_used);
  EXPECT_EQ(narrow_good, 0);
  EXPECT_LT(wide_phi / wide_used, 3.0);
}

// The walls' directions give the heading between sub-maps far apart in time (exact poses, so
// odometry's relative heading is the truth): from a guess 8 degrees off it comes back to within
// a degree or so with the echoes' planes, to a few degrees from the learned maps alone; from a
// guess 30 degrees off, beyond the window, the correlation's peak lies on the window's edge and
// the match is refused rather than set on a wrong direction.
TEST(PoseGraph, WallDirectionsGiveTheHeadingOfSubmapsApart) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  const std::vector<SonarRing> rings = exactThereAndBackRings(robot, 5);
  const auto inserter = makeInserter("mlp", robot, "", LocalMapGeometry{});
  struct Figures {
    int pairs = 0, used = 0, far_used = 0;
    double mean = 0.0, largest = 0.0;
  };
  auto measure = [&](const PoseGraphOptions& o, std::vector<Submap>& submaps) {
    for (int first = 0; first + o.submap_rings <= static_cast<int>(rings.size()); first += o.submap_rings)
      submaps.push_back(buildSubmap(rings, first, first + o.submap_rings, *inserter, robot, o));
    const double off = 8.0 * M_PI / 180.0, far_off = 30.0 * M_PI / 180.0;
    Figures f;
    for (size_t k = 0; k < submaps.size(); ++k) {
      for (size_t i = 0; i + 3 <= k; ++i) {
        ++f.pairs;
        const double truth = wrapPi(submaps[k].anchor_odometry.phi - submaps[i].anchor_odometry.phi);
        const DirectionMatch d =
            matchWallDirections(submaps[i], submaps[k], wrapPi(truth + off), o.direction_window_rad, o.direction_edge_margin_rad);
        if (d.accepted && d.similarity >= o.min_direction_similarity) {
          ++f.used;
          const double e = std::abs(wrapPi(d.phi - truth)) * 180.0 / M_PI;
          f.mean += e;
          f.largest = std::max(f.largest, e);
        }
        const DirectionMatch far = matchWallDirections(submaps[i], submaps[k], wrapPi(truth + far_off), o.direction_window_rad,
                                                       o.direction_edge_margin_rad);
        if (far.accepted && far.similarity >= o.min_direction_similarity) ++f.far_used;
      }
    }
    if (f.used) f.mean /= f.used;
    std::printf("[ figures  ] plant2 there and back, %s: %d pairs of sub-maps 3 or more apart: guess 8 deg off, %d matched, mean "
                "heading error %.2f deg (largest %.2f); guess 30 deg off, %d matched\n",
                o.echo_directions ? "the learned maps' walls and the echoes' planes" : "the learned maps' walls alone", f.pairs,
                f.used, f.mean, f.largest, f.far_used);
    return f;
  };
  const PoseGraphOptions o;
  std::vector<Submap> submaps, learned_only;
  const Figures both = measure(o, submaps);
  PoseGraphOptions no_echoes = o;
  no_echoes.learnedDirectionsOnly();
  const Figures learned = measure(no_echoes, learned_only);
  ASSERT_GE(submaps.size(), 8u);
  for (const Figures& f : {both, learned}) {
    ASSERT_GE(f.used, f.pairs / 2);
    EXPECT_LE(f.far_used, f.pairs / 5);
  }
  EXPECT_LT(learned.mean, 3.5);
  EXPECT_LT(both.mean, 1.2);
  EXPECT_LT(both.mean, 0.6 * learned.mean);
  // No walls: nothing to match.
  Submap empty = submaps[0];
  empty.directions.assign(empty.directions.size(), 0.0f);
  EXPECT_FALSE(matchWallDirections(submaps[0], empty, 0.0, o.direction_window_rad).accepted);
}

// A ring at `pose` beside one plane wall (through `wall_point`, unit normal `normal` from the
// robot towards it) as the geometric model reads it: each sonar whose beam holds the normal reads
// the perpendicular distance with the robot's range noise; the others read no echo.
SonarRing ringBesideWall(const RobotConfig& robot, const Pose2& pose, const Vec2& wall_point, const Vec2& normal,
                         std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  SonarRing ring;
  ring.pose = pose;
  for (const SonarMount& m : robot.sonars) {
    const Pose2 s = sonarWorldPose(pose, m);
    const double distance = normal.dot(wall_point - Vec2(s.x, s.y));
    const double off_axis = std::abs(wrapPi(std::atan2(normal.y(), normal.x()) - s.phi));
    double r = robot.range.max_m;
    if (distance > robot.range.min_m && off_axis < robot.beam.plane_visibility_rad)
      r = distance + (robot.range.noise_sd_m + robot.range.noise_fraction * distance) * gauss(rng);
    ring.range_m.push_back(std::min(r, robot.range.max_m));
  }
  return ring;
}

// The echoes' planes (echoWallDirections()): the B21 driven along a straight wall 7 degrees off
// its path, each sonar that holds the wall's normal within its beam reading the perpendicular
// distance with the robot's range noise, gives a histogram that peaks at the wall's normal to a
// fraction of a degree. Turning on the spot gives no plane (each sonar's run is cut as it
// turns), nor do readings that all lie beyond range.
TEST(PoseGraph, EchoPlanesGiveAWallsDirection) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  const double tilt = 7.0 * M_PI / 180.0;
  const Vec2 wall_point(0.0, 1.2), normal(-std::sin(tilt), std::cos(tilt));  // from the path towards the wall
  const double normal_deg = std::atan2(normal.y(), normal.x()) * 180.0 / M_PI;  // 97 degrees
  std::mt19937_64 rng(11);
  auto ringAt = [&](const Pose2& pose) { return ringBesideWall(robot, pose, wall_point, normal, rng); };
  const PoseGraphOptions o;
  std::vector<SonarRing> along, spin, far;
  for (int k = 0; k < 40; ++k) along.push_back(ringAt(Pose2{-1.5 + 0.075 * k, 0.0, 0.0}));
  for (int k = 0; k < 40; ++k) spin.push_back(ringAt(Pose2{0.0, 0.0, 0.2 * k}));
  for (int k = 0; k < 40; ++k) {
    SonarRing r = along[k];
    r.range_m.assign(r.range_m.size(), robot.range.max_m);  // no echo anywhere
    far.push_back(r);
  }
  auto peak = [](const std::vector<float>& h) {
    const size_t b = static_cast<size_t>(std::max_element(h.begin(), h.end()) - h.begin());
    return std::pair<double, double>((b + 0.5) * 180.0 / h.size(), h[b]);
  };
  const std::vector<float> h = echoWallDirections(along, 20, robot, o);
  const auto [direction_deg, height] = peak(h);
  std::printf("[ figures  ] B21 along a wall 7 deg off its path: the echoes' planes peak at %.2f deg (the wall's normal: %.2f)\n",
              direction_deg, normal_deg);
  ASSERT_GT(height, 0.0f);
  EXPECT_NEAR(direction_deg, normal_deg, 0.5);
  const std::vector<float> turning = echoWallDirections(spin, 20, robot, o), none = echoWallDirections(far, 20, robot, o);
  EXPECT_EQ(peak(turning).second, 0.0f);
  EXPECT_EQ(peak(none).second, 0.0f);
  EXPECT_EQ(echoWallDirections({}, 0, robot, o).size(), h.size());
}

// The echoes' planes place two sub-maps along a wall's normal: the B21 driven along a wall 7
// degrees off its path, the first half of the run one sub-map and the second half another (in
// its own anchor's frame). Each run's foot lies on the wall; the second sub-map placed at its
// true pose moved by a known shift pairs its planes with the first's at an offset of the shift's
// part along the normal; moved too far, or turned, they do not pair.
TEST(PoseGraph, EchoPlanesPlaceSubmapsAlongAWallsNormal) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  const double tilt = 7.0 * M_PI / 180.0;
  const Vec2 wall_point(0.0, 1.2), normal(-std::sin(tilt), std::cos(tilt));
  std::mt19937_64 rng(5);
  auto ringAt = [&](const Pose2& pose) { return ringBesideWall(robot, pose, wall_point, normal, rng); };
  PoseGraphOptions o;
  o.odometry_noise = {0.0, 0.0, 0.0, 0.0};
  std::vector<SonarRing> first, second;
  for (int k = 0; k < 30; ++k) first.push_back(ringAt(Pose2{-2.0 + 0.07 * k, 0.0, 0.0}));
  const Pose2 anchor{0.2, 0.1, 0.05};  // the second sub-map's frame
  for (int k = 0; k < 30; ++k) {
    SonarRing r = ringAt(compose(anchor, Pose2{0.07 * k - 1.0, 0.0, -0.05}));
    r.pose = between(anchor, r.pose);
    second.push_back(r);
  }
  Submap a, b;
  a.planes = echoPlanes(first, 15, robot, o);
  b.planes = echoPlanes(second, 15, robot, o);
  ASSERT_FALSE(a.planes.empty());
  ASSERT_FALSE(b.planes.empty());
  double worst_foot = 0.0;
  for (const EchoPlane& p : a.planes) {
    worst_foot = std::max(worst_foot, std::abs(normal.dot(wall_point - Vec2(p.x, p.y))));
    EXPECT_NEAR(wrapPi(p.normal - std::atan2(normal.y(), normal.x())), 0.0, 1.0 * M_PI / 180.0);
    EXPECT_GT(p.offset_variance, 0.0);
    EXPECT_GT(p.half_length, 0.1);
  }
  const Vec2 shift(0.04, -0.05);
  const std::vector<PlaneMatch> at_truth = matchPlanes(a, b, anchor, o);
  const std::vector<PlaneMatch> shifted = matchPlanes(a, b, Pose2{anchor.x + shift.x(), anchor.y + shift.y(), anchor.phi}, o);
  ASSERT_FALSE(at_truth.empty());
  ASSERT_EQ(shifted.size(), at_truth.size());
  double worst_truth = 0.0, worst_shift = 0.0;
  for (const PlaneMatch& m : at_truth) worst_truth = std::max(worst_truth, std::abs(m.offset));
  for (const PlaneMatch& m : shifted) worst_shift = std::max(worst_shift, std::abs(m.offset - normal.dot(shift)));
  std::printf("[ figures  ] %zu and %zu planes; feet within %.4f m of the wall; %zu pairs, offsets within %.4f m at the true pose "
              "and within %.4f m of the shift's %.4f m along the normal\n",
              a.planes.size(), b.planes.size(), worst_foot, at_truth.size(), worst_truth, worst_shift, normal.dot(shift));
  EXPECT_LT(worst_foot, 0.02);
  EXPECT_LT(worst_truth, 0.02);
  EXPECT_LT(worst_shift, 0.02);
  // One pair per plane of the target's at most: the source's runs on one wall say the same.
  std::set<int> targets;
  for (const PlaneMatch& m : at_truth) targets.insert(m.target);
  EXPECT_EQ(targets.size(), at_truth.size());
  const Pose2 far{anchor.x - 0.3 * normal.x(), anchor.y - 0.3 * normal.y(), anchor.phi};
  const Pose2 turned{anchor.x, anchor.y, anchor.phi + 10.0 * M_PI / 180.0};
  EXPECT_TRUE(matchPlanes(a, b, far, o).empty());
  EXPECT_TRUE(matchPlanes(a, b, turned, o).empty());
}

// The odometry noise from relative headings: ten pairs of sub-maps that agree with exact
// odometry to a fraction of a degree and three false ones 9 degrees off. Taken as Gaussian
// throughout, the three read as drift; with each observation possibly a false pair
// (noise_outlier_fraction), the estimate stays at the floor, and headings that drift as the
// motion model says are still read as drift.
TEST(PoseGraph, NoiseEstimateIsNotReadFromAFewFalsePairs) {
  std::vector<SonarRing> rings(200);
  for (int r = 0; r < 200; ++r) rings[r].pose = Pose2{0.07 * r, 0.0, 0.0};  // straight ahead, 7 cm a ring
  std::vector<Submap> submaps(5);
  for (int k = 0; k < 5; ++k) submaps[k].anchor_ring = 20 + 40 * k;
  const double sigma = 0.7 * M_PI / 180.0, deg = M_PI / 180.0;
  std::vector<HeadingObservation> good, with_false;
  const double small[] = {0.2, -0.4, 0.1, 0.3, -0.2, 0.5, -0.1, 0.05, 0.35, -0.3};  // degrees
  int q = 0;
  for (int i = 0; i < 5; ++i)
    for (int k = i + 1; k < 5; ++k) good.push_back(HeadingObservation{i, k, small[q++] * deg, sigma});
  with_false = good;
  for (int k = 2; k < 5; ++k) with_false.push_back(HeadingObservation{0, k, -9.0 * deg, sigma});
  PoseGraphOptions robust, gaussian;
  gaussian.noise_outlier_fraction = 0.0;
  const double clean = estimateOdometryNoise(rings, submaps, good, robust).value()[0];
  const double robust_estimate = estimateOdometryNoise(rings, submaps, with_false, robust).value()[0];
  const double gaussian_estimate = estimateOdometryNoise(rings, submaps, with_false, gaussian).value()[0];
  // Headings that drift: each pair off by odometry's heading sigma under noise 0.01 over its span.
  std::vector<HeadingObservation> drifting;
  for (const HeadingObservation& h : good) {
    const double span = 0.07 * (submaps[h.to].anchor_ring - submaps[h.from].anchor_ring);
    drifting.push_back(HeadingObservation{h.from, h.to, (h.phi > 0 ? 1.0 : -1.0) * std::sqrt(0.01 * 0.07 * span), sigma});
  }
  const double drift_estimate = estimateOdometryNoise(rings, submaps, drifting, robust).value()[0];
  std::printf("[ figures  ] noise estimated: %.2g from the good pairs, %.2g with three false ones (%.2g taken as Gaussian); %.2g "
              "from pairs drifting as noise 0.01 does\n",
              clean, robust_estimate, gaussian_estimate, drift_estimate);
  EXPECT_LT(robust_estimate, PoseGraphOptions{}.check_below_noise);
  EXPECT_LT(robust_estimate, 3.0 * clean + 1e-5);
  EXPECT_GT(gaussian_estimate, 10.0 * robust_estimate);
  EXPECT_GT(drift_estimate, 0.003);
  EXPECT_LT(drift_estimate, 0.03);
}

// The graph optimiser on a small graph of every kind of edge it is given: full ones (odometry,
// matches), heading-only ones (a sub-map's tie to its walls' frame, and a pair of frames) and a
// rank-one one (an echo plane's offset). Edges made from the true poses bring poses started
// off back to them; edges that disagree end at the weighted least squares' optimum, where the
// cost's gradient vanishes and no nearby poses cost less; a node with headings alone keeps its
// position.
TEST(PoseGraph, OptimiserReachesTheWeightedLeastSquaresOptimum) {
  const std::vector<Pose2> truth = {{0.0, 0.0, 0.0}, {1.0, 0.2, 0.3}, {1.8, 1.1, 1.2}, {1.1, 2.0, 2.4},
                                    {0.0, 0.0, 0.35}, {0.0, 0.0, 1.25}};  // 4 and 5: frames of 1 and 2
  auto full = [](double xy, double phi) { return Eigen::Vector3d(1 / (xy * xy), 1 / (xy * xy), 1 / (phi * phi)).asDiagonal().toDenseMatrix(); };
  Eigen::Matrix3d heading = Eigen::Matrix3d::Zero();
  heading(2, 2) = 1.0 / (0.01 * 0.01);
  const Eigen::Vector3d g(0.6, 0.8, 0.3);  // an offset along a normal, with its lever arm
  const Eigen::Matrix3d rank_one = g * g.transpose() / (0.005 * 0.005);
  std::vector<GraphEdge> edges = {{0, 1, between(truth[0], truth[1]), full(0.05, 0.02)},
                                  {1, 2, between(truth[1], truth[2]), full(0.05, 0.02)},
                                  {2, 3, between(truth[2], truth[3]), full(0.05, 0.02)},
                                  {0, 3, between(truth[0], truth[3]), full(0.03, 0.01)},
                                  {1, 4, Pose2{0.0, 0.0, truth[4].phi - truth[1].phi}, heading},
                                  {2, 5, Pose2{0.0, 0.0, truth[5].phi - truth[2].phi}, heading},
                                  {4, 5, Pose2{0.0, 0.0, truth[5].phi - truth[4].phi}, heading},
                                  {1, 3, between(truth[1], truth[3]), rank_one}};
  std::vector<Pose2> poses = truth;
  for (size_t k = 1; k < poses.size(); ++k) poses[k] = Pose2{poses[k].x + 0.07 * k, poses[k].y - 0.05, poses[k].phi + 0.04};
  const Pose2 frame_start = poses[4];
  optimisePoseGraph(edges, poses);
  double worst = 0.0;
  for (int k = 0; k < 4; ++k) {
    worst = std::max({worst, std::abs(poses[k].x - truth[k].x), std::abs(poses[k].y - truth[k].y),
                      std::abs(wrapPi(poses[k].phi - truth[k].phi))});
  }
  const double frame_heading = std::abs(wrapPi(poses[4].phi - truth[4].phi));
  const double frame_moved = std::hypot(poses[4].x - frame_start.x, poses[4].y - frame_start.y);

  // Disagreeing edges: the loop edge and the plane's offset pull against the chain, and the
  // frames' pair against the sub-maps' ties to their frames.
  edges[3].mean = Pose2{edges[3].mean.x + 0.08, edges[3].mean.y - 0.05, edges[3].mean.phi + 0.03};
  edges[7].mean = Pose2{edges[7].mean.x + 0.02, edges[7].mean.y, edges[7].mean.phi};
  edges[6].mean.phi += 0.02;
  auto cost = [&](const std::vector<Pose2>& p) {
    double c = 0.0;
    for (const GraphEdge& e : edges) {
      const Eigen::Vector3d r = edgeResidual(e, p[e.from], p[e.to]);
      c += r.dot(e.information * r);
    }
    return c;
  };
  std::vector<Pose2> optimum = truth;
  optimisePoseGraph(edges, optimum);
  const double at_optimum = cost(optimum);
  // The gradient by central differences along each coordinate of each free pose (the frames'
  // headings only: their positions are in no residual), against the cost itself; and the cost
  // 1 mm or 1 mrad either side along each.
  double gradient = 0.0, lowest_nearby = 1e300;
  for (int k = 1; k < 6; ++k) {
    for (int axis = (k >= 4 ? 2 : 0); axis < 3; ++axis) {
      const double h = 1e-6;
      std::vector<Pose2> plus = optimum, minus = optimum;
      double* cp = axis == 0 ? &plus[k].x : axis == 1 ? &plus[k].y : &plus[k].phi;
      double* cm = axis == 0 ? &minus[k].x : axis == 1 ? &minus[k].y : &minus[k].phi;
      *cp += h;
      *cm -= h;
      gradient = std::max(gradient, std::abs(cost(plus) - cost(minus)) / (2 * h));
      *cp += 1e-3 - h;
      *cm -= 1e-3 - h;
      lowest_nearby = std::min({lowest_nearby, cost(plus), cost(minus)});
    }
  }
  std::printf("[ figures  ] from poses started off: largest error %.2g (frame heading %.2g, its position moved %.2g m); with "
              "disagreeing edges: cost %.6g at the optimum, largest gradient %.3g, lowest 1 mm or 1 mrad away %.6g\n",
              worst, frame_heading, frame_moved, at_optimum, gradient, lowest_nearby);
  EXPECT_LT(worst, 1e-6);
  EXPECT_LT(frame_heading, 1e-6);
  EXPECT_LT(frame_moved, 1e-9);
  EXPECT_GT(at_optimum, 1.0);  // the edges do disagree
  EXPECT_LT(gradient, 1e-3 * at_optimum);
  EXPECT_GT(lowest_nearby, at_optimum);
  EXPECT_NEAR(optimum[0].x, truth[0].x, 1e-12);  // the first pose holds
  EXPECT_NEAR(optimum[0].phi, truth[0].phi, 1e-12);
}

// The whole correction on plant2, its tour driven there and back (so that places are seen
// again): with drifting odometry (0.03) the poses come nearer the truth, in position and in
// heading (the map's balanced accuracy is printed: on this run it does not follow); with exact
// odometry they stay near it, the noise estimated from the run being small. With every match turned away (no overlap is enough)
// the poses are odometry's, to rounding.
TEST(PoseGraph, CorrectsDriftAndStaysNearExactOdometry) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  const Plant plant = makePreset("plant2");
  const auto inserter = makeInserter("mlp", robot, "", LocalMapGeometry{});
  const Trajectory there_and_back = thereAndBack(plant, robot);
  SimulationOptions noisy;
  noisy.seed = 7;
  noisy.odometry_noise = {0.03, 0.03, 0.03, 0.03};
  const SimulatedRun drifting = simulateRun(plant, robot, there_and_back, noisy);
  const std::vector<SonarRing> rings = odometryRings(robot, drifting);
  std::vector<Pose2> odometry;
  for (const SonarRing& r : rings) odometry.push_back(r.pose);
  const PoseGraphResult result = optimiseTrajectory(rings, *inserter, robot);
  ASSERT_EQ(result.poses.size(), rings.size());
  const auto raw = poseErrors(rings, odometry, drifting), corrected = poseErrors(rings, result.poses, drifting);
  // The map at the corrected poses.
  auto mapAt = [&](const std::vector<Pose2>& poses) {
    SonarGridMap map(-3, 14, -3, 10, 0.05f);
    map.configure(robot, makeInserter("mlp", robot, "", LocalMapGeometry{}));
    insertRingsAt(rings, poses, map);
    return balancedAccuracy(map, plant, drifting);
  };
  const double ba_raw = mapAt(odometry), ba_corrected = mapAt(result.poses);
  std::printf("[ figures  ] plant2, odometry noise 0.03, %zu rings, %d sub-maps (%d sequential, %d loop matches, %d rejected; "
              "%d headings from the walls' directions, %d rejected; %d offsets from echo planes): rms position error %.4f m "
              "raw, %.4f m corrected; heading %.2f, %.2f deg; balanced accuracy %.4f, %.4f\n",
              rings.size(), result.submaps, result.sequential_matches, result.loop_matches, result.rejected_matches,
              result.direction_matches, result.rejected_directions, result.plane_matches, raw.first, corrected.first, raw.second,
              corrected.second, ba_raw, ba_corrected);
  EXPECT_GT(result.direction_matches, 0);
  EXPECT_GT(result.plane_matches, 0);
  // Without the walls' directions, the echoes' planes still placing the sub-maps (printed: on
  // this run, with its shorter sub-maps, the graph's heading is better without them; on the
  // validation plants it is worse, docs/RESULTS.md).
  PoseGraphOptions no_directions;
  no_directions.direction_sigma_rad = 0.0;
  const PoseGraphResult without = optimiseTrajectory(rings, *inserter, robot, no_directions);
  const auto without_errors = poseErrors(rings, without.poses, drifting);
  std::printf("[ figures  ] without the walls' directions: rms position error %.4f m, heading %.2f deg\n", without_errors.first,
              without_errors.second);
  EXPECT_EQ(without.direction_matches, 0);
  // Shorter sub-maps where odometry drifts as much as here.
  EXPECT_LT(result.submap_rings, PoseGraphOptions{}.submap_rings);
  EXPECT_GE(result.submap_rings, PoseGraphOptions{}.min_submap_rings);
  EXPECT_GT(result.loop_matches, 0);
  EXPECT_TRUE(result.noise_estimated);
  EXPECT_LT(corrected.first, 0.8 * raw.first);
  EXPECT_LT(corrected.second, 0.8 * raw.second);
  // The noise says odometry drifts: no consistency check, the corrected poses stand. Checked
  // anyway, the run's halves agree better at them.
  EXPECT_GT(result.odometry_noise[0], PoseGraphOptions{}.check_below_noise);
  EXPECT_FALSE(result.consistency.checked);
  EXPECT_FALSE(result.consistency.kept_odometry);
  const ConsistencyVerdict forced = checkConsistency(rings, result.poses, *inserter, robot, PoseGraphOptions{});
  std::printf("[ figures  ] drifting run: the halves agree %.1f at the corrected poses, %.1f at odometry's\n", forced.corrected,
              forced.odometry);
  EXPECT_GT(forced.corrected, forced.odometry);

  SimulationOptions exact_odometry = noisy;
  exact_odometry.odometry_noise = {0, 0, 0, 0};
  const SimulatedRun clean = simulateRun(plant, robot, there_and_back, exact_odometry);
  const std::vector<SonarRing> exact = odometryRings(robot, clean);
  PoseGraphOptions unchecked;  // the graph's own poses
  unchecked.check_consistency = false;
  const PoseGraphResult exact_result = optimiseTrajectory(exact, *inserter, robot, unchecked);
  const auto kept = poseErrors(exact, exact_result.poses, clean);
  std::printf("[ figures  ] plant2, exact odometry: odometry noise estimated %.2g (drifting run: %.2g); corrected poses rms "
              "%.4f m, %.2f deg from the truth\n",
              exact_result.odometry_noise[0], result.odometry_noise[0], kept.first, kept.second);
  EXPECT_LT(exact_result.odometry_noise[0], result.odometry_noise[0]);
  EXPECT_LT(kept.first, 0.07);
  EXPECT_LT(kept.second, 1.5);
  // With the check (the noise estimated as small as here), odometry's poses stand unless the
  // halves agree better at the graph's.
  const PoseGraphResult checked = optimiseTrajectory(exact, *inserter, robot);
  EXPECT_TRUE(checked.consistency.checked);
  std::printf("[ figures  ] exact run: the halves agree %.1f at the graph's poses, %.1f at odometry's: %s\n",
              checked.consistency.corrected, checked.consistency.odometry, checked.consistency.kept_odometry ? "odometry's stand" : "the graph's kept");
  EXPECT_EQ(checked.consistency.kept_odometry, !(checked.consistency.corrected > checked.consistency.odometry));
  if (checked.consistency.kept_odometry) {
    for (size_t k = 0; k < exact.size(); ++k) EXPECT_EQ(checked.poses[k].phi, exact[k].pose.phi);
  }
  PoseGraphOptions none = unchecked;
  none.min_overlap = 2.0;  // no match can be used
  none.direction_sigma_rad = 0.0;  // nor the walls' directions
  none.echo_planes = false;        // nor the echoes' planes
  const PoseGraphResult unmatched = optimiseTrajectory(rings, *inserter, robot, none);
  EXPECT_EQ(unmatched.loop_matches + unmatched.sequential_matches + unmatched.direction_matches + unmatched.plane_matches, 0);
  double largest = 0.0;
  for (size_t k = 0; k < rings.size(); ++k) {
    largest = std::max({largest, std::abs(unmatched.poses[k].x - odometry[k].x), std::abs(unmatched.poses[k].y - odometry[k].y),
                        std::abs(wrapPi(unmatched.poses[k].phi - odometry[k].phi))});
  }
  EXPECT_LT(largest, 1e-6);
  PoseGraphOptions bad;
  bad.submap_rings = 1;
  EXPECT_THROW(optimiseTrajectory(rings, *inserter, robot, bad), std::invalid_argument);
  EXPECT_TRUE(optimiseTrajectory({}, *inserter, robot).poses.empty());
}

// Odometry with a differential drive's systematic error (every turn 3% long, half a degree
// gained per metre): the graph alone takes much of the drift for noise; fitted to the graph and
// corrected, odometry's error comes out near what was put in, and the graph run again from the
// corrected odometry places the rings closer to the truth. With exact odometry the fit finds
// nothing significant and nothing is run again.
TEST(PoseGraph, FitsAndCorrectsOdometrysSystematicError) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  const Plant plant = makePreset("plant2");
  const auto inserter = makeInserter("mlp", robot, "", LocalMapGeometry{});
  const Trajectory there_and_back = thereAndBack(plant, robot);
  SimulationOptions biased;
  biased.seed = 7;
  biased.odometry_bias.rotation_scale = 0.03;
  biased.odometry_bias.drift_rad_per_m = 0.5 * M_PI / 180.0;
  const SimulatedRun run = simulateRun(plant, robot, there_and_back, biased);
  const std::vector<SonarRing> rings = odometryRings(robot, run);

  // Corrected for the bias it has, odometry turns as the true path does from the first ring on
  // (whose pose it keeps: the banks fired before the first ring was complete already turned it
  // by the bias), to the ring steps' second order (the simulator biases every bank's step, the
  // correction every ring's).
  OdometryBias known;
  known.rotation_scale = biased.odometry_bias.rotation_scale;
  known.drift_rad_per_m = biased.odometry_bias.drift_rad_per_m;
  std::vector<Pose2> odometry;
  for (const SonarRing& r : rings) odometry.push_back(r.pose);
  const std::vector<SonarRing> undone = correctOdometryBias(rings, known);
  std::map<double, Pose2> truth;
  for (const auto& f : run.firings) truth[f.t] = f.true_pose;
  const double first = wrapPi(undone[0].pose.phi - truth.at(undone[0].time_s).phi);
  double turn_error = 0.0, position_error = 0.0;
  for (const SonarRing& r : undone) {
    const Pose2& t = truth.at(r.time_s);
    turn_error = std::max(turn_error, std::abs(wrapPi(r.pose.phi - t.phi - first)));
    position_error = std::max(position_error, std::hypot(r.pose.x - t.x, r.pose.y - t.y));
  }
  const auto raw = poseErrors(rings, odometry, run);
  std::printf("[ figures  ] odometry corrected for the bias put in: turns within %.3f deg of the truth's, positions within %.3f m "
              "(raw: %.2f deg, %.3f m rms)\n",
              turn_error * 180.0 / M_PI, position_error, raw.second, raw.first);
  EXPECT_LT(turn_error, 0.1 * M_PI / 180.0);
  EXPECT_LT(position_error, 0.05);
  EXPECT_GT(raw.second, 3.0) << "the bias turns odometry by several degrees";

  PoseGraphOptions once;
  once.bias_rounds = 0;
  const PoseGraphResult plain = optimiseTrajectory(rings, *inserter, robot, once);
  const PoseGraphResult result = optimiseTrajectory(rings, *inserter, robot);
  const auto plain_errors = poseErrors(rings, plain.poses, run), errors = poseErrors(rings, result.poses, run);
  std::printf("[ figures  ] plant2 there and back, odometry 3%% long on turns and 0.5 deg/m: rms heading error %.2f deg raw, "
              "%.2f with the graph alone, %.2f with the bias fitted (%d rounds: %.2f%%, %.2f deg/m; last fit %.2f%% +- %.2f, "
              "%.2f +- %.2f deg/m over %d intervals); rms position %.3f, %.3f, %.3f m\n",
              raw.second, plain_errors.second, errors.second, result.bias_rounds, 100.0 * result.bias_applied.rotation_scale,
              result.bias_applied.drift_rad_per_m * 180.0 / M_PI, 100.0 * result.bias_fit.rotation_scale,
              100.0 * result.bias_fit.rotation_scale_sd, result.bias_fit.drift_rad_per_m * 180.0 / M_PI,
              result.bias_fit.drift_sd * 180.0 / M_PI, result.bias_fit.intervals, raw.first, plain_errors.first, errors.first);
  EXPECT_EQ(plain.bias_rounds, 0);
  EXPECT_GE(result.bias_rounds, 1);
  EXPECT_NEAR(result.bias_applied.rotation_scale, 0.03, 0.012);
  EXPECT_LT(errors.second, 0.8 * plain_errors.second);
  EXPECT_LT(errors.first, plain_errors.first);

  SimulationOptions exact = biased;
  exact.odometry_bias = {};
  const std::vector<SonarRing> exact_rings = odometryRings(robot, simulateRun(plant, robot, there_and_back, exact));
  const PoseGraphResult exact_result = optimiseTrajectory(exact_rings, *inserter, robot);
  std::printf("[ figures  ] exact odometry: the fit %.3f%% +- %.3f, %.3f +- %.3f deg/m\n", 100.0 * exact_result.bias_fit.rotation_scale,
              100.0 * exact_result.bias_fit.rotation_scale_sd, exact_result.bias_fit.drift_rad_per_m * 180.0 / M_PI,
              exact_result.bias_fit.drift_sd * 180.0 / M_PI);
  EXPECT_EQ(exact_result.bias_rounds, 0);
  EXPECT_LT(std::abs(exact_result.bias_fit.rotation_scale), 0.005);
  // Too few sub-maps to fit: nothing.
  EXPECT_EQ(estimateOdometryBias(rings, PoseGraphExport{}).intervals, 0);
  OdometryBias impossible;
  impossible.rotation_scale = -1.0;
  EXPECT_THROW(correctOdometryBias(rings, impossible), std::invalid_argument);
}

// The halves' agreement: highest at the true poses; lower with the second half turned 5 degrees
// about its first ring (a bent trajectory, the walls it saw again doubled); 0 where the halves
// do not meet.
TEST(PoseGraph, HalvesAgreeBestAtTheTruePoses) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  const std::vector<SonarRing> rings = exactThereAndBackRings(robot, 4);
  const auto inserter = makeInserter("mlp", robot, "", LocalMapGeometry{});
  const PoseGraphOptions o;
  std::vector<Pose2> truth, bent, apart;
  for (const SonarRing& r : rings) truth.push_back(r.pose);
  const size_t half = rings.size() / 2;
  const Pose2 pivot = truth[half], turn{0.0, 0.0, 5.0 * M_PI / 180.0};
  bent = apart = truth;
  for (size_t k = half; k < rings.size(); ++k) {
    bent[k] = compose(compose(pivot, turn), between(pivot, truth[k]));
    apart[k].x += 100.0;
  }
  const double at_truth = halvesConsistency(rings, truth, *inserter, robot, o);
  const double at_bent = halvesConsistency(rings, bent, *inserter, robot, o);
  const double at_apart = halvesConsistency(rings, apart, *inserter, robot, o);
  std::printf("[ figures  ] plant2 there and back: the halves agree %.1f at the true poses, %.1f with the second half turned 5 deg, "
              "%.1f 100 m apart\n", at_truth, at_bent, at_apart);
  EXPECT_GT(at_truth, 0.0);
  EXPECT_LT(at_bent, 0.8 * at_truth);
  EXPECT_EQ(at_apart, 0.0);
  EXPECT_THROW(halvesConsistency(rings, std::vector<Pose2>(3), *inserter, robot, o), std::invalid_argument);
}

// In the featureless corridor with exact odometry, the sub-maps say nothing along the axis:
// the graph leaves the along-axis position to odometry.
TEST(PoseGraph, FeaturelessCorridorLeavesTheAxisToOdometry) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  const SimulatedRun run = straightCorridorRun(robot);
  const std::vector<SonarRing> rings = mapRun(robot, run, false, nullptr, 16.0).rings;
  PoseGraphOptions o;
  o.check_consistency = false;  // the graph's own poses
  const PoseGraphResult result = optimiseTrajectory(rings, *makeInserter("mlp", robot, "", LocalMapGeometry{}), robot, o);
  double along = 0.0, across = 0.0, heading = 0.0;
  int n = 0;
  for (size_t k = 0; k < rings.size(); ++k) {
    const Pose2& p = rings[k].pose;  // odometry, exact here
    if (p.x < 3.0 || p.x > 11.0) continue;
    ++n;
    along = std::max(along, std::abs(result.poses[k].x - p.x));
    across = std::max(across, std::abs(result.poses[k].y - p.y));
    heading = std::max(heading, std::abs(wrapPi(result.poses[k].phi - p.phi)) * 180.0 / M_PI);
  }
  std::printf("[ figures  ] corridor, pose graph (%d sub-maps, %d matches), %d rings in the middle 8 m: largest correction along "
              "the axis %.4f m, across %.4f m, heading %.2f deg\n",
              result.submaps, result.sequential_matches + result.loop_matches, n, along, across, heading);
  ASSERT_GT(n, 50);
  EXPECT_LT(along, 0.05);
  EXPECT_LT(across, 0.05);
  EXPECT_LT(heading, 1.5);
}

// The match kernel of every instruction set against its definition computed in double: the
// weighted sum of the window's bilinear values at the moved points, points whose four cells
// are not all inside left out (some of the random points fall outside on purpose).
TEST(PoseCorrection, MatchKernelsAgreeWithTheDefinition) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  const int wx = 37, wy = 29, n = 203;
  std::vector<float> window(static_cast<size_t>(wx) * wy), x(n), y(n), w(n), dx, dy;
  for (auto& v : window) v = unit(rng);
  for (int i = 0; i < n; ++i) {
    x[i] = 18.0f + 20.0f * unit(rng);
    y[i] = 14.0f + 16.0f * unit(rng);
    w[i] = 4.0f * unit(rng);
  }
  for (int b = -3; b <= 3; ++b)
    for (int e = -3; e <= 3; ++e) {
      dx.push_back(0.37f * b);
      dy.push_back(0.29f * e);
    }
  const int candidates = static_cast<int>(dx.size());
  std::vector<double> want(candidates, 0.0);
  int outside = 0;
  for (int k = 0; k < candidates; ++k) {
    for (int i = 0; i < n; ++i) {
      const double fx = x[i] + dx[k], fy = y[i] + dy[k];
      const int ix = static_cast<int>(std::floor(fx)), iy = static_cast<int>(std::floor(fy));
      if (ix < 0 || iy < 0 || ix + 1 >= wx || iy + 1 >= wy) {
        ++outside;
        continue;
      }
      const double u = fx - ix, v = fy - iy;
      const float* r0 = &window[static_cast<size_t>(iy) * wx + ix];
      const float* r1 = r0 + wx;
      want[k] += w[i] * ((1 - v) * ((1 - u) * r0[0] + u * r0[1]) + v * ((1 - u) * r1[0] + u * r1[1]));
    }
  }
  EXPECT_GT(outside, 100);
  for (const char* cap : {"", "avx2-fma", "baseline"}) {
    if (*cap) setenv("SONAR_NN_KERNELS", cap, 1);
    const kernels::Kernels best = kernels::bestKernels();
    unsetenv("SONAR_NN_KERNELS");
    std::vector<double> got(candidates);
    best.match(kernels::MatchInput{x.data(), y.data(), w.data(), n, window.data(), wx, wy, dx.data(), dy.data(), candidates},
               got.data());
    double worst = 0.0;
    for (int k = 0; k < candidates; ++k) worst = std::max(worst, std::abs(got[k] - want[k]));
    std::printf("[ figures  ] match kernel %s: max |score - definition| %.2e over %d candidates\n", best.name.c_str(), worst,
                candidates);
    EXPECT_LT(worst, 1e-3);
  }
}

}  // namespace
}  // namespace sonar_nn
