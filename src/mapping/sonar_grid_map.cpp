#include "sonar_nn_mapping/mapping/sonar_grid_map.h"

#include <mrpt/config/CConfigFileBase.h>
#include <mrpt/core/initializer.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/rtti/CObject.h>
#include <mrpt/serialization/CArchive.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <ostream>
#include <sstream>

#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/params_path.h"
#include "sonar_nn_mapping/mapping/kernels.h"
#include "sonar_nn_mapping/mapping/resample.h"
#include "sonar_nn_mapping/mapping/sensor_model_registry.h"
#include "sonar_nn_mapping/world/plant.h"

namespace sonar_nn {

IMPLEMENTS_SERIALIZABLE(SonarGridMap, COccupancyGridMap2D, sonar_nn)

}  // namespace sonar_nn

MAP_DEFINITION_REGISTER("sonar_nn::SonarGridMap,mlpSonarGrid", sonar_nn::SonarGridMap)

namespace sonar_nn {

// ---- inserters -------------------------------------------------------------------------

namespace {

// Where the grid's cells are, so that Eq. 4 can run on another thread without the grid.
struct GridFrame {
  float x_min, y_min, resolution;
  int size_x, size_y;
  explicit GridFrame(const SonarGridMap& g)
      : x_min(g.getXMin()), y_min(g.getYMin()), resolution(g.getResolution()),
        size_x(static_cast<int>(g.getSizeX())), size_y(static_cast<int>(g.getSizeY())) {}
};

// Eq. 4 of a ring's local map at every global cell centre under it, and the log-odds each
// cell receives, by the kernel given: it reads only the grid's frame, so it can run on any
// thread.
void computeRingEvidence(kernels::Eq4 eq4, const SonarRing& ring, const LocalMap& local, const GridFrame& grid,
                         RingEvidence& out) {
  const LocalMapGeometry& g = local.geometry;
  const int n = g.cells;
  // The local map in single precision.
  out.value.resize(local.p_occ.size());
  for (size_t k = 0; k < out.value.size(); ++k) out.value[k] = static_cast<float>(local.p_occ[k]);
  const float* v = out.value.data();
  kernels::Eq4Input in{v, n, g.cell_m, ring.pose.x, ring.pose.y, ring.pose.phi,
                       grid.x_min, grid.y_min, grid.resolution, grid.size_x, grid.size_y};
  int rows = 0, columns = 0;
  kernels::eq4Bounds(in, rows, columns);
  const size_t cells = static_cast<size_t>(rows) * columns;
  if (out.evidence.size() < cells) out.evidence.resize(cells);
  if (out.start.size() < static_cast<size_t>(rows)) {
    out.start.resize(rows);
    out.length.resize(rows);
  }
  if (out.scratch.size() < static_cast<size_t>(columns)) {
    out.scratch.resize(columns);
  }
  kernels::Eq4Output result{out.start.data(), out.length.data(), out.evidence.data(), out.scratch.data()};
  eq4(in, result);
  out.rows = result.rows;
}

}  // namespace

// A ring of slots between the caller and the workers: the caller puts rings in at `tail`,
// workers take them in order at `next_fill` and compute their evidence (local map and Eq. 4;
// slots may finish out of order), the caller applies them strictly in order at `head`. A
// slot between head and tail belongs to the workers until it is marked done.
struct LocalMapInserter::Pipeline {
  static constexpr size_t kDepth = 16;
  struct Slot {
    SonarRing ring;
    LocalMap local;
    RingEvidence evidence;
    bool done = false;
  };
  Pipeline(std::shared_ptr<const InverseSensorModel> model, kernels::Eq4 eq4, const GridFrame& frame, int workers,
           bool reads_grid)
      : eq4(eq4), frame(frame), reads_grid(reads_grid), slots(kDepth) {
    for (auto& s : slots) s.local = LocalMap(model->geometry());
    // Each worker its own model: a model's buffers are not shared between threads.
    for (int w = 0; w < workers; ++w) {
      std::shared_ptr<const InverseSensorModel> own = w == 0 ? nullptr : model->forAnotherThread();
      models.push_back(own ? own : model);
    }
    for (int w = 0; w < workers; ++w) threads.emplace_back([this, w] { run(*models[w]); });
  }
  ~Pipeline() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      stop = true;
    }
    work.notify_all();
    for (auto& t : threads) t.join();
  }
  void run(const InverseSensorModel& model) {
    std::unique_lock<std::mutex> lock(mutex);
    for (;;) {
      work.wait(lock, [&] { return stop || next_fill != tail_count; });
      if (stop) return;
      Slot& slot = slots[next_fill++ % kDepth];
      lock.unlock();
      model.fillLocalMap(slot.ring, slot.local);
      // With occlusion or explaining away the evidence depends on the grid as it is when the
      // ring's turn comes: the caller's thread computes it then.
      if (!reads_grid) computeRingEvidence(eq4, slot.ring, slot.local, frame, slot.evidence);
      lock.lock();
      slot.done = true;
      done.notify_all();
    }
  }
  kernels::Eq4 eq4;
  GridFrame frame;
  bool reads_grid;
  std::vector<std::shared_ptr<const InverseSensorModel>> models;
  std::vector<Slot> slots;
  size_t head_count = 0, tail_count = 0, next_fill = 0;  // rings applied, given, taken by a worker
  bool stop = false;
  std::mutex mutex;
  std::condition_variable work, done;
  std::vector<std::thread> threads;
};

LocalMapInserter::LocalMapInserter(std::shared_ptr<const InverseSensorModel> model, double occlusion_log_odds,
                                   bool footprint_clearing)
    : model_(std::move(model)),
      kernels_(kernels::bestKernels()),
      occlusion_log_odds_(occlusion_log_odds),
      footprint_clearing_(footprint_clearing),
      local_(model_->geometry()) {
  if (!(occlusion_log_odds >= 0.0 && std::isfinite(occlusion_log_odds))) {
    throw InputError("the occlusion threshold must be a finite log-odds >= 0 (0: off), not " + std::to_string(occlusion_log_odds));
  }
}

