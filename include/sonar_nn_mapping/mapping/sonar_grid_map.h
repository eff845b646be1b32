// The MRPT occupancy-grid map plugin: a COccupancyGridMap2D whose CObservationRange
// insertion assembles rings and fuses a sensor model's local map into the grid.
#pragma once

#include <mrpt/config/CLoadableOptions.h>
#include <mrpt/maps/COccupancyGridMap2D.h>
#include <mrpt/obs/CObservationRange.h>

#include <functional>
#include <memory>
#include <string>

#include "sonar_nn_mapping/mapping/inverse_model.h"
#include "sonar_nn_mapping/mapping/kernels.h"
#include "sonar_nn_mapping/mapping/particle_filter.h"
#include "sonar_nn_mapping/mapping/pose_correction.h"
#include "sonar_nn_mapping/mapping/ring_assembler.h"
#include "sonar_nn_mapping/sensor/reading.h"

namespace sonar_nn {

class SonarGridMap;

/// Turns a complete ring into grid updates. Implementations: the local-map models (MLP,
/// cone, oracle: Eq. 4 then Bayes) and MRPT's own sonar insertion.
class RingInserter {
 public:
  virtual ~RingInserter() = default;
  virtual std::string name() const = 0;
  virtual void insert(const SonarRing& ring, SonarGridMap& grid) = 0;
  /// An independent inserter with the same model and settings (for copying a map).
  virtual std::shared_ptr<RingInserter> clone() const = 0;
  /// Offline replay: an inserter may then work on a ring after insert() returns; finish()
  /// completes everything given so far. Off by default (every ring is in the grid when
  /// insert() returns).
  virtual void setPipelined(bool) {}
  virtual void finish(SonarGridMap&) {}
};

/// What one ring's local map gives the grid, by rows of global cells: row r covers length[r]
/// cells from row-major index start[r], their log-odds by Eq. 4 one after another in
/// `evidence`, each row from a multiple of kernels::kAlignFloats (0: the cell stays as it is).
struct RingEvidence {
  int rows = 0;
  std::vector<int> start, length;
  kernels::AlignedFloats evidence;
  kernels::AlignedFloats value, scratch;  ///< scratch: the local map in single precision, a row
};

/// Fuses an inverse model's local map into the grid: Eq. 4 per global cell under the local
/// map, then Bayes' rule on an exact (floating-point) log-odds layer that is written to
/// MRPT's 8-bit cells after every ring.
class LocalMapInserter : public RingInserter {
 public:
  /// `occlusion_log_odds` > 0 turns occlusion on (see occlude()); 0 leaves it off.
  /// `footprint_clearing`: after each ring the grid's cells under the robot's path are set
  /// free for good (SonarGridMap::clearFootprint()).
  explicit LocalMapInserter(std::shared_ptr<const InverseSensorModel> model, double occlusion_log_odds = 0.0,
                            bool footprint_clearing = false);
  ~LocalMapInserter() override;
  std::string name() const override { return model_->name(); }
  void insert(const SonarRing& ring, SonarGridMap& grid) override;
  /// Shares the (immutable) model; the local map is its own (not pipelined).
  std::shared_ptr<RingInserter> clone() const override {
    auto copy = std::make_shared<LocalMapInserter>(model_, occlusion_log_odds_, footprint_clearing_);
    copy->setExplainAway(explain_away_, arc_half_angle_rad_);
    return copy;
  }
  /// Explaining away (see explainAway()): `strength` > 0 turns it on (0: off), `arc_half_angle_rad`
  /// is the half width of a reading's arc (the sonar's main lobe). Set before the first ring.
  void setExplainAway(double strength, double arc_half_angle_rad);
  /// The explaining-away strength (0: off).
  double explainAwayStrength() const { return explain_away_; }
  bool footprintClearing() const { return footprint_clearing_; }
  /// The occlusion threshold in log-odds (0: off).
  double occlusionLogOdds() const { return occlusion_log_odds_; }
  const std::shared_ptr<const InverseSensorModel>& model() const { return model_; }
  /// Fuses a local map already filled for `ring` (by this inserter's model) at the ring's pose,
  /// as insert() would (occlusion, Eq. 4, Bayes); not pipelined. A particle filter fills one
  /// ring's local map once and fuses it at every particle's pose.
  void insertLocalMap(const SonarRing& ring, const LocalMap& local, SonarGridMap& grid);
  /// Occlusion: a ring says nothing about what lies behind a surface the map already holds.
  /// Every local cell whose line of sight from the robot (from the edge of its footprint to
  /// the cell's centre, sampled every grid cell) crosses a grid cell of log-odds at least the
  /// threshold is set to 0.5, so that neither its occupied nor its free evidence is fused.
  /// A specular reading that comes back too long from behind a known wall then neither
  /// carves free space through it nor smears occupancy behind it, and the blur of Eq. 4
  /// stops at the wall. It assumes a static world: a cell once confidently occupied is
  /// cleared only through its own local cell. Returns the cells set to 0.5.
  int occlude(const SonarRing& ring, LocalMap& local, const SonarGridMap& grid);
  /// Explaining away: a sonar echo comes from one surface somewhere on its arc, so when the map
  /// already holds a confident surface on the arc through a local cell (the circle about the
  /// robot at the cell's range, +- the arc's half angle), that surface explains the echo and the
  /// cell's occupied evidence is scaled down: its log-odds times exp(-strength * max(0, l_arc -
  /// max(l_cell, 0) - kExplainAwayMargin)), with l_arc the largest map log-odds on the arc and
  /// l_cell the largest within the cell's own width. A gap beside a known obstacle at the same
  /// range, or the free side of a wall seen obliquely, is then not filled by the arc. Free
  /// evidence is kept as it is. Returns the cells whose evidence was scaled.
  int explainAway(const SonarRing& ring, LocalMap& local, const SonarGridMap& grid);
  /// The map log-odds above the cell's own (l_arc - max(l_cell, 0)) that explaining away
  /// tolerates before it scales a cell's evidence. Chosen on validation plants
  /// (scripts/ablate_explain_away.sh).
  static constexpr double kExplainAwayMargin = 1.0;
  /// Pipelined: worker threads (one per core, at most 4) compute the next rings' local maps
  /// and Eq. 4 while the caller's thread applies the earlier ones' evidence strictly in ring
  /// order, so the map is the same; the grid lags by up to 16 rings until finish(). The
  /// grid must not be resized meanwhile.
  void setPipelined(bool on) override;
  void finish(SonarGridMap& grid) override;
  /// The last local map fused (not pipelined: of the last ring given).
  const LocalMap& lastLocalMap() const { return local_; }

