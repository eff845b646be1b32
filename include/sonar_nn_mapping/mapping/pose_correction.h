// Correcting odometry drift from the sonar itself: each ring's learned local map is matched
// against the global map around the pose odometry predicts, before the ring is fused.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include "sonar_nn_mapping/mapping/inverse_model.h"
#include "sonar_nn_mapping/mapping/kernels.h"

namespace sonar_nn {

class SonarGridMap;

/// Settings of the correction. The defaults were chosen on training plants (seeds below
/// 1000); docs/RESULTS.md has the measurements.
struct PoseCorrectionOptions {
  /// The odometry error assumed between two rings, as Probabilistic Robotics' odometry motion
  /// model (a1 rotation from rotation, a2 rotation from translation, a3 translation from
  /// translation, a4 translation from rotation; variances per squared motion). It is the
  /// prior the match is weighed against: where the map says nothing, the prediction stands.
  std::array<double, 4> odometry_noise{0.003, 0.003, 0.003, 0.003};
  double min_sigma_xy_m = 0.005;                   ///< prior floor (a robot standing still)
  double min_sigma_phi_rad = 0.2 * M_PI / 180.0;   ///< prior floor
  /// The match as a log-likelihood: score_weight x the sum over the local map's informative
  /// cells of their log-odds times (2 P_map - 1) at the cell's place in the global map.
  double score_weight = 0.01;
  double min_abs_log_odds = 0.2;  ///< local cells nearer 0.5 than this say nothing and are left out
  double max_abs_log_odds = 4.0;  ///< a local cell's weight is clamped here (P 0.018 .. 0.982)
  int min_cells = 20;             ///< fewer informative cells: no match, the prediction is used
  int search_steps = 3;           ///< candidates each side of the prediction, per axis, one prior sigma apart
  /// The search reaches no further than this from the prediction (per axis), however far
  /// odometry says the robot went since the last ring (a jump is a reset, not a motion).
  double max_search_xy_m = 1.0;
  double max_search_phi_rad = 0.5;
  /// Rings matched together: the ring's local map and those of the rings before it, placed by
  /// odometry's relative motion (short-range odometry is good; one ring of 24 readings is
  /// sparse) and fused cell by cell.
  int window_rings = 1;
  /// correct() matches against the map as it was lag_rings to 2 lag_rings rings before (a copy
  /// taken every lag_rings rings; 0: the map as it is). The rings just fused were placed by the
  /// poses being corrected, so matching against them follows the drift and adds the match's own
  /// error to it; an older map holds what was seen before from poses that no longer change.
  /// Off by default; README.md, "Pose correction", has the measurements.
  int lag_rings = 0;
};

/// Calls `add(centre, log_odds)` for each of the local map's cells that says something: outside
/// the footprint (free by construction, not by the sonar), |log-odds| at least `min_abs`; the
/// log-odds clamped to +-`max_abs`, the centre in the robot frame.
template <class Add>
void forEachInformativeCell(const LocalMap& local, double min_abs, double max_abs, Add add) {
  const LocalMapGeometry& g = local.geometry;
  for (int j = 0; j < g.cells; ++j) {
    for (int i = 0; i < g.cells; ++i) {
      if (g.isFootprint(i, j)) continue;
      const double p = std::clamp(local.p_occ[g.index(i, j)], 1e-6, 1.0 - 1e-6);
      const double l = std::log(p / (1.0 - p));
      if (std::abs(l) >= min_abs) add(g.cellCentre(i, j), std::clamp(l, -max_abs, max_abs));
    }
  }
}

/// What the correction did with one ring.
struct PoseCorrection {
  Pose2 odometry;   ///< the ring's pose as odometry gave it (odometry frame)
  Pose2 predicted;  ///< the last corrected pose moved by odometry's motion since (map frame)
  Pose2 corrected;  ///< the pose the ring is fused at (map frame)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< of `corrected` (x, y, phi)
  int cells = 0;         ///< informative local cells matched
  bool matched = false;  ///< false: too few informative cells, `corrected` is the prediction
};

/// Scan-to-map matching of the learned local map (P(occupied) and P(free) both count, not raw
/// echo points, so a specular reading's false range does not drag the pose): a correlative
/// search over (x, y, heading) around the odometry prediction, scored on the global map's
/// occupancy, weighed against the odometry prior. The corrected pose is the posterior mean
/// over the search grid and its covariance the posterior's, so along a direction where the
/// geometry says nothing (a straight corridor's axis) the prediction stands.
class PoseCorrector {
 public:
  PoseCorrector(std::shared_ptr<const InverseSensorModel> model, PoseCorrectionOptions options = {});
  /// The same model (buffers of its own where the model needs them) and state.
  std::unique_ptr<PoseCorrector> clone() const;