namespace {

// The grid's exact log-odds seen from a ring's pose: the value at a point of the robot frame.
class GridFromRing {
 public:
  GridFromRing(const SonarRing& ring, const SonarGridMap& grid)
      : layer_(grid.exactLayerValues()),
        size_x_(static_cast<int>(grid.getSizeX())),
        size_y_(static_cast<int>(grid.getSizeY())),
        c_(static_cast<float>(std::cos(ring.pose.phi))),
        s_(static_cast<float>(std::sin(ring.pose.phi))),
        inv_res_(static_cast<float>(1.0 / grid.getResolution())),
        // The robot centre in grid coordinates (cells); each point is rotated into the grid's frame.
        ox_(static_cast<float>((ring.pose.x - grid.getXMin()) / grid.getResolution())),
        oy_(static_cast<float>((ring.pose.y - grid.getYMin()) / grid.getResolution())) {}
  /// False until something has been fused (the exact layer does not cover the grid yet).
  bool ready() const { return layer_.size() == static_cast<size_t>(size_x_) * size_y_; }
  /// The log-odds at robot-frame point (x, y); 0 (unknown) outside the grid.
  float at(float x, float y) const {
    const float fx = ox_ + (c_ * x - s_ * y) * inv_res_, fy = oy_ + (s_ * x + c_ * y) * inv_res_;
    if (!(fx >= 0.0f && fy >= 0.0f && fx < static_cast<float>(size_x_) && fy < static_cast<float>(size_y_))) return 0.0f;
    return layer_[static_cast<size_t>(fy) * size_x_ + static_cast<size_t>(fx)];
  }

 private:
  const std::vector<float>& layer_;
  int size_x_, size_y_;
  float c_, s_, inv_res_, ox_, oy_;
};

}  // namespace

int LocalMapInserter::occlude(const SonarRing& ring, LocalMap& local, const SonarGridMap& grid) {
  if (occlusion_log_odds_ <= 0.0) return 0;
  const GridFromRing view(ring, grid);
  if (!view.ready()) return 0;  // nothing fused yet
  const LocalMapGeometry& g = local.geometry;
  const double res = grid.getResolution();
  if (rays_resolution_ != res || static_cast<int>(ray_start_.size()) != g.count() + 1) {
    // The line of sight starts at the footprint's edge: the robot stands on its footprint, so
    // a confident cell there (drift, a smear) must not hide everything beyond it.
    const double start = g.footprint_cells * g.cell_m / 2.0;
    ray_start_.assign(1, 0);
    ray_x_.clear();
    ray_y_.clear();
    for (int k = 0; k < g.count(); ++k) {
      const int i = k % g.cells, j = k / g.cells;
      const Vec2 q = g.cellCentre(i, j);
      const double rho = q.norm();
      if (!g.isFootprint(i, j)) {
        for (double t = start; t < rho; t += res) {
          ray_x_.push_back(static_cast<float>(q.x() * t / rho));
          ray_y_.push_back(static_cast<float>(q.y() * t / rho));
        }
      }
      ray_start_.push_back(static_cast<int>(ray_x_.size()));
    }
    rays_resolution_ = res;
  }
  // The threshold is > 0, so a point outside the grid (unknown) never occludes.
  const float threshold = static_cast<float>(occlusion_log_odds_);
  int occluded = 0;
  for (int k = 0; k < g.count(); ++k) {
    if (local.p_occ[k] == 0.5) continue;  // says nothing anyway
    for (int r = ray_start_[k]; r < ray_start_[k + 1]; ++r) {
      if (view.at(ray_x_[r], ray_y_[r]) >= threshold) {
        local.p_occ[k] = 0.5;
        ++occluded;
        break;
      }
    }
  }
  return occluded;
}

void LocalMapInserter::setExplainAway(double strength, double arc_half_angle_rad) {
  if (!(strength >= 0.0 && std::isfinite(strength))) {
    throw InputError("the explaining-away strength must be a finite number >= 0 (0: off), not " + std::to_string(strength));
  }
  if (strength > 0.0 && !(arc_half_angle_rad > 0.0 && arc_half_angle_rad < M_PI)) {
    throw InputError("explaining away needs an arc half angle in (0, 180) degrees, not " +
                     std::to_string(arc_half_angle_rad * 180.0 / M_PI));
  }
  if (pipeline_) throw std::logic_error("LocalMapInserter::setExplainAway: after the first ring");
  explain_away_ = strength;
  arc_half_angle_rad_ = arc_half_angle_rad;
  arcs_resolution_ = 0.0;
}

void LocalMapInserter::sampleArcs(const LocalMapGeometry& g, double resolution) {
  arc_start_.assign(1, 0);
  arc_own_.clear();
  arc_x_.clear();
  arc_y_.clear();
  for (int k = 0; k < g.count(); ++k) {
    const int i = k % g.cells, j = k / g.cells;
    int own = 0;
    if (!g.isFootprint(i, j)) {
      const Vec2 q = g.cellCentre(i, j);
      const double rho = q.norm(), bearing = std::atan2(q.y(), q.x());
      const double step = resolution / rho;
      const int steps = static_cast<int>(arc_half_angle_rad_ / step);
      // Points n steps along the arc: those within the cell's own width first (|n| <= own_steps,
      // the centre among them), then the rest on both sides.
      const int own_steps = std::min(steps, static_cast<int>(0.5 * g.cell_m / resolution + 1e-9));
      auto add = [&](int n) {
        arc_x_.push_back(static_cast<float>(rho * std::cos(bearing + n * step)));
        arc_y_.push_back(static_cast<float>(rho * std::sin(bearing + n * step)));
      };
      for (int n = -own_steps; n <= own_steps; ++n) add(n);
      for (int n = own_steps + 1; n <= steps; ++n) {
        add(n);
        add(-n);
      }
      own = 2 * own_steps + 1;
    }
    arc_own_.push_back(own);
    arc_start_.push_back(static_cast<int>(arc_x_.size()));
  }
  arcs_resolution_ = resolution;
}