 private:
  struct Pipeline;
  void applyOldest(SonarGridMap& grid, bool wait);
  void applyEvidence(const SonarRing& ring, const RingEvidence& evidence, SonarGridMap& grid) const;
  /// Occlusion and explaining away, the steps that read the grid before a ring is fused.
  void conditionOnMap(const SonarRing& ring, LocalMap& local, const SonarGridMap& grid);
  bool readsGrid() const { return occlusion_log_odds_ > 0.0 || explain_away_ > 0.0; }
  /// Fills arc_start_, arc_own_, arc_x_ and arc_y_ for this geometry and grid resolution.
  void sampleArcs(const LocalMapGeometry& g, double resolution);
  std::shared_ptr<const InverseSensorModel> model_;
  kernels::Kernels kernels_;  ///< the Eq. 4 and Bayes kernels chosen for this CPU
  double occlusion_log_odds_ = 0.0;
  bool footprint_clearing_ = false;
  /// Per local cell (outside the footprint), the points of its line of sight in the robot
  /// frame, one grid cell apart: ray_start_[k] .. ray_start_[k + 1] index ray_x_, ray_y_.
  std::vector<int> ray_start_;
  std::vector<float> ray_x_, ray_y_;
  double rays_resolution_ = 0.0;  ///< the grid resolution the rays were sampled for
  double explain_away_ = 0.0;
  double arc_half_angle_rad_ = 0.0;
  /// Per local cell, its arc's points in the robot frame (arc_start_[k] .. arc_start_[k + 1]
  /// index arc_x_, arc_y_), those within the cell's own width first (arc_own_[k] of them).
  std::vector<int> arc_start_, arc_own_;
  std::vector<float> arc_x_, arc_y_;
  double arcs_resolution_ = 0.0;
  bool pipelined_ = false;
  std::unique_ptr<Pipeline> pipeline_;  ///< started by the first ring once pipelined
  LocalMap local_;
  RingEvidence evidence_;
};

/// MRPT's stock sonar insertion (COccupancyGridMap2D::insertObservation with a
/// CObservationRange), fed one observation per sonar, since MRPT uses the first entry's
/// sensor pose for every entry of an observation.
class MrptStockInserter : public RingInserter {
 public:
  /// With `options`, MRPT's insertion options are set to them before inserting (the tuned
  /// baseline); without, the grid's own insertionOptions (MRPT's defaults) are used.
  explicit MrptStockInserter(const RobotConfig& robot,
                             std::optional<mrpt::maps::COccupancyGridMap2D::TInsertionOptions> options = std::nullopt,
                             std::string name = "mrpt")
      : robot_(robot), options_(std::move(options)), name_(std::move(name)) {}
  std::string name() const override { return name_; }
  void insert(const SonarRing& ring, SonarGridMap& grid) override;
  std::shared_ptr<RingInserter> clone() const override { return std::make_shared<MrptStockInserter>(*this); }

