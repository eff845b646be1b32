// Correcting odometry drift offline with sub-maps and a pose graph: the rings are grouped into
// short sub-maps (odometry is good over a few tens of rings), each sub-map is matched against
// the sub-maps near it, before it in time or long before (a loop closed), its walls' directions
// are compared with those of sub-maps further back (a heading, whether they overlap or not),
// and the sub-maps' poses are optimised over odometry's constraints and these. Each ring is then
// placed by its sub-maps' corrections, and the map is made again at those poses.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <ostream>
#include <vector>

#include "sonar_nn_mapping/sensor/robot_config.h"
#include "sonar_nn_mapping/mapping/inverse_model.h"

namespace sonar_nn {

class RingInserter;
class SonarGridMap;

/// Settings of the sub-map pose graph. The defaults were chosen on validation plants (random
/// seeds 500-505); docs/RESULTS.md has the measurements.
struct PoseGraphOptions {
  /// The odometry error assumed between two rings (Probabilistic Robotics' a1..a4, variances per
  /// squared motion, as PoseCorrectionOptions::odometry_noise): the odometry edges' covariance.
  std::array<double, 4> odometry_noise{0.003, 0.003, 0.003, 0.003};
  /// Estimate the odometry noise from the run instead (one level for a1..a4): the level under
  /// which the matches of each sub-map against the one before it, as residuals against
  /// odometry's relative pose, are most likely. Good odometry then keeps its weight against
  /// the matches' error, and drifting odometry gives way to them. With fewer than
  /// min_noise_samples accepted matches, odometry_noise stands.
  bool estimate_odometry_noise = true;
  int min_noise_samples = 5;
  /// The heading error of one such match, as measured on validation plants (1.6 degrees RMS:
  /// consecutive 45-ring sub-maps built from exact poses, matched from a guess 0.14 m and 2
  /// degrees off).
  double match_sigma_phi_rad = 1.6 * M_PI / 180.0;
  double min_estimated_noise = 1e-5, max_estimated_noise = 0.3;
  /// ... each heading observation taken as a false pair (uniform over +-direction_window_rad)
  /// with this probability, so that a few false pairs do not read as drift.
  double noise_outlier_fraction = 0.1;
  int submap_rings = 45;          ///< rings per sub-map (fewer when the log ends)
  /// Fewer rings per sub-map where odometry drifts (submapLength()), down to this many (0: always
  /// submap_rings): with the odometry noise estimated (or given), the sub-maps are made again
  /// as long as odometry's heading error from a sub-map's middle to either end stays within a
  /// match's (match_sigma_phi_rad).
  int min_submap_rings = 20;
  double resolution_m = 0.05;     ///< the sub-maps' cell size
  /// The match's search around the current estimate of a sub-map's pose relative to another:
  /// +- this far per axis, coarse steps of coarse_step_xy_m / coarse_step_phi_rad, then a
  /// search four times finer around the coarse search's posterior mean.
  double search_xy_m = 0.4;
  double search_phi_rad = 6.0 * M_PI / 180.0;
  /// Between sub-maps adjacent in time (those sequential_matches covers), wider where odometry
  /// may be further off: the window's half-width is window_sigmas times the standard deviation
  /// of odometry's relative pose between the two anchors (under the odometry noise in use),
  /// when that is larger than the above, up to these limits. (Loop closures keep the narrow
  /// window: odometry's drift over a loop overstates the error of a guess the matches in
  /// between have corrected, and on validation plants the wide window let false loops in.)
  double window_sigmas = 3.0;
  double max_search_xy_m = 1.0;
  double max_search_phi_rad = 15.0 * M_PI / 180.0;
  double coarse_step_xy_m = 0.05;
  double coarse_step_phi_rad = 1.0 * M_PI / 180.0;
  /// The match as a log-likelihood: score_weight x the sum over the source sub-map's cells of
  /// their log-odds times (2 P - 1) of the target sub-map where they land. At 0.03 the search
  /// posterior's spread (2.1 degrees, 6 cm on validation plants) is about the match's measured
  /// error (1.6 degrees, 8 cm); at 0.01 it is twice that, and the posterior mean stays near
  /// the guess.
  double score_weight = 0.03;
  double min_abs_log_odds = 0.5;  ///< source cells nearer 0.5 than this are left out
  double max_abs_log_odds = 4.0;  ///< a source cell's weight is clamped here
  /// Free source cells count this much of their log-odds (occupied cells fully): walls fix a
  /// pose, open floor mostly agrees with itself wherever it is put.
  double free_weight = 0.0;
  /// A match becomes a constraint when, at its optimum, at least min_overlap of the source's
  /// weight lands on cells the target knows (|2 P - 1| > 0.2) and their agreement (the score
  /// over the sum of |weight x (2 P - 1)|) is at least min_agreement.
  double min_overlap = 0.3;
  double min_agreement = 0.4;
  /// Loop closures: a sub-map is also matched against up to max_loop_candidates older sub-maps
  /// (older than those sequential_matches covers, and than the last two) whose estimated
  /// centres lie within loop_radius_m of its own, the nearest first.
  double loop_radius_m = 3.5;
  /// Each sub-map is matched against this many sub-maps just before it (0: none; odometry alone
  /// links neighbours in time).
  int sequential_matches = 2;
  int max_loop_candidates = 6;
  /// Added to a match's covariance: a little above the RMS error of matches between consecutive
  /// sub-maps built from exact poses on validation plants (1.6 degrees, 8 cm). The learned maps
  /// of one place seen from two viewpoints differ, so two sub-maps align no better than that,
  /// however sure the search's posterior is.
  double min_sigma_xy_m = 0.10;
  double min_sigma_phi_rad = 2.0 * M_PI / 180.0;
  /// After optimisation, match constraints whose squared Mahalanobis residual exceeds this are
  /// dropped and the graph optimised again (a false loop closure is worse than none).
  double max_residual_chi2 = 16.0;
  /// The matches' Cauchy kernel: scale in Mahalanobis units, and reweighting rounds.
  double robust_scale = 2.0;
  int robust_rounds = 4;
  /// Keep the corrected poses only if the run's two halves agree better at them than at
  /// odometry's (halvesConsistency()); else odometry's poses stand. Matches biased the same way
  /// (smooth walls) can bend an exact trajectory, and to the matches that looks like drift; the
  /// halves' maps, which meet where the robot came back, show it.
  bool check_consistency = true;
  /// Where the noise is estimated from the walls' directions with the echoes' planes
  /// (estimate_odometry_noise, echo_directions), the check runs only where it says odometry is
  /// good: below this level. So estimated, exact odometry comes out at 1e-5 to 4e-4 on
  /// validation plants, drifting odometry (a = 0.01, 0.03) mostly far above; and at drifting
  /// poses the halves' agreement is a poor test: there it refused corrections that had lifted a
  /// map's balanced accuracy by up to 0.25. Estimated otherwise (from the matches, or the learned
  /// maps' walls alone), given or not estimated, the noise can read exact odometry as drift: the
  /// check runs.
  double check_below_noise = 5e-4;
  /// Heading constraints from the walls' directions (matchWallDirections()): each sub-map
  /// against those 1, 2, 4, 8, ... before it, searched +-direction_window_rad around the graph's
  /// estimate, used where the histograms' correlation peaks at least direction_edge_margin_rad
  /// inside the window at a similarity of at least min_direction_similarity. Their error, on
  /// validation plants with exact poses (0.85 degrees RMS with the echoes' directions, no bias;
  /// 2.7 degrees from the learned maps alone), is in two parts: each sub-map's own, the same in
  /// every pair it is in (direction_bias_sigma_rad, 0.52 degrees; 1.8 without the echoes), and
  /// each pair's (direction_sigma_rad, 0.47 degrees; 1.2 without; 0: no such constraints). To a
  /// sub-map's own error the graph adds odometry's heading variance over its rings
  /// (Submap::heading_variance): drifting odometry smears what the sub-map's rings saw.
  double direction_sigma_rad = 0.5 * M_PI / 180.0;
  double direction_bias_sigma_rad = 0.55 * M_PI / 180.0;
  double direction_window_rad = 20.0 * M_PI / 180.0;
  /// A peak this near the window's edge is refused: a sharp histogram's true peak may lie just
  /// beyond it, and the correlation still climbing at the edge is not a peak.
  double direction_edge_margin_rad = 2.0 * M_PI / 180.0;
  double min_direction_similarity = 0.6;
  /// The walls' directions also from the echoes (echoWallDirections()), added to those of the
  /// learned map (each histogram normalised): a sonar carried along a wall reads its distance to
  /// a centimetre or two, and the way the ranges change gives the wall's direction to a fraction
  /// of a degree, where the learned map's walls, blobs of 12 cm cells, give it to a few degrees.
  bool echo_directions = true;
  /// A run of one sonar's readings is cut where the sonar has turned by more than this since the
  /// run began (a turning robot's odometry heading is least sure, and a rough wall seen at the
  /// beam's edge while turning can fit a plane that is not there) ...
  double echo_max_turn_rad = 5.0 * M_PI / 180.0;
  /// ... or where the readings stop fitting one plane: their RMS residual beyond this many range
  /// noise sigmas (RobotConfig::range) ...
  double echo_max_residual_sigmas = 2.5;
  /// ... and it counts only with at least echo_min_readings readings and its direction's
  /// standard deviation under the range noise within echo_max_sigma_rad (the readings spread
  /// far enough along the wall).
  int echo_min_readings = 4;
  double echo_max_sigma_rad = 3.0 * M_PI / 180.0;
  /// The echoes' planes also place the sub-maps (echo_directions on): a wall that two sub-maps'
  /// runs both fit gives their relative position along its normal to the range noise, a
  /// centimetre or two, where a correlative match of 12 cm walls is floored at min_sigma_xy_m.
  /// Planes pair where, at the graph's estimate, their normals (seen from the same side) agree
  /// within plane_max_angle_rad, the one's foot lies within plane_max_offset_m of the other's
  /// line, and their stretches of wall come within plane_max_gap_m of each other; the sub-maps
  /// paired are those the walls' directions pair (1, 2, 4, ... apart) and those near each
  /// other (loop_radius_m, max_loop_candidates). The offset's error is the fits', odometry's
  /// position variance of the runs' rings relative to their anchors, the normals' error over
  /// the distance between the feet, and plane_sigma_m for walls that are not quite planes.
  bool echo_planes = true;
  double plane_max_angle_rad = 4.0 * M_PI / 180.0;
  double plane_max_offset_m = 0.15;
  double plane_max_gap_m = 0.5;
  double plane_sigma_m = 0.015;