int LocalMapInserter::explainAway(const SonarRing& ring, LocalMap& local, const SonarGridMap& grid) {
  if (explain_away_ <= 0.0) return 0;
  const GridFromRing view(ring, grid);
  if (!view.ready()) return 0;  // nothing fused yet
  const LocalMapGeometry& g = local.geometry;
  const double res = grid.getResolution();
  if (arcs_resolution_ != res || static_cast<int>(arc_start_.size()) != g.count() + 1) sampleArcs(g, res);
  auto at = [&](int r) { return view.at(arc_x_[r], arc_y_[r]); };
  int scaled = 0;
  for (int k = 0; k < g.count(); ++k) {
    const double p = local.p_occ[k];
    if (!(p > 0.5) || arc_own_[k] == 0) continue;  // free, unknown or the footprint: kept
    const int begin = arc_start_[k], own_end = begin + arc_own_[k], end = arc_start_[k + 1];
    float own = 0.0f;  // unknown (0) is the floor of both
    for (int r = begin; r < own_end; ++r) own = std::max(own, at(r));
    float arc = own;
    for (int r = own_end; r < end; ++r) arc = std::max(arc, at(r));
    const double excess = arc - own - kExplainAwayMargin;
    if (excess <= 0.0) continue;
    const double logit = std::log(p / (1.0 - p)) * std::exp(-explain_away_ * excess);
    local.p_occ[k] = 1.0 / (1.0 + std::exp(-logit));
    ++scaled;
  }
  return scaled;
}

void LocalMapInserter::conditionOnMap(const SonarRing& ring, LocalMap& local, const SonarGridMap& grid) {
  occlude(ring, local, grid);
  explainAway(ring, local, grid);
}

LocalMapInserter::~LocalMapInserter() = default;

void LocalMapInserter::setPipelined(bool on) {
  if (!on && pipeline_) {
    if (pipeline_->head_count != pipeline_->tail_count) throw std::logic_error("LocalMapInserter: finish() before turning the pipeline off");
    pipeline_.reset();
  }
  pipelined_ = on;
}

void LocalMapInserter::applyOldest(SonarGridMap& grid, bool wait) {
  Pipeline& p = *pipeline_;
  Pipeline::Slot& slot = p.slots[p.head_count % Pipeline::kDepth];
  {
    std::unique_lock<std::mutex> lock(p.mutex);
    if (wait) p.done.wait(lock, [&] { return slot.done; });
  }
  if (p.reads_grid) {
    conditionOnMap(slot.ring, slot.local, grid);
    computeRingEvidence(kernels_.eq4, slot.ring, slot.local, GridFrame(grid), slot.evidence);
  }
  applyEvidence(slot.ring, slot.evidence, grid);
  std::swap(local_, slot.local);  // keep the last applied local map; the slot reuses the old one
  std::lock_guard<std::mutex> lock(p.mutex);
  slot.done = false;
  ++p.head_count;
}

void LocalMapInserter::finish(SonarGridMap& grid) {
  if (!pipeline_) return;
  while (pipeline_->head_count != pipeline_->tail_count) applyOldest(grid, true);
}

void LocalMapInserter::insert(const SonarRing& ring, SonarGridMap& grid) {
  if (!pipelined_) {
    model_->fillLocalMap(ring, local_);
    conditionOnMap(ring, local_, grid);
    computeRingEvidence(kernels_.eq4, ring, local_, GridFrame(grid), evidence_);
    applyEvidence(ring, evidence_, grid);
    return;
  }
  if (!pipeline_) {
    const int workers = static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 4u));
    pipeline_ = std::make_unique<Pipeline>(model_, kernels_.eq4, GridFrame(grid), workers, readsGrid());
  }
  Pipeline& p = *pipeline_;
  // Apply what the workers have finished, in order; when every slot is taken, wait for the oldest.
  for (;;) {
    bool ready = false;
    {
      std::lock_guard<std::mutex> lock(p.mutex);
      ready = p.head_count != p.tail_count && p.slots[p.head_count % Pipeline::kDepth].done;
    }
    const bool full = p.tail_count - p.head_count == Pipeline::kDepth;
    if (!ready && !full) break;
    applyOldest(grid, !ready);
  }
  {
    std::lock_guard<std::mutex> lock(p.mutex);
    p.slots[p.tail_count % Pipeline::kDepth].ring = ring;
    ++p.tail_count;
  }
  p.work.notify_one();
}

void LocalMapInserter::insertLocalMap(const SonarRing& ring, const LocalMap& local, SonarGridMap& grid) {
  if (pipelined_) throw std::logic_error("LocalMapInserter::insertLocalMap: not while pipelined");
  local_ = local;
  conditionOnMap(ring, local_, grid);
  computeRingEvidence(kernels_.eq4, ring, local_, GridFrame(grid), evidence_);
  applyEvidence(ring, evidence_, grid);
}

void LocalMapInserter::applyEvidence(const SonarRing& ring, const RingEvidence& e, SonarGridMap& grid) const {
  grid.applyEvidenceRows(kernels_.apply, e.start.data(), e.length.data(), e.rows, e.evidence.data());
  if (footprint_clearing_) grid.clearFootprint(ring.pose);
}

