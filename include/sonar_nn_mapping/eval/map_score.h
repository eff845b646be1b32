// Scoring an occupancy map against a plant's exact ground truth.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "sonar_nn_mapping/common/map_image.h"
#include "sonar_nn_mapping/world/ground_truth.h"

namespace sonar_nn {

struct ScoreOptions {
  double radius_m = 1.44;          ///< score cells within this distance of the true trajectory
  double occupied_threshold = kMapOccupiedThreshold;  ///< P(occ) >= this: the map calls the cell occupied
  double free_threshold = kMapFreeThreshold;          ///< P(occ) <= this: free; in between: unknown
  double wall_tolerance_m = -1.0;  ///< < 0: one cell of the truth raster
};

/// The figures of a map against the ground truth, on the truth raster's cells within the
/// radius of the true path:
struct MapScore {
  double wall_recall = 0;        ///< OCC cells with a map-occupied cell within the tolerance
  double wall_precision = 0;     ///< map-occupied cells with a true OCC cell within the tolerance
  double free_recall = 0;        ///< FREE cells the map calls free
  double false_free_rate = 0;    ///< of the cells called free, the share that are OCC or OUT
  double balanced_accuracy = 0;  ///< (wall recall + free recall) / 2, unknown counting as wrong
  double auc = 0;                ///< ROC AUC of P(occ), OCC vs FREE
  double brier = 0;              ///< mean (P(occ) - truth)^2 over OCC and FREE cells
  size_t cells_scored = 0;       ///< OCC, FREE and OUT cells within the radius
};

/// Reads `t x y phi` lines ('#' comments); throws InputError naming the file and line.
std::vector<Vec2> loadTrajectoryPoints(const std::string& path);

/// Scores `p_occ` (any resolution and origin: it is sampled at each truth cell's centre;
/// outside the map counts as unknown, 0.5) against `truth` near `trajectory`.
MapScore scoreMap(const Raster<double>& p_occ, const TruthGrid& truth, const std::vector<Vec2>& trajectory,
                  const ScoreOptions& options = {});

/// P(occ) of the map at a world point (0.5 outside).
double sampleOccupancy(const Raster<double>& p_occ, const Vec2& p);

/// Whether a robot of footprint radius `radius_m` can cross a doorway on the map: its centre
/// must go from `radius_m` plus two cells before the doorway's line to as far past it, within
/// the opening's width, through positions whose whole footprint lies on cells the map calls
/// free (P(occ) <= free_threshold; unknown and outside the map are not free).
bool doorwayPassable(const Raster<double>& p_occ, const Doorway& doorway, double radius_m, double free_threshold);

/// Each doorway of the plant, passable or not; doorways narrower than the footprint are left
/// out (no map could pass them).
struct DoorwayScore {
  std::string name;
  double width_m = 0.0;
  bool passable = false;
  Vec2 a = Vec2::Zero(), b = Vec2::Zero();  ///< the doorway's line, jamb to jamb
};
std::vector<DoorwayScore> scoreDoorways(const Raster<double>& p_occ, const Plant& plant, double radius_m, double free_threshold);
/// The share of `doorways` that are passable (NaN when there are none).
double passableShare(const std::vector<DoorwayScore>& doorways);

/// A timed trajectory: `t x y phi` per line ('#' comments), t in seconds.
struct TimedPose {
  double t = 0.0;
  Pose2 pose;
};
std::vector<TimedPose> loadTimedTrajectory(const std::string& path);
/// The pose of `trajectory` (times not decreasing) at time t, linear between its poses (the
/// heading along the shorter way round); none outside its time span. `hint`, an index into the
/// trajectory kept between calls, makes a run of increasing times linear overall.
std::optional<Pose2> poseAtTime(const std::vector<TimedPose>& trajectory, double t, size_t& hint);

/// How far an estimated trajectory is from the true one: each estimated pose against the true
/// pose at its time (linear between the true path's poses; estimated poses outside the true
/// path's time span are not counted). Also the position error after the rigid motion (a turn and
/// a shift) that best fits the estimated positions to the true ones (least squares): what is
/// left is the path's own shape error; the fit's turn (counter-clockwise positive) is the one
/// that brings the estimated path onto the true one, so the whole path, and the map made from
/// it, lies turned that far the other way.
struct TrajectoryError {
  size_t poses = 0;
  double rms_position_m = 0.0, max_position_m = 0.0;
  double rms_heading_deg = 0.0;
  double rms_position_aligned_m = 0.0;
  double alignment_turn_deg = 0.0;
};
TrajectoryError trajectoryError(const std::vector<TimedPose>& estimated, const std::vector<TimedPose>& truth);

/// How far two maps of one recording disagree: mean and max |P_a - P_b| over the cells either
/// map knows (P away from 0.5 by more than one grey level of the map image).
struct MapAgreement {
  size_t cells_known = 0;
  double mean_abs_dp = 0.0;
  double max_abs_dp = 0.0;
};
/// InputError when the two differ in size, resolution or origin.
MapAgreement compareMaps(const Raster<double>& a, const Raster<double>& b);

}  // namespace sonar_nn
