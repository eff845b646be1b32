// sonar_nn bench: per-ring insertion time of every model, replay throughput, and time and
// peak memory as the plant and the log grow. Medians over repetitions in one run.
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <map>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli.h"
#include "options.h"
#include "sonar_nn_mapping/mapping/sensor_model_registry.h"
#include "sonar_nn_mapping/eval/model_comparison.h"
#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/common/params_path.h"
#include "sonar_nn_mapping/io/rawlog.h"
#include "sonar_nn_mapping/mapping/pose_correction.h"
#include "sonar_nn_mapping/mapping/pose_graph.h"
#include "sonar_nn_mapping/mapping/replay.h"
#include "sonar_nn_mapping/sim/simulator.h"
#include "sonar_nn_mapping/world/presets.h"

extern char** environ;

namespace sonar_nn::cli {
namespace {

using Clock = std::chrono::steady_clock;

struct BenchOptions {
  std::string robot, out, work = "/tmp/sonar_nn_bench";
  std::string exe;  ///< the sonar_nn timed as a process; empty: this executable
  std::string json;                   ///< also write the figures as JSON here
  std::vector<std::string> nn_models;  ///< extra learned models timed beside the shipped one
  std::string models;                  ///< comma-separated compared models timed (empty: all); mrpt always
  int repetitions = 5;
  bool quick = false;
  bool insertion_only = false;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  return v[k];
}

std::string fmt(double v, int digits = 3) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

// Rings of a simulated run, assembled as the mapper does.
std::vector<SonarRing> ringsOf(const SimulatedRun& run, const RobotConfig& robot) {
  RingAssembler assembler(robot);
  std::vector<SonarRing> rings;
  for (const auto& f : run.firings) {
    for (const auto& r : f.readings) {
      if (auto ring = assembler.add(r.sonar_index, r.range_m, f.odometry, f.t)) rings.push_back(*ring);
    }
  }
  return rings;
}

// The run repeated until it has at least `rings` rings (time shifted each time).
SimulatedRun repeated(const SimulatedRun& run, size_t rings) {
  SimulatedRun out;
  const double period = run.firings.empty() ? 0.0 : run.firings.back().t + 0.25;
  for (size_t k = 0; out.rings < rings; ++k) {
    const size_t need = rings - out.rings;
    const size_t banks = run.rings ? run.firings.size() / run.rings : 1;
    const size_t take = std::min(run.rings, need) * banks;
    for (size_t i = 0; i < take; ++i) {
      Firing f = run.firings[i];
      f.t += k * period;
      out.firings.push_back(std::move(f));
    }
    out.rings += std::min(run.rings, need);
  }
  return out;
}

struct ChildResult {
  double seconds = 0;
  double peak_mib = 0;
  int status = -1;
};

// Runs `sonar_nn map`, returning its wall time and the peak resident memory it reports in
// its summary (its own VmHWM: a spawned child's rusage would count the parent's pages).
ChildResult runChild(const std::vector<std::string>& args, const std::string& summary) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const auto start = Clock::now();
  ChildResult r;
  if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ) != 0) {
    posix_spawn_file_actions_destroy(&actions);
    throw std::runtime_error("bench: cannot start " + args.front());
  }
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  posix_spawn_file_actions_destroy(&actions);
  r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  // A failed run is no measurement: never a row of zeros.
  if (r.status != 0) {
    std::string command;
    for (const auto& a : args) command += (command.empty() ? "" : " ") + a;
    throw std::runtime_error("bench: '" + command + "' failed (exit status " + std::to_string(r.status) + ")");
  }
  r.peak_mib = nlohmann::json::parse(readTextFile(summary))["peak_memory_mib"].get<double>();
  return r;
}

// The sonar_nn to time as a separate process: --exe, else this executable, which must then
// be sonar_nn itself (a program embedding the command line, such as a test, would start
// itself again).
std::string mapperExecutable(const std::string& given) {
  if (!given.empty()) {
    if (::access(given.c_str(), X_OK) != 0) throw InputError("--exe: " + given + ": not an executable file");
    return given;
  }
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe");
  if (self.filename() != "sonar_nn") {
    throw InputError("bench: this program (" + self.string() + ") is not sonar_nn: pass --exe PATH_TO_SONAR_NN");
  }
  return self.string();
}