void MrptStockInserter::insert(const SonarRing& ring, SonarGridMap& grid) {
  // MRPT's sonar insertion writes its cones without checking the grid's bounds: grow the
  // grid first so that every cone fits (MRPT keeps the contents when resizing).
  const double reach = robot_.range.max_m + 0.5;
  if (ring.pose.x - reach < grid.getXMin() || ring.pose.x + reach > grid.getXMax() ||
      ring.pose.y - reach < grid.getYMin() || ring.pose.y + reach > grid.getYMax()) {
    grid.resizeGrid(std::min<float>(grid.getXMin(), ring.pose.x - reach), std::max<float>(grid.getXMax(), ring.pose.x + reach),
                    std::min<float>(grid.getYMin(), ring.pose.y - reach), std::max<float>(grid.getYMax(), ring.pose.y + reach),
                    0.5f, false);
  }
  const mrpt::poses::CPose3D pose(ring.pose.x, ring.pose.y, 0.0, ring.pose.phi, 0.0, 0.0);
  for (size_t i = 0; i < robot_.sonars.size(); ++i) {
    const SonarMount& m = robot_.sonars[i];
    mrpt::obs::CObservationRange obs;
    obs.minSensorDistance = static_cast<float>(robot_.range.min_m);
    obs.maxSensorDistance = static_cast<float>(robot_.range.max_m);
    obs.sensorConeApperture = static_cast<float>(2.0 * robot_.beam.main_lobe_half_angle_rad);
    mrpt::obs::CObservationRange::TMeasurement meas;
    meas.sensorID = static_cast<uint16_t>(m.id);
    meas.sensorPose = mrpt::math::TPose3D(m.x_m, m.y_m, 0.0, m.yaw_rad, 0.0, 0.0);
    meas.sensedDistance = static_cast<float>(ring.range_m[i]);
    obs.sensedData.push_back(meas);
    if (options_) grid.insertionOptions = *options_;
    grid.insertStock(obs, pose);
  }
}

// ---- the map ---------------------------------------------------------------------------

SonarGridMap::SonarGridMap(float min_x, float max_x, float min_y, float max_y, float resolution)
    : COccupancyGridMap2D(min_x, max_x, min_y, max_y, resolution) {}

SonarGridMap::SonarGridMap(const SonarGridMap& other)
    : COccupancyGridMap2D(other),
      sonarOptions(other.sonarOptions),
      robot_(other.robot_),
      configured_from_options_(other.configured_from_options_),
      inserter_(other.inserter_ ? other.inserter_->clone() : nullptr),
      corrector_(other.corrector_ ? other.corrector_->clone() : nullptr),
      assembler_(other.assembler_),
      log_odds_(other.log_odds_),
      touched_(other.touched_),
      is_touched_(other.is_touched_),
      cleared_(other.cleared_),
      last_cleared_(other.last_cleared_),
      stats_(other.stats_) {}

SonarGridMap& SonarGridMap::operator=(const SonarGridMap& other) {
  if (this == &other) return *this;
  COccupancyGridMap2D::operator=(other);
  sonarOptions = other.sonarOptions;
  robot_ = other.robot_;
  configured_from_options_ = other.configured_from_options_;
  inserter_ = other.inserter_ ? other.inserter_->clone() : nullptr;
  corrector_ = other.corrector_ ? other.corrector_->clone() : nullptr;
  assembler_ = other.assembler_;
  log_odds_ = other.log_odds_;
  touched_ = other.touched_;
  is_touched_ = other.is_touched_;
  cleared_ = other.cleared_;
  last_cleared_ = other.last_cleared_;
  stats_ = other.stats_;
  return *this;
}

void SonarGridMap::requireConfigured() const {
  if (!inserter_ || !assembler_) {
    throw std::logic_error(
        "SonarGridMap: no robot and sensor model configured: call configure() or configureFromOptions() first "
        "(a map made from an MRPT .ini map definition is configured when it is created)");
  }
}

void SonarGridMap::TSonarOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& source,
                                                     const std::string& section) {
  sensor_model = source.read_string(section, "sensor_model", sensor_model);
  nn_model_file = source.read_string(section, "model_file", nn_model_file);
  robot_config_file = source.read_string(section, "robot_config", robot_config_file);
  local_map_cells = source.read_int(section, "local_map_cells", local_map_cells);
  local_map_cell_m = source.read_double(section, "local_map_cell_size", local_map_cell_m);
  max_log_odds = source.read_double(section, "max_log_odds", max_log_odds);
  ring.max_ring_translation_m = source.read_double(section, "max_ring_translation", ring.max_ring_translation_m);
  ring.max_ring_rotation_rad =
      source.read_double(section, "max_ring_rotation_deg", ring.max_ring_rotation_rad * 180 / M_PI) * M_PI / 180;
  ring.max_ring_age_s = source.read_double(section, "max_ring_age", ring.max_ring_age_s);
  occlusion_log_odds = source.read_double(section, "occlusion_log_odds", occlusion_log_odds);
  footprint_clearing = source.read_int(section, "footprint_clearing", footprint_clearing);
  explain_away = source.read_double(section, "explain_away", explain_away);
}

void SonarGridMap::TSonarOptions::saveToConfigFile(mrpt::config::CConfigFileBase& target,
                                                   const std::string& section) const {
  target.write(section, "sensor_model", sensor_model);
  target.write(section, "model_file", nn_model_file);
  target.write(section, "robot_config", robot_config_file);
  target.write(section, "local_map_cells", local_map_cells);
  target.write(section, "local_map_cell_size", local_map_cell_m);
  target.write(section, "max_log_odds", max_log_odds);
  target.write(section, "max_ring_translation", ring.max_ring_translation_m);
  target.write(section, "max_ring_rotation_deg", ring.max_ring_rotation_rad * 180 / M_PI);
  target.write(section, "max_ring_age", ring.max_ring_age_s);
  target.write(section, "occlusion_log_odds", occlusion_log_odds);
  target.write(section, "footprint_clearing", footprint_clearing);
  target.write(section, "explain_away", explain_away);
}

