// Correcting odometry drift with a Rao-Blackwellised particle filter over the learned grid:
// each particle is a trajectory hypothesis with a map of its own, built from its own poses.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <vector>

#include "sonar_nn_mapping/mapping/inverse_model.h"
#include "sonar_nn_mapping/sensor/local_map.h"

namespace sonar_nn {

class SonarGridMap;

/// Settings of the filter. The defaults were chosen on validation plants (seeds 500-506);
/// docs/RESULTS.md has the measurements.
struct ParticleFilterOptions {
  int particles = 50;
  /// The odometry error each particle samples between two rings, as Probabilistic Robotics'
  /// odometry motion model (a1 rotation from rotation, a2 rotation from translation, a3
  /// translation from translation, a4 translation from rotation; variances per squared motion).
  std::array<double, 4> odometry_noise{0.001, 0.001, 0.001, 0.001};
  /// The match as a log-likelihood: likelihood_weight x the sum over the ring's informative
  /// local cells of their log-odds times (2 P_map - 1) at the cell's place in the particle's
  /// map. Rings overlap, so their evidence is far from independent: the weight tempers it.
  double likelihood_weight = 0.03;
  double min_abs_log_odds = 0.2;  ///< local cells nearer 0.5 than this say nothing and are left out
  double max_abs_log_odds = 4.0;  ///< a local cell's weight is clamped here
  /// A local cell the ring calls free counts only where the particle's map says occupied (a
  /// conflict), not where it says free: agreement on free space would reward a particle that
  /// lags behind the robot, whose free cells then fall on space already mapped.
  bool free_conflict_only = true;
  /// Resampled when the effective number of particles falls below this share of them.
  double resample_share = 0.5;
  std::uint64_t seed = 1;
  /// Every this many rings, the poses no particle descends from any more are dropped (0: never).
  int history_compaction_rings = 512;
};

/// The filter. Every ring: each particle moves by odometry's motion since the last ring with
/// noise drawn from the motion model, is weighed by how well the ring's local map (filled
/// once: it is in the robot frame) fits its map there, and fuses the ring into its map at its
/// pose. Resampling copies maps. The answer is the particle whose lineage has the highest
/// likelihood: its map and its trajectory.
class ParticleFilter {
 public:
  /// `prototype` is an empty, configured map (a local-map model, such as the learned one):
  /// every particle starts as a copy of it.
  ParticleFilter(const SonarGridMap& prototype, ParticleFilterOptions options = {});
  ~ParticleFilter();

  /// One ring, its pose odometry's.
  void insertRing(const SonarRing& ring);

  int particles() const { return static_cast<int>(particles_.size()); }
  size_t rings() const { return rings_; }
  size_t resamplings() const { return resamplings_; }
  /// The particle whose lineage has the highest likelihood.
  int best() const;
  const SonarGridMap& map(int particle) const;
  /// The particle's poses, one per ring so far, oldest first, with the rings' times.
  struct Stamped {
    double time_s;
    Pose2 pose;
  };
  std::vector<Stamped> trajectory(int particle) const;
  /// The effective number of particles after the last ring's weighing (before resampling).
  double lastEffectiveParticles() const { return last_neff_; }
  const ParticleFilterOptions& options() const { return options_; }

  /// The log-likelihood of the local map's informative cells (robot frame: `points`, their
  /// clamped log-odds `weights`) at `pose` in `grid` (exposed for tests).
  double logLikelihood(const std::vector<Vec2>& points, const std::vector<float>& weights, const Pose2& pose,
                       const SonarGridMap& grid) const;

 private:
  struct Particle {
    Pose2 pose;
    double log_weight = 0.0;   // since the last resampling
    double lineage = 0.0;      // the log-likelihood summed over the particle's whole lineage
    std::shared_ptr<SonarGridMap> map;
    int history = -1;          // its last node in nodes_
  };
  struct Node {
    double time_s;
    Pose2 pose;
    int parent;
  };
  Pose2 sampleMotion(const Pose2& from, const Pose2& motion);
  void resample();
  void compactHistory();
  void forEachParticle(const std::function<void(Particle&)>& work);

  ParticleFilterOptions options_;
  std::shared_ptr<const InverseSensorModel> model_;
  std::vector<Particle> particles_;
  std::vector<Node> nodes_;
  LocalMap local_;
  std::vector<Vec2> points_;
  std::vector<float> weights_;
  std::mt19937_64 rng_;
  Pose2 last_odometry_;
  size_t rings_ = 0;
  size_t resamplings_ = 0;
  double last_neff_ = 0.0;
};

}  // namespace sonar_nn