  /// Odometry's systematic heading error (a differential drive's wheelbase and wheel sizes:
  /// every turn a few per cent too long or short, a heading gained per metre driven), which a
  /// noise model takes for drift: after the graph, estimateOdometryBias() fits it to the
  /// graph's relative headings between consecutive sub-maps against odometry's, and where it is
  /// significant (a parameter beyond bias_min_z standard errors) the rings' odometry is
  /// corrected for it (correctOdometryBias()) and the graph run again from that, up to
  /// bias_rounds times; the sub-maps, which hold odometry's relative poses, are then made from
  /// the corrected odometry too. 0 rounds: off.
  int bias_rounds = 2;
  double bias_min_z = 4.0;
  int bias_min_intervals = 6;  ///< consecutive sub-map pairs needed for a fit

  /// The walls' directions from the learned maps alone (echo_directions off), with their own
  /// error model as measured (each sub-map's own 1.8 degrees, each pair's 1.2). The consistency
  /// check then runs on every run (check_below_noise).
  void learnedDirectionsOnly() {
    echo_directions = false;
    echo_planes = false;
    direction_bias_sigma_rad = 1.8 * M_PI / 180.0;
    if (direction_sigma_rad > 0.0) direction_sigma_rad = 1.2 * M_PI / 180.0;
  }
};

/// The consistency check's figures (halvesConsistency() at odometry's poses and at the corrected
/// ones; both 0 unchecked) and its verdict.
struct ConsistencyVerdict {
  bool checked = false;  ///< the check ran (PoseGraphOptions::check_consistency, check_below_noise)
  double odometry = 0.0, corrected = 0.0;
  bool kept_odometry = false;  ///< the corrected poses agreed no better: odometry's stand
};

/// A constraint between two poses: `mean` is the pose of `to` in the frame of `from`.
struct GraphEdge {
  int from = 0, to = 0;
  Pose2 mean;
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
};

/// The optimised graph, as a SLAM back end would read it (writeG2o()): one vertex per sub-map
/// (its middle ring's pose) and one per sub-map whose walls' directions were paired (the frame
/// its walls give: heading only), and the constraints used, each with its own information
/// (before the robust kernel's reweighting); those dropped as outliers are left out.
struct PoseGraphExport {
  enum class Kind : char { kOdometry = 'o', kMatch = 'm', kLoop = 'l', kDirection = 'd', kPlane = 'p', kFrame = 'f' };
  std::vector<Pose2> vertices;   ///< map frame, the first held fixed; a frame's position is 0 (its heading alone counts)
  std::vector<int> anchor_rings; ///< per sub-map (vertices 0 to anchor_rings.size() - 1; the frames follow), its middle ring
  std::vector<GraphEdge> edges;
  std::vector<Kind> kinds;       ///< per edge
  int dropped = 0;               ///< match, direction and plane constraints dropped as outliers
};

/// Writes `graph` in g2o's text format (VERTEX_SE2, EDGE_SE2 with the upper triangle of the
/// information, FIX for the first vertex), each run of edges of one kind under a comment naming
/// it, and each sub-map's vertex under one naming its middle ring.
void writeG2o(const PoseGraphExport& graph, std::ostream& out);

/// Odometry's systematic heading error as estimateOdometryBias() fits it: over a step that turns
/// by dphi and drives d metres, odometry reads (1 + rotation_scale) dphi + drift_rad_per_m d.
struct OdometryBias {
  double rotation_scale = 0.0, drift_rad_per_m = 0.0;
  double rotation_scale_sd = 0.0, drift_sd = 0.0;  ///< their standard errors (0: not fitted)
  int intervals = 0;                               ///< consecutive sub-map pairs the fit used
};

/// Fits OdometryBias to the optimised graph (`graph`: its sub-maps' vertices and middle rings):
/// per pair of consecutive sub-maps, odometry's heading change between their middle rings
/// (`rings`' poses, summed ring by ring) less the graph's, against the graph's turn and the
/// distance driven; least squares with a Cauchy kernel (a pair the graph got wrong does not
/// pull), the rotation scale only where the run turns a full turn in all, the drift only where
/// it drives two metres (else each is 0 with no standard error).
OdometryBias estimateOdometryBias(const std::vector<SonarRing>& rings, const PoseGraphExport& graph);

/// The rings with their odometry corrected for `bias`, ring step by ring step from the first
/// ring's pose (kept): each step's turn less the drift, over 1 + rotation_scale.
std::vector<SonarRing> correctOdometryBias(const std::vector<SonarRing>& rings, const OdometryBias& bias);

/// What the pose graph did.
struct PoseGraphResult {
  std::vector<Pose2> poses;  ///< per ring given, the corrected pose (map frame: odometry's at the first ring)
  int submaps = 0;
  int submap_rings = 0;        ///< rings per sub-map used (PoseGraphOptions::min_submap_rings)
  int first_anchor_ring = 0;   ///< the first sub-map's anchor, held at its odometry pose: the map frame's ring
  int sequential_matches = 0;  ///< match constraints between sub-maps adjacent in time (1 or 2 apart)
  int loop_matches = 0;        ///< match constraints between sub-maps further apart in time
  int rejected_matches = 0;    ///< matches tried and not used (too little overlap or agreement, or dropped as outliers)
  int direction_matches = 0;   ///< heading constraints from the walls' directions used
  int rejected_directions = 0; ///< those tried and not used (no peak inside the window, too dissimilar, or outliers)
  int plane_matches = 0;       ///< offset constraints from echo planes two sub-maps share (PoseGraphOptions::echo_planes)
  int rejected_planes = 0;     ///< those dropped as outliers
  int widened_matches = 0;     ///< matches tried in a window widened to odometry's covariance (PoseGraphOptions::window_sigmas)
  std::array<double, 4> odometry_noise{};  ///< the odometry noise the graph used
  bool noise_estimated = false;  ///< it was estimated from the run (else: PoseGraphOptions::odometry_noise)
  ConsistencyVerdict consistency;  ///< the check (kept_odometry: `poses` are odometry's)
  PoseGraphExport graph;           ///< the graph as optimised (empty with fewer than two sub-maps)
  /// Odometry's systematic error (PoseGraphOptions::bias_rounds): the last fit made (of what the
  /// correction before it left), and the total correction the final graph ran from (zero where
  /// no fit was significant).
  OdometryBias bias_fit, bias_applied;
  int bias_rounds = 0;  ///< graphs run again from corrected odometry
};

/// One correlative match: the pose of the source (points in its own frame) in the target's
/// frame, searched around `guess`.
struct SubmapMatch {
  Pose2 pose;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double overlap = 0.0;    ///< fraction of the source's weight on cells the target knows
  double agreement = 0.0;  ///< score / sum |w (2 P - 1)| at the optimum, in [-1, 1]
  bool accepted = false;
};

/// A wall one sonar's run of echoes fits (echoWallDirections()), in a sub-map's anchor frame.
struct EchoPlane {
  double normal = 0.0;           ///< the normal's direction, from the sonar towards the wall (rad)
  double x = 0.0, y = 0.0;       ///< the foot of the run's mean transducer position on the wall
  double half_length = 0.0;      ///< half the stretch of wall the run's feet cover
  double offset_variance = 0.0;  ///< the wall's offset at the foot (m^2): the fit's and odometry's
  double normal_variance = 0.0;  ///< the normal's (rad^2): the fit's and odometry's heading
};

/// A sub-map: the learned local maps of consecutive rings fused at their odometry poses
/// relative to the anchor (its middle ring), as 2 P - 1 on a grid (the target of a match) and
/// as informative cells (the source of one).
struct Submap {
  int anchor_ring = 0;  ///< the middle ring, whose odometry pose is the sub-map's frame
  Pose2 anchor_odometry;
  int nx = 0, ny = 0;
  double x0 = 0.0, y0 = 0.0, res = 0.05;  ///< centre of cell (0, 0) in the anchor frame
  std::vector<float> field;               ///< 2 P - 1, row-major nx x ny
  std::vector<float> px, py, pw;          ///< informative cells: centre (anchor frame) and clamped log-odds
  std::vector<float> cx, cy, cw;          ///< the same, fused into cells four times larger (the coarse search)
  std::vector<float> directions;          ///< its walls' directions (histogram, modulo 180 degrees)
  /// Odometry's heading variance (rad^2, under PoseGraphOptions::odometry_noise) of its rings
  /// relative to the anchor, averaged over the rings: how far its rings' relative headings, and
  /// so its walls' directions, may be off.
  double heading_variance = 0.0;
  std::vector<EchoPlane> planes;  ///< its echoes' planes (PoseGraphOptions::echo_planes)
};

/// The heading of one sub-map relative to another from their walls' directions alone (they need
/// not overlap): the rotation within +-window of the guess that best correlates their histograms.
struct DirectionMatch {
  double phi = 0.0;         ///< the source's heading in the target's frame
  double similarity = 0.0;  ///< the histograms' normalised correlation there, in [0, 1]
  bool accepted = false;    ///< false: the peak lies on or near (edge_margin_rad) the window's edge, or no walls
};
DirectionMatch matchWallDirections(const Submap& target, const Submap& source, double guess_phi, double window_rad,
                                   double edge_margin_rad = 0.0);

/// The walls' directions from the echoes of `rings` (poses in the sub-map's frame), as a histogram
/// over [0, 180) degrees in half-degree bins. A sonar whose beam holds a wall's normal reads the
/// perpendicular distance to it, r = rho - n . s (s the transducer's position, n the wall's unit
/// normal), smooth wall or rough; so runs of one sonar's consecutive readings that fit such a
/// plane (PoseGraphOptions::echo_*) give n's direction: the least-squares fit with n within the
/// beam (BeamModel::plane_visibility_rad) of the sonar's axis, refused where the best fit lies
/// on that window's edge. Each run adds a Gaussian at its normal's direction, weighed by the
/// inverse of its variance: the fit's under the range noise plus odometry's heading variance
/// of its rings relative to ring `anchor` (under options.odometry_noise).
std::vector<float> echoWallDirections(const std::vector<SonarRing>& rings, int anchor, const RobotConfig& robot,
                                      const PoseGraphOptions& options);

/// The echoes' planes of `rings` (poses in the sub-map's frame), the runs echoWallDirections()
/// fits, with their offsets' and normals' errors under the range noise and odometry's relative
/// to ring `anchor` (under options.odometry_noise).
std::vector<EchoPlane> echoPlanes(const std::vector<SonarRing>& rings, int anchor, const RobotConfig& robot,
                                  const PoseGraphOptions& options);

/// A wall two sub-maps' echo planes share: the source's plane's foot, placed at the source's
/// pose in the target's frame, lies `offset` beyond the target's plane along its normal.
struct PlaneMatch {
  int target = 0, source = 0;  ///< indices into the sub-maps' planes
  double offset = 0.0;         ///< m
  double variance = 0.0;       ///< the offset's error (m^2), PoseGraphOptions::echo_planes
};
/// The planes of `source` that pair with one of `target`'s with the source at `pose` in the
/// target's frame (PoseGraphOptions::plane_*): each source plane with the target plane of least
/// normalised offset, and each target plane with one source plane at most (the surest).
std::vector<PlaneMatch> matchPlanes(const Submap& target, const Submap& source, const Pose2& pose, const PoseGraphOptions& options);

/// Odometry's relative motion from ring `from` to ring `to` of `rings` and its covariance under
/// the motion model (options.odometry_noise), accumulated ring by ring.
void odometryBetween(const std::vector<SonarRing>& rings, int from, int to, const PoseGraphOptions& options, Pose2& rel,
                     Eigen::Matrix3d& cov);

/// Builds a sub-map from rings [first, end) of `rings` (poses: odometry's).
Submap buildSubmap(const std::vector<SonarRing>& rings, int first, int end, const RingInserter& inserter,
                   const RobotConfig& robot, const PoseGraphOptions& options);

/// Matches `source` against `target` around `guess` (the source anchor's pose in the target
/// anchor's frame). `guess_covariance`, when given, widens the search window (see
/// PoseGraphOptions::window_sigmas).
SubmapMatch matchSubmaps(const Submap& target, const Submap& source, const Pose2& guess, const PoseGraphOptions& options,
                         const Eigen::Matrix3d* guess_covariance = nullptr);

/// between(mean, between(from, to)) as (x, y, phi): zero where the poses agree with the edge.
Eigen::Vector3d edgeResidual(const GraphEdge& edge, const Pose2& from, const Pose2& to);
/// Moves `poses` (the first held fixed) to the least-squares fit of the edges, weighed by their
/// information (Gauss-Newton, sparse).
void optimisePoseGraph(const std::vector<GraphEdge>& edges, std::vector<Pose2>& poses, int max_iterations = 20);

/// A measured relative heading between two sub-maps (`to` after `from`): the heading of `to`'s
/// anchor in `from`'s frame, with its standard deviation.
struct HeadingObservation {
  int from = 0, to = 0;
  double phi = 0.0, sigma_rad = 0.0;
};
/// PoseGraphOptions::estimate_odometry_noise: the noise level (a1 = .. = a4) of most likelihood
/// for the observations' residuals against odometry's relative headings; none with fewer than
/// options.min_noise_samples observations.
std::optional<std::array<double, 4>> estimateOdometryNoise(const std::vector<SonarRing>& rings, const std::vector<Submap>& submaps,
                                                           const std::vector<HeadingObservation>& observations,
                                                           const PoseGraphOptions& options);

/// How well the map of the first half of the rings, placed at `poses`, and the map of the second
/// half agree: the sum over each half's informative cells (log-odds, clamped) of the other
/// half's 2 P - 1 where they land, both ways (a log-likelihood of each half given the other, up
/// to a scale). 0 where the halves do not meet.
double halvesConsistency(const std::vector<SonarRing>& rings, const std::vector<Pose2>& poses, const RingInserter& inserter,
                         const RobotConfig& robot, const PoseGraphOptions& options);

/// The consistency check (PoseGraphOptions::check_consistency) of corrected poses, one per ring:
/// halvesConsistency() at odometry's poses (the rings') and at the corrected ones; odometry's
/// stand unless the corrected ones agree strictly better.
ConsistencyVerdict checkConsistency(const std::vector<SonarRing>& rings, const std::vector<Pose2>& corrected,
                                    const RingInserter& inserter, const RobotConfig& robot, const PoseGraphOptions& options);

/// The rings per sub-map for odometry of this noise (PoseGraphOptions::min_submap_rings): twice
/// match_sigma_phi_rad squared over odometry's heading variance per ring on average, within
/// [min_submap_rings, submap_rings].
int submapLength(const std::vector<SonarRing>& rings, const std::array<double, 4>& noise, const PoseGraphOptions& options);

/// The whole correction: sub-maps, matches, optimisation (optimisePoseGraph()), the consistency
/// check (PoseGraphOptions::check_consistency), and per ring the corrected pose.
PoseGraphResult optimiseTrajectory(const std::vector<SonarRing>& rings, const RingInserter& inserter, const RobotConfig& robot,
                                   const PoseGraphOptions& options = {});

/// Inserts each ring into `map` at its pose in `poses` (one per ring, as optimiseTrajectory()
/// gives them) and finishes the insertions: the second pass.
void insertRingsAt(const std::vector<SonarRing>& rings, const std::vector<Pose2>& poses, SonarGridMap& map);

}  // namespace sonar_nn