void SonarGridMap::configure(const RobotConfig& robot, std::shared_ptr<RingInserter> inserter) {
  configured_from_options_ = false;
  robot_ = robot;
  inserter_ = std::move(inserter);
  assembler_.emplace(robot_, sonarOptions.ring);
}

void SonarGridMap::configureFromOptions() {
  const RobotConfig robot =
      loadRobotConfig(givenOrShipped(sonarOptions.robot_config_file, kShippedRobotFile));
  LocalMapGeometry g;
  g.cells = sonarOptions.local_map_cells;
  g.cell_m = sonarOptions.local_map_cell_m;
  if (g.cells < 4 || g.cells > 400 || !(g.cell_m > 0)) throw InputError("local map: cells must be in [4, 400] and the cell size > 0");
  ModelSettings settings;
  settings.occlusion_log_odds = sonarOptions.occlusion_log_odds;
  settings.footprint_clearing = sonarOptions.footprint_clearing;
  settings.explain_away = sonarOptions.explain_away;
  configure(robot, makeInserter(sonarOptions.sensor_model, robot, sonarOptions.nn_model_file, g, nullptr, settings));
  configured_from_options_ = true;
}

void SonarGridMap::ensureLayer() {
  const size_t n = static_cast<size_t>(getSizeX()) * getSizeY();
  if (!log_odds_.empty() && log_odds_.size() != n) {
    throw std::logic_error("SonarGridMap: the grid was resized after learned-model insertions began");
  }
  if (log_odds_.size() != n) {
    log_odds_.assign(n, 0.0f);
    is_touched_.assign(n, 0);
    touched_.clear();
  }
}

void SonarGridMap::fuseOccupancy(int ix, int iy, double p_occ) {
  if (log_odds_.size() != static_cast<size_t>(getSizeX()) * getSizeY()) ensureLayer();
  const size_t k = static_cast<size_t>(iy) * getSizeX() + ix;
  const double l = std::clamp(bayesUpdate(log_odds_[k], p_occ), -sonarOptions.max_log_odds, sonarOptions.max_log_odds);
  log_odds_[k] = static_cast<float>(l);
  if (!is_touched_[k]) {
    is_touched_[k] = 1;
    touched_.push_back(static_cast<int>(k));
  }
}

namespace {

// MRPT's cell value for an occupancy log-odds: what setCell(1 - P(occ)) stores (8-bit
// log-odds of P(free), through MRPT's own table), tabulated at 1/256 steps so that
// writing a cell costs no exp(). At a step's edge it may differ from the exact value by
// one of MRPT's 8-bit steps (1/16 in log-odds).
class CellValueTable {
 public:
  static constexpr float kRange = 20.0f;  // beyond it P(free) rounds to 0 or 1 in float
  static constexpr int kPerUnit = 256;
  CellValueTable() : table_(static_cast<size_t>(2 * kRange * kPerUnit) + 1) {
    for (size_t i = 0; i < table_.size(); ++i) {
      const double l = static_cast<double>(i) / kPerUnit - kRange;
      table_[i] = mrpt::maps::COccupancyGridMap2D::p2l(static_cast<float>(1.0 - fromLogOdds(l)));
    }
  }
  /// The values as ints (the kernels gather them).
  const int* values() const { return table_.data(); }
  mrpt::maps::COccupancyGridMap2D::cellType operator()(float l) const {
    const float x = (std::clamp(l, -kRange, kRange) + kRange) * kPerUnit + 0.5f;
    return static_cast<mrpt::maps::COccupancyGridMap2D::cellType>(table_[static_cast<size_t>(x)]);
  }

 private:
  std::vector<int> table_;
};

const CellValueTable& cellValueTable() {
  static const CellValueTable table;  // built on first use, after MRPT's own table
  return table;
}

}  // namespace

void SonarGridMap::flushToCells() {
  const CellValueTable& value = cellValueTable();
  for (int k : touched_) {
    m_map[k] = value(log_odds_[k]);
    is_touched_[k] = 0;
  }
  touched_.clear();
}

void SonarGridMap::applyEvidenceRows(kernels::Apply apply, const int* start, const int* length, int rows, const float* evidence) {
  static_assert(sizeof(cellType) == 1, "the Bayes kernel writes MRPT's 8-bit cells");
  if (log_odds_.size() != static_cast<size_t>(getSizeX()) * getSizeY()) ensureLayer();
  const CellValueTable& table = cellValueTable();
  const kernels::Bayes bayes{log_odds_.data(), reinterpret_cast<signed char*>(m_map.data()), table.values(),
                             CellValueTable::kRange, static_cast<float>(CellValueTable::kPerUnit),
                             static_cast<float>(sonarOptions.max_log_odds)};
  apply(bayes, start, length, rows, evidence);
  if (cleared_.empty()) return;
  // Cleared cells stay free: the ring's evidence there is undone.
  const float free_l = static_cast<float>(-sonarOptions.max_log_odds);
  const cellType free_cell = table(free_l);
  for (int r = 0; r < rows; ++r) {
    int k = start[r];
    const int end = start[r] + length[r];
    while (k < end) {
      // Eight cells at a time where none of them is cleared (most of a row).
      if (k + 8 <= end) {
        std::uint64_t any = 0;
        std::memcpy(&any, &cleared_[static_cast<size_t>(k)], sizeof(any));
        if (any == 0) {
          k += 8;
          continue;
        }
      }
      if (cleared_[static_cast<size_t>(k)]) {
        log_odds_[static_cast<size_t>(k)] = free_l;
        m_map[static_cast<size_t>(k)] = free_cell;
      }
      ++k;
    }
  }
}