 private:
  RobotConfig robot_;
  std::optional<mrpt::maps::COccupancyGridMap2D::TInsertionOptions> options_;
  std::string name_;
};

/// Counters of what happened to the readings offered to the map.
struct InsertionStats {
  size_t readings_used = 0;
  size_t rings = 0;
  SkipCounts skipped;  ///< readings not used, by reason
  size_t rings_dropped_for_motion = 0;
  size_t no_echo = 0;     ///< used as no echo: +Inf or at or beyond max range (REP 117)
  size_t too_close = 0;   ///< used as the minimum range: -Inf or below min range (REP 117)
};

/// One line: "N readings used (N no echo, N too close), N rings; skipped: name N, ...".
std::string describeStats(const InsertionStats& stats);

class SonarGridMap : public mrpt::maps::COccupancyGridMap2D {
  DEFINE_SERIALIZABLE(SonarGridMap, sonar_nn)

 public:
  /// Options of the sonar insertion, loadable from an MRPT .ini section (`_insertOpts`).
  struct TSonarOptions : public mrpt::config::CLoadableOptions {
    std::string sensor_model = "mlp";  ///< a name from sensorModels() that needs no plant
    std::string nn_model_file;         ///< empty: the shipped params/b21_mlp.yaml
    std::string robot_config_file;     ///< empty: the shipped params/b21.yaml
    int local_map_cells = 24;
    double local_map_cell_m = 0.12;
    double max_log_odds = 10.0;        ///< the exact layer saturates here (P = 0.99995)
    /// LocalMapInserter::occlude()'s threshold: 0 off, negative the sensor model's default
    /// (kDefaultOcclusionLogOdds for the learned model, off for the others).
    double occlusion_log_odds = -1.0;
    /// Footprint clearing (SonarGridMap::clearFootprint()): 1 on, 0 off (the seed paper's
    /// mapping), -1 the sensor model's default (on for the learned model).
    int footprint_clearing = -1;
    /// Explaining away (LocalMapInserter::explainAway()): its strength, 0 off (the seed
    /// paper's mapping), -1 the sensor model's default (kDefaultExplainAway for the learned
    /// model, off for the others).
    double explain_away = -1.0;
    RingPolicy ring;
    void loadFromConfigFile(const mrpt::config::CConfigFileBase& source, const std::string& section) override;
    void saveToConfigFile(mrpt::config::CConfigFileBase& target, const std::string& section) const override;
  };