// A square room of side L with a pillar grid, and a path round it at 1 m from the walls.
Plant squarePlant(double side) {
  Plant p;
  p.name = "square-" + std::to_string(static_cast<int>(side)) + "m";
  const std::vector<Vec2> c{Vec2(0, 0), Vec2(side, 0), Vec2(side, side), Vec2(0, side)};
  for (size_t i = 0; i < 4; ++i) p.walls.push_back(Wall{c[i], c[(i + 1) % 4], Surface{0.0}});
  for (double x = 5; x < side - 2; x += 5)
    for (double y = 5; y < side - 2; y += 5) p.cylinders.push_back(Cylinder{Vec2(x, y), 0.2, Surface{0.0}});
  p.start = Pose2{1.0, 1.0, 0.0};
  return p;
}

void runBench(const BenchOptions& o) {
  std::vector<std::string> models = splitList(o.models);
  std::vector<std::string> known = comparedModels();
  known.push_back("mlp+correction");
  known.push_back("mlp+particles");
  known.push_back("mlp+graph");
  for (const auto& m : models) {
    if (std::find(known.begin(), known.end(), m) == known.end()) throw InputError("--models: unknown model '" + m + "'");
  }
  auto wanted = [&](const std::string& m) {  // mrpt always: the ratios' reference
    return models.empty() || m == "mrpt" || std::find(models.begin(), models.end(), m) != models.end();
  };
  const RobotConfig robot = loadRobotConfig(givenOrShipped(o.robot, kShippedRobotFile));
  makeDirectories(o.work);
  std::ostringstream md;
  const Plant plant = makePreset("plant2");
  const Trajectory trajectory = planAutoTrajectory(plant, robot);
  SimulationOptions sim;
  sim.seed = 1;
  const SimulatedRun run = simulateRun(plant, robot, trajectory, sim);
  const std::vector<SonarRing> rings = ringsOf(run, robot);

  // 1. Per-ring insertion time, every model on the same rings.
  std::cout << "bench: per-ring insertion, " << rings.size() << " rings of plant2 x " << o.repetitions << " repetitions" << std::endl;
  md << "## Per-ring insertion time\n\n" << rings.size() << " rings of a simulated B21 run in plant2 (24 sonars), each model on the same rings, "
     << o.repetitions << " repetitions; a fresh 5 cm grid each time. `mlp` includes occlusion and explaining away (its defaults), `mlp, explain away off` leaves explaining away out, `mlp, occlusion and explain away off` neither (the map is not read); `mlp+correction`: the learned model with pose correction on (default settings), its match included; `mlp+particles`: the particle filter (`--particles " << ParticleFilterOptions{}.particles << "`, on both cores), every particle's weighing and insertion included.\n\n"
     << "| model | median (ms) | p95 (ms) | median / MRPT stock |\n|---|---|---|---|\n";
  std::map<std::string, double> medians;
  std::vector<std::pair<std::string, std::vector<double>>> all;
  // Every compared model, then each extra network as "mlp:<file stem>".
  std::vector<std::pair<std::string, std::shared_ptr<RingInserter>>> timed;
  for (const auto& model : comparedModels()) {
    if (wanted(model)) timed.emplace_back(model, makeInserter(model, robot, "", LocalMapGeometry{}, &plant));
  }
  if (wanted("mlp")) {  // what reading the map costs: the learned model without explaining away, then without occlusion too
    ModelSettings no_explain;
    no_explain.explain_away = 0.0;
    timed.emplace_back("mlp, explain away off", makeInserter("mlp", robot, "", LocalMapGeometry{}, nullptr, no_explain));
    ModelSettings neither = no_explain;
    neither.occlusion_log_odds = 0.0;
    timed.emplace_back("mlp, occlusion and explain away off", makeInserter("mlp", robot, "", LocalMapGeometry{}, nullptr, neither));
  }
  for (const auto& file : o.nn_models) {
    timed.emplace_back("mlp:" + std::filesystem::path(file).stem().string(), makeInserter("mlp", robot, file, LocalMapGeometry{}));
  }
  // The learned model with more on top, each timed as a whole per ring: pose correction (the
  // default settings; match, then insertion) and the particle filter (its defaults: every
  // particle weighed, then fused into its map).
  std::vector<std::pair<std::string, std::function<void(SonarGridMap&)>>> learned_with;
  if (wanted("mlp+correction")) {
    learned_with.emplace_back("mlp+correction", [&](SonarGridMap& map) {
      map.setPoseCorrector(std::make_unique<PoseCorrector>(makeLearnedModel(robot, "")));
    });
  }
  if (wanted("mlp+particles")) {
    learned_with.emplace_back("mlp+particles", [](SonarGridMap& map) { map.setParticleFilter(std::make_unique<ParticleFilter>(map)); });
  }
  // Every ring's insertion into a fresh 5 cm grid, in milliseconds.
  auto timeRings = [&](std::shared_ptr<RingInserter> inserter, const std::function<void(SonarGridMap&)>& setup,
                       std::vector<double>& out) {
    SonarGridMap map(-3, 10, -3, 8, 0.05f);
    map.configure(robot, std::move(inserter));
    if (setup) setup(map);
    for (const auto& ring : rings) {
      const auto t0 = Clock::now();
      map.insertRing(ring);
      out.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
  };
  // Repetitions outermost, every model once in each: a change in the machine's load between
  // repetitions then falls on all models alike, and the ratios stay fair.
  std::vector<std::vector<double>> ms(timed.size() + learned_with.size());
  for (int rep = 0; rep < o.repetitions; ++rep) {
    for (size_t m = 0; m < timed.size(); ++m) timeRings(timed[m].second, nullptr, ms[m]);
    for (size_t k = 0; k < learned_with.size(); ++k) {
      timeRings(makeInserter("mlp", robot, "", LocalMapGeometry{}), learned_with[k].second, ms[timed.size() + k]);
    }
  }
  for (size_t m = 0; m < ms.size(); ++m) {
    const std::string& name = m < timed.size() ? timed[m].first : learned_with[m - timed.size()].first;
    medians[name] = percentile(ms[m], 0.5);
    all.emplace_back(name, ms[m]);
  }
  // The pose graph works offline on the whole run: its time a ring is the whole (sub-maps,
  // matches, optimisation, then the map made again at the corrected poses) over the rings.
  std::vector<double> graph_ms;
  if (wanted("mlp+graph")) {
    const std::shared_ptr<RingInserter> learned = makeInserter("mlp", robot, "", LocalMapGeometry{});
    for (int rep = 0; rep < o.repetitions; ++rep) {
      const auto t0 = Clock::now();
      const PoseGraphResult result = optimiseTrajectory(rings, *learned, robot);
      SonarGridMap map(-3, 10, -3, 8, 0.05f);
      map.configure(robot, makeInserter("mlp", robot, "", LocalMapGeometry{}));
      insertRingsAt(rings, result.poses, map);
      graph_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / rings.size());
    }
  }
  nlohmann::json js;
  js["robot"] = robot.name;
  js["insertion_rings"] = rings.size();
  js["repetitions"] = o.repetitions;
  for (const auto& [model, ms] : all) {
    md << "| " << model << " | " << fmt(percentile(ms, 0.5), 4) << " | " << fmt(percentile(ms, 0.95), 4) << " | "
       << fmt(percentile(ms, 0.5) / medians["mrpt"], 2) << " |\n";
    js["insertion_ms"][model] = percentile(ms, 0.5);
    js["insertion_p95_ms"][model] = percentile(ms, 0.95);
    js["insertion_ratio"][model] = percentile(ms, 0.5) / medians["mrpt"];
  }
  if (!graph_ms.empty()) {
    md << "\n`mlp+graph` (`map --correct-poses --pose-graph`, offline): the whole run's sub-maps, matches, optimisation and "
       << "second mapping pass over its " << rings.size() << " rings, median of " << graph_ms.size() << " repetitions: **"
       << fmt(percentile(graph_ms, 0.5), 4) << " ms a ring**, " << fmt(percentile(graph_ms, 0.5) / medians["mrpt"], 2)
       << " x MRPT stock's insertion.\n";
    js["pose_graph_ms_per_ring"] = percentile(graph_ms, 0.5);
  }
  auto finish = [&] {
    std::cout << "\n" << md.str();
    if (!o.out.empty()) {
      writeFileAtomically(o.out, md.str());
      std::cout << "wrote " << o.out << "\n";
    }
    if (!o.json.empty()) {
      writeFileAtomically(o.json, js.dump(2) + "\n");
      std::cout << "wrote " << o.json << "\n";
    }
  };
  if (o.insertion_only) {
    finish();
    return;
  }

  // 2. A one-hour B21 log (4 Hz, 14,400 rings): streaming replay in this process, and the
  // command line's `map` on it as a user runs it.
  const size_t hour_rings = 14400;
  const SimulatedRun hour_run = repeated(run, hour_rings);
  const std::string hour_log = o.work + "/hour.rawlog";
  writeRunRawlog(hour_log, hour_run, robot);
  std::cout << "bench: a one-hour log, " << hour_run.rings << " rings" << std::endl;
  // Single-threaded, as the live node maps, and pipelined over two cores, as `map` replays.
  std::vector<double> replay_s, single_s;
  for (int rep = 0; rep < std::max(1, o.repetitions / 2); ++rep) {
    for (bool pipelined : {false, true}) {
      SonarGridMap map(-3, 10, -3, 8, 0.05f);
      map.configure(robot, makeInserter("mlp", robot, "", LocalMapGeometry{}));
      map.setPipelined(pipelined);
      ObservationReplayer replayer(map);
      const auto t0 = Clock::now();
      forEachRawlogObservation(hour_log, [&](const mrpt::obs::CObservation::Ptr& obs) { replayer.feed(*obs); });
      map.finishInsertions();
      (pipelined ? replay_s : single_s).push_back(std::chrono::duration<double>(Clock::now() - t0).count());
      if (map.stats().rings != hour_rings) throw std::runtime_error("bench: the one-hour log replayed " + std::to_string(map.stats().rings) + " rings");
    }
  }
  const std::string exe = mapperExecutable(o.exe);
  const ChildResult hour_cli = runChild({exe, "map", "--rawlog", hour_log, "--model", "mlp", "--out", o.work + "/hour_map"},
                                        o.work + "/hour_map/summary.json");
  const double hour_s = percentile(replay_s, 0.5), hour_single_s = percentile(single_s, 0.5);
  md << "\n## A one-hour log\n\nA one-hour B21 log (4 Hz, " << hour_run.rings << " rings of plant2, " << hour_run.firings.size()
     << " bank firings), streaming replay in one process (read, ring assembly, MLP, Eq. 4, Bayes), median of "
     << replay_s.size() << " runs: **" << fmt(hour_s, 2) << " s** pipelined on two cores as `map` replays ("
     << fmt(hour_rings / hour_s, 0) << " rings/s), " << fmt(hour_single_s, 2)
     << " s on one thread as the live node maps. `sonar_nn map --model mlp` on it, the whole process (start-up, both "
     << "passes, writing the map): " << fmt(hour_cli.seconds, 2) << " s, peak memory " << fmt(hour_cli.peak_mib, 1) << " MiB.\n";
  js["hour_log_rings"] = hour_run.rings;
  js["hour_log_s"] = hour_s;
  js["hour_log_rings_per_s"] = hour_rings / hour_s;
  js["hour_log_single_thread_s"] = hour_single_s;
  js["hour_log_cli_s"] = hour_cli.seconds;
  js["hour_log_cli_peak_mib"] = hour_cli.peak_mib;
  const ChildResult hour_corrected =
      runChild({exe, "map", "--rawlog", hour_log, "--model", "mlp", "--correct-poses", "--out", o.work + "/hour_map_corrected"},
               o.work + "/hour_map_corrected/summary.json");
  md << "With pose correction (`map --correct-poses`, default settings): " << fmt(hour_corrected.seconds, 2) << " s ("
     << fmt(1000.0 * hour_corrected.seconds / hour_rings, 3) << " ms a ring), peak memory " << fmt(hour_corrected.peak_mib, 1)
     << " MiB.\n";
  js["hour_log_corrected_cli_s"] = hour_corrected.seconds;
  const ChildResult hour_graph = runChild(
      {exe, "map", "--rawlog", hour_log, "--model", "mlp", "--correct-poses", "--pose-graph", "--out", o.work + "/hour_map_graph"},
      o.work + "/hour_map_graph/summary.json");
  md << "With the pose graph (`map --correct-poses --pose-graph`): " << fmt(hour_graph.seconds, 2) << " s ("
     << fmt(1000.0 * hour_graph.seconds / hour_rings, 3) << " ms a ring), peak memory " << fmt(hour_graph.peak_mib, 1) << " MiB.\n";
  js["hour_log_graph_cli_s"] = hour_graph.seconds;
  js["hour_log_graph_cli_peak_mib"] = hour_graph.peak_mib;

  // 3. Time and peak memory as the plant grows and as the log grows (the real CLI, one process each).
  md << "\n## Scale: the plant grows\n\n`sonar_nn map --model mlp` on 2,000 rings driven round a square room with pillars; "
     << "the map covers the room plus 3 m.\n\n| plant | map cells | time (s) | peak memory (MiB) |\n|---|---|---|---|\n";
  for (double side : o.quick ? std::vector<double>{10, 30} : std::vector<double>{10, 30, 100}) {
    const Plant square = squarePlant(side);
    const double inset = 1.0;
    Trajectory loop{{Vec2(inset, inset), Vec2(side - inset, inset), Vec2(side - inset, side - inset), Vec2(inset, side - inset),
                     Vec2(inset, inset)}, 0.0};
    RobotConfig fast = robot;
    fast.motion.speed_mps = std::max(0.3, 4 * (side - 2 * inset) / 480.0);  // 2,000 rings at 4 Hz for one loop
    SimulatedRun r = simulateRun(square, fast, loop, sim);
    r = repeated(r, 2000);
    const std::string log = o.work + "/square" + std::to_string(static_cast<int>(side)) + ".rawlog";
    writeRunRawlog(log, r, robot);
    std::cout << "bench: plant " << side << " m" << std::endl;
    const ChildResult c = runChild({exe, "map", "--rawlog", log, "--model", "mlp", "--out", o.work + "/square_map"},
                                   o.work + "/square_map/summary.json");
    const double cells = std::pow((side + 6) / 0.05, 2);
    md << "| " << side << " m x " << side << " m | " << fmt(cells / 1e6, 2) << " M | " << fmt(c.seconds, 2) << " | "
       << fmt(c.peak_mib, 1) << " |\n";
    js["plant_scale"].push_back({{"side_m", side}, {"cells", cells}, {"seconds", c.seconds}, {"peak_mib", c.peak_mib}});
  }
  md << "\n## Scale: the log grows\n\n`sonar_nn map --model mlp` on plant2 logs of growing length (the run repeated).\n\n"
     << "| rings | time (s) | peak memory (MiB) |\n|---|---|---|\n";
  for (size_t n : o.quick ? std::vector<size_t>{1000, 10000} : std::vector<size_t>{1000, 10000, 100000}) {
    const std::string log = o.work + "/log" + std::to_string(n) + ".rawlog";
    writeRunRawlog(log, repeated(run, n), robot);
    std::cout << "bench: log of " << n << " rings" << std::endl;
    const ChildResult c = runChild({exe, "map", "--rawlog", log, "--model", "mlp", "--out", o.work + "/log_map"},
                                   o.work + "/log_map/summary.json");
    md << "| " << n << " | " << fmt(c.seconds, 2) << " | " << fmt(c.peak_mib, 1) << " |\n";
    js["log_scale"].push_back({{"rings", n}, {"seconds", c.seconds}, {"peak_mib", c.peak_mib}});
  }
  finish();
}

}  // namespace

void addBenchCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bench",
      "Benchmark: per-ring insertion time of every model (median, p95, ratio to MRPT stock), the mapping time of a\n"
      "one-hour B21 log (14,400 rings), and time and peak memory as the plant (10, 30, 100 m) and the log (1k, 10k,\n"
      "100k rings) grow.");
  cmd->add_option("--robot", o->robot, "Robot config (default: the shipped params/b21.yaml; a bare name such as p3dx.yaml: the shipped file)");
  cmd->add_option("--repetitions", o->repetitions, "Repetitions of the per-ring measurement")->capture_default_str();
  cmd->add_flag("--quick", o->quick, "Smaller logs and plants (for a fast look)");
  cmd->add_option("--exe", o->exe, "The sonar_nn executable timed as a process (default: this one)");
  cmd->add_option("--work", o->work, "Scratch directory for the generated logs")->capture_default_str();
  cmd->add_option("--out", o->out, "Also write the figures as Markdown to this file");
  cmd->add_option("--json", o->json,
                  "Also write the figures as JSON to this file: insertion_ms and insertion_ratio (model -> median per-ring\n"
                  "time, and its ratio to mrpt), hour_log_s (the one-hour log's streaming replay), hour_log_cli_s, and the\n"
                  "scale rows");
  cmd->add_option("--nn-model", o->nn_models,
                  "Also time this learned model (a network file) on the same rings, as 'mlp:<file stem>'; repeatable");
  cmd->add_option("--models", o->models,
                  "Comma-separated subset of the timed models (default: all of mlp, mrpt, mrpt-tuned, rsl, cone, oracle,\n"
                  "mlp+correction, mlp+particles, mlp+graph); mrpt, the ratios' reference, is always timed");
  cmd->add_flag("--insertion-only", o->insertion_only, "Only the per-ring insertion times (no logs, no processes)");
  cmd->callback([&action, o] { action = [o] { runBench(*o); }; });
}

}  // namespace sonar_nn::cli