void SonarGridMap::clearFootprint(const Pose2& pose) {
  const size_t n = static_cast<size_t>(getSizeX()) * getSizeY();
  if (log_odds_.size() != n) ensureLayer();
  if (cleared_.size() != n) cleared_.assign(n, 0);
  const double radius = robot_.clearingRadius(), res = getResolution();
  Pose2 from = pose;
  if (last_cleared_ && std::hypot(pose.x - last_cleared_->x, pose.y - last_cleared_->y) <= kMaxClearedStep_m) from = *last_cleared_;
  last_cleared_ = pose;
  const Vec2 a(from.x, from.y), b(pose.x, pose.y);
  const int ix0 = std::max(0, x2idx(std::min(a.x(), b.x()) - radius)), ix1 = std::min(static_cast<int>(getSizeX()) - 1, x2idx(std::max(a.x(), b.x()) + radius));
  const int iy0 = std::max(0, y2idx(std::min(a.y(), b.y()) - radius)), iy1 = std::min(static_cast<int>(getSizeY()) - 1, y2idx(std::max(a.y(), b.y()) + radius));
  const float free_l = static_cast<float>(-sonarOptions.max_log_odds);
  const cellType free_cell = cellValueTable()(free_l);
  for (int iy = iy0; iy <= iy1; ++iy) {
    for (int ix = ix0; ix <= ix1; ++ix) {
      if (distanceToSegment(Vec2(getXMin() + (ix + 0.5) * res, getYMin() + (iy + 0.5) * res), a, b) > radius) continue;
      const size_t k = static_cast<size_t>(iy) * getSizeX() + ix;
      cleared_[k] = 1;
      log_odds_[k] = free_l;
      m_map[k] = free_cell;
    }
  }
}

bool SonarGridMap::isCleared(int ix, int iy) const {
  const size_t k = static_cast<size_t>(iy) * getSizeX() + ix;
  return k < cleared_.size() && cleared_[k];
}

double SonarGridMap::occupancyLogOdds(int ix, int iy) const {
  const size_t k = static_cast<size_t>(iy) * getSizeX() + ix;
  return k < log_odds_.size() ? log_odds_[k] : 0.0;
}

void SonarGridMap::insertStock(const mrpt::obs::CObservationRange& obs, const mrpt::poses::CPose3D& robot_pose) {
  COccupancyGridMap2D::internal_insertObservation(obs, robot_pose);
}

void SonarGridMap::setPipelined(bool on) {
  requireConfigured();
  inserter_->setPipelined(on);
}

void SonarGridMap::finishInsertions() {
  if (inserter_) inserter_->finish(*this);
  if (filter_ && filter_->rings() > 0) {
    const SonarGridMap& best = filter_->map(filter_->best());
    COccupancyGridMap2D::operator=(best);
    log_odds_ = best.log_odds_;
    cleared_ = best.cleared_;
    last_cleared_ = best.last_cleared_;
    touched_.clear();
    is_touched_.assign(log_odds_.size(), 0);
  }
}

void SonarGridMap::setParticleFilter(std::unique_ptr<ParticleFilter> filter) {
  if (filter && corrector_) throw std::logic_error("SonarGridMap: a pose corrector and a particle filter at once");
  filter_ = std::move(filter);
}

void SonarGridMap::insertRing(const SonarRing& ring) {
  requireConfigured();
  if (collect_only_) {
    if (filter_ || corrector_) throw std::logic_error("SonarGridMap: collecting rings only, with a pose corrector or particle filter set");
    ++stats_.rings;
    if (ring_observer_) ring_observer_(ring);
    return;
  }
  if (filter_) {
    filter_->insertRing(ring);
    ++stats_.rings;
    if (ring_observer_) ring_observer_(ring);  // at odometry's pose: the filter's are known at the end
    return;
  }
  if (corrector_) {
    inserter_->finish(*this);  // the match needs every ring before this one in the grid
    SonarRing corrected = ring;
    corrected.pose = corrector_->correct(ring, *this).corrected;
    inserter_->insert(corrected, *this);
    ++stats_.rings;
    if (ring_observer_) ring_observer_(corrected);
    return;
  }
  inserter_->insert(ring, *this);
  ++stats_.rings;
  if (ring_observer_) ring_observer_(ring);
}

void SonarGridMap::offerReading(int sonar_index, double raw_range_m, const std::optional<Pose2>& robot_pose, double time_s) {
  requireConfigured();
  if (sonar_index < 0 || sonar_index >= static_cast<int>(robot_.sonars.size())) {
    ++stats_.skipped[SkipReason::kUnknownSensor];
    return;
  }
  const InterpretedReading r = interpretReading(raw_range_m, robot_.range.min_m, robot_.range.max_m);
  if (r.kind == ReadingKind::kInvalid) {
    ++stats_.skipped[std::isnan(raw_range_m) ? SkipReason::kNaNRange : SkipReason::kNegativeRange];
    return;
  }
  if (!robot_pose) {
    ++stats_.skipped[SkipReason::kNoPose];
    return;
  }
  if (!usablePose(robot_pose->x, robot_pose->y, robot_pose->phi)) {
    ++stats_.skipped[SkipReason::kBadPose];
    return;
  }
  if (r.kind == ReadingKind::kNoEcho) ++stats_.no_echo;
  if (r.kind == ReadingKind::kTooClose) ++stats_.too_close;
  addReading(sonar_index, r.range_m, *robot_pose, time_s);
}