  /// The pose at which to fuse `ring` (whose pose is odometry's), matched against `grid` as it
  /// was options().lag_rings rings or more before this one (as it is, with lag_rings 0).
  const PoseCorrection& correct(const SonarRing& ring, const SonarGridMap& grid);
  /// Adds a ring's local map to the matching window (correct() does it for each ring); its pose
  /// is odometry's.
  void addToWindow(const SonarRing& ring);
  /// One match, leaving the corrector's state alone: the window, ending with `ring` (add it
  /// first; its pose is odometry's), matched against `grid` with the ring around `predicted`,
  /// with a prior of these standard deviations.
  PoseCorrection match(const SonarRing& ring, const Pose2& predicted, double sigma_xy_m, double sigma_phi_rad,
                       const SonarGridMap& grid);
  /// The last ring's correction (all zero before the first).
  const PoseCorrection& last() const { return last_; }
  /// map -> odom: the last corrected pose composed with the inverse of its odometry pose
  /// (the identity before the first ring), as REP 105's map -> odom transform.
  Pose2 mapToOdom() const;
  size_t rings() const { return rings_; }
  const PoseCorrectionOptions& options() const { return options_; }
  const InverseSensorModel& model() const { return *model_; }

 private:
  struct Point {
    Vec2 p;    // local cell centre, robot frame
    float w;   // its log-odds, clamped
  };
  void gatherPoints(std::vector<Point>& out);
  void windowPoints(const Pose2& odometry);
  struct WindowRing {
    Pose2 odometry;
    std::vector<Point> points;
  };
  std::vector<WindowRing> window_rings_;  // oldest first
  struct Fused {
    float sum = 0.0f;
    Vec2 at = Vec2::Zero();
    int count = 0;
  };
  std::vector<Fused> fused_;
  kernels::Match match_kernel_;  // the match kernel chosen for this CPU
  std::vector<float> xs_, ys_, ws_, offset_x_, offset_y_;  // scratch for the kernel
  std::vector<double> scores_;

  std::shared_ptr<const InverseSensorModel> model_;
  PoseCorrectionOptions options_;
  LocalMap local_;
  std::vector<Point> points_;
  // The global map around the prediction as 2 P - 1, in window cells of the grid's size.
  std::vector<float> window_;
  // A grid's log-odds layer and where it lies.
  struct MapView {
    const float* log_odds = nullptr;      // row-major, nx x ny; null: read `grid`'s cells
    const SonarGridMap* grid = nullptr;   // a grid without an exact layer (MRPT's cells only)
    int nx = 0, ny = 0;
    double x_min = 0, y_min = 0, res = 0;
    bool empty() const { return (!log_odds && !grid) || !(res > 0.0); }
  };
  static MapView viewOf(const SonarGridMap& grid);
  struct Snapshot {
    std::vector<float> log_odds;
    MapView where;  // the grid's size and place; no pointers
    MapView view() const {
      MapView v = where;
      v.log_odds = log_odds.empty() ? nullptr : log_odds.data();
      return v;
    }
  };
  static void takeSnapshot(const SonarGridMap& grid, Snapshot& into);
  void loadWindow(const MapView& map, const Pose2& centre, double reach_m);
  Snapshot lagged_, pending_;  // the map lag_rings..2 lag_rings rings ago, and the next copy
  PoseCorrection matchView(const SonarRing& ring, const Pose2& predicted, double sigma_xy_m, double sigma_phi_rad,
                           const MapView& map);
  int wx_ = 0, wy_ = 0;    // window size, cells
  double wx0_ = 0, wy0_ = 0;  // world position of window cell (0, 0)'s centre
  double inv_res_ = 20.0;
  PoseCorrection last_;
  size_t rings_ = 0;
};

}  // namespace sonar_nn