  SonarGridMap(float min_x = -10.0f, float max_x = 10.0f, float min_y = -10.0f, float max_y = 10.0f,
               float resolution = 0.05f);
  /// A deep copy (MRPT's clone(), CMultiMetricMap copies, particle filters): the grid, the
  /// exact layer, the statistics, the readings waiting for their ring and an inserter of
  /// its own. The copy then maps on independently.
  SonarGridMap(const SonarGridMap& other);
  SonarGridMap& operator=(const SonarGridMap& other);

  TSonarOptions sonarOptions;

  /// Uses this robot and inserter instead of loading them from sonarOptions.
  void configure(const RobotConfig& robot, std::shared_ptr<RingInserter> inserter);
  /// Loads robot and model from sonarOptions. A map made from an MRPT map definition (.ini)
  /// is configured when it is created; inserting into a map never configured throws.
  void configureFromOptions();
  bool isConfigured() const { return static_cast<bool>(inserter_); }
  const RobotConfig& robot() const { return robot_; }
  RingInserter& inserter() { return *inserter_; }
  const RingInserter& inserter() const { return *inserter_; }

  /// Offers one raw reading as a driver reported it: `sonar_index` -1 when its sensor is
  /// unknown, the range as reported (REP 117 specials included), the robot pose if one is
  /// known. Interprets it (interpretReading), counts it, and uses it or says why not:
  /// unknown sensor, then an invalid range, then a missing pose are skipped, in that order.
  void offerReading(int sonar_index, double raw_range_m, const std::optional<Pose2>& robot_pose, double time_s);
  /// Adds one reading already interpreted (sonar index, range to use, robot pose, time);
  /// inserts a ring when complete.
  void addReading(int sonar_index, double range_m, const Pose2& robot_pose, double time_s);
  /// Inserts a complete ring directly.
  void insertRing(const SonarRing& ring);
  /// Offline replay on two cores: the inserter may work on a ring after insertRing() returns
  /// (the learned model's local maps are filled on a worker thread, fused here in order:
  /// the same map). The grid is complete only after finishInsertions(); call it before
  /// reading, copying or saving the map.
  void setPipelined(bool on);
  void finishInsertions();
  /// Pose correction: from now on every ring is matched against the map before it is fused
  /// and fused at the corrected pose (its pose is taken as odometry's); nullptr turns it off.
  /// A pipelined inserter is finished before each match, so the match sees every ring before.
  void setPoseCorrector(std::unique_ptr<PoseCorrector> corrector) { corrector_ = std::move(corrector); }
  const PoseCorrector* poseCorrector() const { return corrector_.get(); }
  /// Pose filtering: from now on every ring goes to the particle filter (its pose taken as
  /// odometry's), which fuses it into each particle's own map; finishInsertions() then makes
  /// this map the best particle's. The ring observer is not called (the filter knows the
  /// trajectory only at the end: ParticleFilter::trajectory()). nullptr turns it off; a copy
  /// of the map has none.
  void setParticleFilter(std::unique_ptr<ParticleFilter> filter);
  const ParticleFilter* particleFilter() const { return filter_.get(); }
  /// Called with every ring as it is inserted (its pose is the one the map used; with a particle
  /// filter, odometry's, the filter's poses being known only at the end), e.g. to write the
  /// trajectory; empty: none.
  void setRingObserver(std::function<void(const SonarRing&)> observer) { ring_observer_ = std::move(observer); }
  /// Collecting only: every ring is still assembled, counted and passed to the ring observer,
  /// but not fused (the grid stays unknown): for a replay whose rings are fused afterwards at
  /// other poses (`map --poses`, the pose graph's second pass). Not with a pose corrector or a
  /// particle filter (insertRing() throws). A copy fuses again (it has no ring observer either).
  void setCollectOnly(bool on) { collect_only_ = on; }