std::string describeStats(const InsertionStats& s) {
  std::ostringstream out;
  out << s.readings_used << " readings used (" << s.no_echo << " no echo, " << s.too_close << " too close), " << s.rings
      << " rings (" << s.rings_dropped_for_motion << " dropped for motion); skipped:";
  for (std::size_t k = 0; k < static_cast<std::size_t>(SkipReason::kCount); ++k) {
    out << (k ? ", " : " ") << skipReasonName(static_cast<SkipReason>(k)) << " " << s.skipped.counts[k];
  }
  return out.str();
}

void SonarGridMap::addReading(int sonar_index, double range_m, const Pose2& robot_pose, double time_s) {
  requireConfigured();
  ++stats_.readings_used;
  if (auto ring = assembler_->add(sonar_index, range_m, robot_pose, time_s)) insertRing(*ring);
  stats_.rings_dropped_for_motion = assembler_->ringsDropped();
}

bool SonarGridMap::internal_insertObservation(const mrpt::obs::CObservation& obs,
                                              const std::optional<const mrpt::poses::CPose3D>& robot_pose) {
  const auto* range = dynamic_cast<const mrpt::obs::CObservationRange*>(&obs);
  if (!range) {
    if (dynamic_cast<const mrpt::obs::CObservationOdometry*>(&obs)) return false;
    return COccupancyGridMap2D::internal_insertObservation(obs, robot_pose);
  }
  requireConfigured();
  std::optional<Pose2> pose;
  if (robot_pose) pose = Pose2{robot_pose->x(), robot_pose->y(), robot_pose->yaw()};
  const double t = mrpt::Clock::toDouble(range->timestamp);
  for (const auto& m : range->sensedData) offerReading(assembler_->indexOfSensorId(m.sensorID), m.sensedDistance, pose, t);
  return static_cast<bool>(pose);
}

void SonarGridMap::internal_clear() {
  // MRPT's own clear() resets a grid to 20 m x 20 m; keep the configured limits instead.
  setSize(getXMin(), getXMax(), getYMin(), getYMax(), getResolution(), 0.5f);
  log_odds_.clear();
  touched_.clear();
  is_touched_.clear();
  cleared_.clear();
  last_cleared_.reset();
  stats_ = InsertionStats{};
}

// Version 1 adds the ring policy, the statistics and the readings waiting for their ring,
// so that a copy made through serialization (CMultiMetricMap's copy, a particle filter's
// resampling) goes on mapping exactly as the original would. Version 2 adds the occlusion
// threshold; version 3 footprint clearing (the option, the cleared cells, the last pose);
// version 4 the explaining-away strength.
uint8_t SonarGridMap::serializeGetVersion() const { return 4; }

void SonarGridMap::serializeTo(mrpt::serialization::CArchive& out) const {
  COccupancyGridMap2D::serializeTo(out);
  out << sonarOptions.sensor_model << sonarOptions.nn_model_file << sonarOptions.robot_config_file
      << static_cast<int32_t>(sonarOptions.local_map_cells) << sonarOptions.local_map_cell_m << sonarOptions.max_log_odds;
  out << static_cast<uint64_t>(log_odds_.size());
  for (float l : log_odds_) out << l;
  // Version 1.
  out << sonarOptions.ring.max_ring_translation_m << sonarOptions.ring.max_ring_rotation_rad << sonarOptions.ring.max_ring_age_s;
  out << static_cast<uint64_t>(stats_.readings_used) << static_cast<uint64_t>(stats_.rings)
      << static_cast<uint64_t>(stats_.rings_dropped_for_motion) << static_cast<uint64_t>(stats_.no_echo)
      << static_cast<uint64_t>(stats_.too_close) << static_cast<uint32_t>(stats_.skipped.counts.size());
  for (std::size_t n : stats_.skipped.counts) out << static_cast<uint64_t>(n);
  // Only a map configured from its options can be configured again on reading.
  const bool has_state = assembler_ && configured_from_options_;
  out << has_state;
  if (has_state) {
    const RingAssembler::State s = assembler_->state();
    out << static_cast<uint32_t>(s.pending.size()) << static_cast<uint64_t>(s.dropped) << static_cast<uint64_t>(s.replaced);
    for (const auto& p : s.pending) out << p.valid << p.range_m << p.pose.x << p.pose.y << p.pose.phi << p.time_s;
  }
  out << sonarOptions.occlusion_log_odds;  // version 2
  // Version 3: the cleared cells as the indices of the set ones (few against the grid).
  out << static_cast<int32_t>(sonarOptions.footprint_clearing);
  std::vector<uint32_t> cleared;
  for (size_t k = 0; k < cleared_.size(); ++k) {
    if (cleared_[k]) cleared.push_back(static_cast<uint32_t>(k));
  }
  out << static_cast<uint64_t>(cleared_.size()) << static_cast<uint64_t>(cleared.size());
  for (uint32_t k : cleared) out << k;
  out << last_cleared_.has_value();
  if (last_cleared_) out << last_cleared_->x << last_cleared_->y << last_cleared_->phi;
  out << sonarOptions.explain_away;  // version 4
}

void SonarGridMap::serializeFrom(mrpt::serialization::CArchive& in, uint8_t version) {
  if (version > 4) MRPT_THROW_UNKNOWN_SERIALIZATION_VERSION(version);
  COccupancyGridMap2D::serializeFrom(in, COccupancyGridMap2D::serializeGetVersion());
  int32_t cells = 0;
  in >> sonarOptions.sensor_model >> sonarOptions.nn_model_file >> sonarOptions.robot_config_file >> cells >>
      sonarOptions.local_map_cell_m >> sonarOptions.max_log_odds;
  sonarOptions.local_map_cells = cells;
  uint64_t n = 0;
  in >> n;
  log_odds_.resize(n);
  for (auto& l : log_odds_) in >> l;
  is_touched_.assign(n, 0);
  touched_.clear();
  inserter_.reset();
  assembler_.reset();
  stats_ = InsertionStats{};
  std::optional<RingAssembler::State> state;
  if (version >= 1) {
    in >> sonarOptions.ring.max_ring_translation_m >> sonarOptions.ring.max_ring_rotation_rad >> sonarOptions.ring.max_ring_age_s;
    uint64_t used, rings, dropped, no_echo, too_close;
    uint32_t reasons;
    in >> used >> rings >> dropped >> no_echo >> too_close >> reasons;
    stats_.readings_used = used;
    stats_.rings = rings;
    stats_.rings_dropped_for_motion = dropped;
    stats_.no_echo = no_echo;
    stats_.too_close = too_close;
    for (uint32_t k = 0; k < reasons; ++k) {
      uint64_t count;
      in >> count;
      if (k < stats_.skipped.counts.size()) stats_.skipped.counts[k] = count;
    }
    bool has_state = false;
    in >> has_state;
    if (has_state) {
      uint32_t sonars;
      uint64_t ring_dropped, replaced;
      in >> sonars >> ring_dropped >> replaced;
      RingAssembler::State s;
      s.dropped = ring_dropped;
      s.replaced = replaced;
      s.pending.resize(sonars);
      for (auto& p : s.pending) in >> p.valid >> p.range_m >> p.pose.x >> p.pose.y >> p.pose.phi >> p.time_s;
      state = std::move(s);
    }
  }
  // A map written before version 2 was made without occlusion.
  sonarOptions.occlusion_log_odds = 0.0;
  if (version >= 2) in >> sonarOptions.occlusion_log_odds;
  // A map written before version 3 was made without footprint clearing.
  sonarOptions.footprint_clearing = 0;
  cleared_.clear();
  last_cleared_.reset();
  if (version >= 3) {
    int32_t clearing = 0;
    in >> clearing;
    sonarOptions.footprint_clearing = clearing;
    uint64_t size = 0, count = 0;
    in >> size >> count;
    if (size != 0 && size != log_odds_.size()) throw std::runtime_error("SonarGridMap: the cleared cells do not match the grid");
    if (count > size) throw std::runtime_error("SonarGridMap: more cleared cells than the grid has");
    cleared_.assign(size, 0);
    for (uint64_t i = 0; i < count; ++i) {
      uint32_t k = 0;
      in >> k;
      if (k >= size) throw std::runtime_error("SonarGridMap: a cleared cell outside the grid");
      cleared_[k] = 1;
    }
    bool has_pose = false;
    in >> has_pose;
    if (has_pose) {
      Pose2 p;
      in >> p.x >> p.y >> p.phi;
      last_cleared_ = p;
    }
  }
  // A map written before version 4 was made without explaining away.
  sonarOptions.explain_away = 0.0;
  if (version >= 4) in >> sonarOptions.explain_away;
  // Configure again from the options, as a map made from its definition is, when their files
  // are here (a map read elsewhere for viewing need not have them: it then stays unconfigured
  // and refuses insertions with a clear error).
  if (state) {
    try {
      configureFromOptions();
      assembler_->restore(*state);
    } catch (const std::exception&) {
      inserter_.reset();
      assembler_.reset();
    }
  }
}

// ---- the map definition (.ini route) -----------------------------------------------------

SonarGridMap::TMapDefinition::TMapDefinition() = default;

void SonarGridMap::TMapDefinition::loadFromConfigFile_map_specific(const mrpt::config::CConfigFileBase& source,
                                                                   const std::string& prefix) {
  const std::string creation = prefix + "_creationOpts";
  min_x = source.read_float(creation, "min_x", min_x);
  max_x = source.read_float(creation, "max_x", max_x);
  min_y = source.read_float(creation, "min_y", min_y);
  max_y = source.read_float(creation, "max_y", max_y);
  resolution = source.read_float(creation, "resolution", resolution);
  sonarOpts.nn_model_file = source.read_string(creation, "model_file", sonarOpts.nn_model_file);
  sonarOpts.robot_config_file = source.read_string(creation, "robot_config", sonarOpts.robot_config_file);
  sonarOpts.local_map_cells = source.read_int(creation, "local_map_cells", sonarOpts.local_map_cells);
  sonarOpts.local_map_cell_m = source.read_double(creation, "local_map_cell_size", sonarOpts.local_map_cell_m);
  insertionOpts.loadFromConfigFile(source, prefix + "_insertOpts");
  sonarOpts.loadFromConfigFile(source, prefix + "_insertOpts");
}

void SonarGridMap::TMapDefinition::dumpToTextStream_map_specific(std::ostream& out) const {
  out << "  min_x=" << min_x << " max_x=" << max_x << " min_y=" << min_y << " max_y=" << max_y
      << " resolution=" << resolution << "\n  sensor_model=" << sonarOpts.sensor_model
      << " model_file=" << sonarOpts.nn_model_file << " local_map_cells=" << sonarOpts.local_map_cells << "\n";
}

mrpt::maps::CMetricMap* SonarGridMap::internal_CreateFromMapDefinition(const mrpt::maps::TMetricMapInitializer& def_base) {
  const auto& def = dynamic_cast<const SonarGridMap::TMapDefinition&>(def_base);
  auto* map = new SonarGridMap(def.min_x, def.max_x, def.min_y, def.max_y, def.resolution);
  map->insertionOptions = def.insertionOpts;
  map->sonarOptions = def.sonarOpts;
  try {
    map->configureFromOptions();  // eagerly: no file is loaded on a first insertion
  } catch (...) {
    delete map;
    throw;
  }
  return map;
}

void registerSonarGridMap() { mrpt::rtti::registerClass(CLASS_ID(SonarGridMap)); }

}  // namespace sonar_nn

MRPT_INITIALIZER(sonar_nn_register_sonar_grid_map) { sonar_nn::registerSonarGridMap(); }