  /// Bayes-fuses P(occupied) into a cell through the exact log-odds layer.
  void fuseOccupancy(int ix, int iy, double p_occ);
  /// Writes the exact layer's touched cells into MRPT's cells.
  void flushToCells();
  /// Bayes' rule for one ring's evidence, by the kernel given: row r adds `evidence` (its
  /// rows each from a multiple of kernels::kAlignFloats) to `length[r]` cells of the exact
  /// layer from row-major index `start[r]`, clamped to +-max_log_odds, and rewrites MRPT's
  /// cells whose evidence is not 0.
  void applyEvidenceRows(kernels::Apply apply, const int* start, const int* length, int rows, const float* evidence);
  /// Footprint clearing: the cells whose centres lie within the robot's clearing radius
  /// (RobotConfig::clearingRadius()) of the path from the last cleared pose to `pose` (of
  /// this one alone after a jump of more than kMaxClearedStep_m) are set free, and stay free
  /// whatever a later ring says: the robot's body stood there, a static world's certainty
  /// (as costmap_2d's footprint clearing). A local-map inserter with clearing on calls it
  /// after each ring's evidence.
  void clearFootprint(const Pose2& pose);
  static constexpr double kMaxClearedStep_m = 0.5;
  /// Whether footprint clearing has set cell (ix, iy) free.
  bool isCleared(int ix, int iy) const;
  /// The exact log-odds of occupancy of a cell (0 = unknown).
  double occupancyLogOdds(int ix, int iy) const;
  /// The exact layer as it stands, row-major (empty until a local-map model wrote to it).
  const std::vector<float>& exactLayerValues() const { return log_odds_; }
  /// MRPT's own CObservationRange insertion into this grid.
  void insertStock(const mrpt::obs::CObservationRange& obs, const mrpt::poses::CPose3D& robot_pose);

  InsertionStats& stats() { return stats_; }
  const InsertionStats& stats() const { return stats_; }

  MAP_DEFINITION_START(SonarGridMap)
  float min_x{-10.0f}, max_x{10.0f}, min_y{-10.0f}, max_y{10.0f}, resolution{0.05f};
  mrpt::maps::COccupancyGridMap2D::TInsertionOptions insertionOpts;
  SonarGridMap::TSonarOptions sonarOpts;
  MAP_DEFINITION_END(SonarGridMap)

 protected:
  bool internal_insertObservation(const mrpt::obs::CObservation& obs,
                                  const std::optional<const mrpt::poses::CPose3D>& robot_pose) override;
  void internal_clear() override;

 private:
  void ensureLayer();
  void requireConfigured() const;
  RobotConfig robot_;
  std::function<void(const SonarRing&)> ring_observer_;
  bool collect_only_ = false;  ///< setCollectOnly(); not copied
  bool configured_from_options_ = false;  ///< so a copy through serialization can rebuild it
  std::shared_ptr<RingInserter> inserter_;
  std::unique_ptr<PoseCorrector> corrector_;
  std::unique_ptr<ParticleFilter> filter_;
  std::optional<RingAssembler> assembler_;
  std::vector<float> log_odds_;
  std::vector<int> touched_;
  std::vector<char> is_touched_;
  std::vector<unsigned char> cleared_;     ///< footprint clearing: 1 for a cell the robot covered (empty: none yet)
  std::optional<Pose2> last_cleared_;      ///< the pose footprint clearing last reached
  InsertionStats stats_;
};

/// Makes sure the plugin's classes are registered with MRPT (also done when the library loads).
void registerSonarGridMap();

}  // namespace sonar_nn
