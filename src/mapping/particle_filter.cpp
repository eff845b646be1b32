#include "sonar_nn_mapping/mapping/particle_filter.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <thread>

#include "sonar_nn_mapping/mapping/pose_correction.h"
#include "sonar_nn_mapping/mapping/sonar_grid_map.h"

namespace sonar_nn {
namespace {

LocalMapInserter& localMapInserter(SonarGridMap& map) {
  auto* inserter = dynamic_cast<LocalMapInserter*>(&map.inserter());
  if (!inserter) throw std::invalid_argument("ParticleFilter: the map's sensor model has no local map (" + map.inserter().name() + ")");
  return *inserter;
}

}  // namespace

ParticleFilter::ParticleFilter(const SonarGridMap& prototype, ParticleFilterOptions options)
    : options_(options), rng_(options.seed) {
  if (options_.particles < 1) throw std::invalid_argument("ParticleFilter: particles must be >= 1");
  if (!(options_.likelihood_weight >= 0.0)) throw std::invalid_argument("ParticleFilter: likelihood_weight must be >= 0");
  if (!(options_.resample_share >= 0.0 && options_.resample_share <= 1.0)) {
    throw std::invalid_argument("ParticleFilter: resample_share must be in [0, 1]");
  }
  for (double a : options_.odometry_noise) {
    if (!(a >= 0.0)) throw std::invalid_argument("ParticleFilter: odometry_noise must be >= 0");
  }
  if (!prototype.isConfigured()) throw std::invalid_argument("ParticleFilter: the prototype map is not configured");
  auto first = std::make_shared<SonarGridMap>(prototype);
  first->setPoseCorrector(nullptr);
  first->setRingObserver(nullptr);
  model_ = localMapInserter(*first).model();
  local_ = LocalMap(model_->geometry());
  particles_.resize(static_cast<size_t>(options_.particles));
  for (Particle& p : particles_) p.map = first;  // copied when first written
}

ParticleFilter::~ParticleFilter() = default;

const SonarGridMap& ParticleFilter::map(int particle) const { return *particles_.at(static_cast<size_t>(particle)).map; }

int ParticleFilter::best() const {
  int best = 0;
  for (size_t i = 1; i < particles_.size(); ++i) {
    if (particles_[i].lineage > particles_[static_cast<size_t>(best)].lineage) best = static_cast<int>(i);
  }
  return best;
}

std::vector<ParticleFilter::Stamped> ParticleFilter::trajectory(int particle) const {
  std::vector<Stamped> out;
  for (int k = particles_.at(static_cast<size_t>(particle)).history; k >= 0; k = nodes_[static_cast<size_t>(k)].parent) {
    out.push_back(Stamped{nodes_[static_cast<size_t>(k)].time_s, nodes_[static_cast<size_t>(k)].pose});
  }
  std::reverse(out.begin(), out.end());
  return out;
}

// The odometry motion model (Probabilistic Robotics, table 5.6): the motion as a rotation, a
// translation and a rotation, each with noise of the variance its alphas give.
Pose2 ParticleFilter::sampleMotion(const Pose2& from, const Pose2& motion) {
  const std::array<double, 4>& a = options_.odometry_noise;
  // The noise's variances: a robot turning on the spot moves its centre by next to nothing in a
  // direction of no meaning, and one driving backwards has a first rotation of about pi; both
  // are read as a translation along the heading, so that the rotations' noise is the turn's.
  const double trans = std::hypot(motion.x, motion.y);
  const double rot1 = trans > 1e-12 ? std::atan2(motion.y, motion.x) : 0.0;
  const double rot2 = wrapPi(motion.phi - rot1);
  double v1 = trans > 1e-3 ? rot1 : 0.0;
  if (std::abs(v1) > M_PI / 2.0) v1 = wrapPi(v1 - M_PI);
  const double v2 = wrapPi(motion.phi - v1);
  std::normal_distribution<double> n(0.0, 1.0);
  auto sd = [](double var) { return std::sqrt(std::max(0.0, var)); };
  const double r1 = rot1 + sd(a[0] * v1 * v1 + a[1] * trans * trans) * n(rng_);
  const double tr = trans + sd(a[2] * trans * trans + a[3] * (v1 * v1 + v2 * v2)) * n(rng_);
  const double r2 = rot2 + sd(a[0] * v2 * v2 + a[1] * trans * trans) * n(rng_);
  return Pose2{from.x + tr * std::cos(from.phi + r1), from.y + tr * std::sin(from.phi + r1), wrapPi(from.phi + r1 + r2)};
}

double ParticleFilter::logLikelihood(const std::vector<Vec2>& points, const std::vector<float>& weights, const Pose2& pose,
                                     const SonarGridMap& grid) const {
  const std::vector<float>& layer = grid.exactLayerValues();
  const int nx = static_cast<int>(grid.getSizeX()), ny = static_cast<int>(grid.getSizeY());
  if (layer.size() != static_cast<size_t>(nx) * ny) return 0.0;  // nothing mapped yet
  const double inv_res = 1.0 / grid.getResolution();
  const double c = std::cos(pose.phi), s = std::sin(pose.phi);
  const double ox = (pose.x - grid.getXMin()) * inv_res, oy = (pose.y - grid.getYMin()) * inv_res;
  double score = 0.0;
  for (size_t k = 0; k < points.size(); ++k) {
    const Vec2& p = points[k];
    const double fx = ox + (c * p.x() - s * p.y()) * inv_res, fy = oy + (s * p.x() + c * p.y()) * inv_res;
    if (!(fx >= 0.0 && fy >= 0.0 && fx < nx && fy < ny)) continue;
    const float l = layer[static_cast<size_t>(fy) * nx + static_cast<size_t>(fx)];
    if (l == 0.0f) continue;
    float m = std::tanh(0.5f * l);  // 2 P - 1
    if (weights[k] < 0.0f && options_.free_conflict_only) m = std::max(m, 0.0f);
    score += weights[k] * m;
  }
  return options_.likelihood_weight * score;
}

void ParticleFilter::resample() {
  const size_t n = particles_.size();
  double top = -1e300;
  for (const Particle& p : particles_) top = std::max(top, p.log_weight);
  std::vector<double> cumulative(n);
  double total = 0.0;
  for (size_t i = 0; i < n; ++i) cumulative[i] = total += std::exp(particles_[i].log_weight - top);
  // Low-variance (systematic) resampling: one random offset, n equally spaced pointers.
  std::uniform_real_distribution<double> u(0.0, total / n);
  double pointer = u(rng_);
  std::vector<Particle> next;
  next.reserve(n);
  size_t i = 0;
  for (size_t k = 0; k < n; ++k, pointer += total / n) {
    while (i + 1 < n && cumulative[i] < pointer) ++i;
    next.push_back(particles_[i]);  // shares the map until it is written
    next.back().log_weight = 0.0;
  }
  particles_ = std::move(next);
  ++resamplings_;
}

// Drops the history no particle descends from any more, keeping the order (a node's parent
// always comes before it).
void ParticleFilter::compactHistory() {
  std::vector<char> alive(nodes_.size(), 0);
  for (const Particle& p : particles_) {
    for (int k = p.history; k >= 0 && !alive[static_cast<size_t>(k)]; k = nodes_[static_cast<size_t>(k)].parent) {
      alive[static_cast<size_t>(k)] = 1;
    }
  }
  std::vector<int> renumbered(nodes_.size(), -1);
  std::vector<Node> kept;
  for (size_t k = 0; k < nodes_.size(); ++k) {
    if (!alive[k]) continue;
    Node node = nodes_[k];
    if (node.parent >= 0) node.parent = renumbered[static_cast<size_t>(node.parent)];
    renumbered[k] = static_cast<int>(kept.size());
    kept.push_back(node);
  }
  for (Particle& p : particles_) p.history = p.history >= 0 ? renumbered[static_cast<size_t>(p.history)] : -1;
  nodes_ = std::move(kept);
}

// Each particle's map is its own, so the particles are worked on in two halves, the second
// on another thread (this machine's two cores; one thread for a handful of particles).
void ParticleFilter::forEachParticle(const std::function<void(Particle&)>& work) {
  const size_t n = particles_.size();
  if (n < 8 || std::thread::hardware_concurrency() < 2) {
    for (Particle& p : particles_) work(p);
    return;
  }
  const size_t half = n / 2;
  std::exception_ptr failure;
  std::thread other([&] {
    try {
      for (size_t i = half; i < n; ++i) work(particles_[i]);
    } catch (...) {
      failure = std::current_exception();
    }
  });
  try {
    for (size_t i = 0; i < half; ++i) work(particles_[i]);
  } catch (...) {
    other.join();
    throw;
  }
  other.join();
  if (failure) std::rethrow_exception(failure);
}

void ParticleFilter::insertRing(const SonarRing& ring) {
  if (rings_ == 0) {
    for (Particle& p : particles_) p.pose = ring.pose;  // the map frame starts where odometry does
  } else {
    const Pose2 motion = between(last_odometry_, ring.pose);
    for (Particle& p : particles_) p.pose = sampleMotion(p.pose, motion);
  }

  // The ring's local map, once: it is in the robot frame, the same for every particle.
  model_->fillLocalMap(ring, local_);
  points_.clear();
  weights_.clear();
  forEachInformativeCell(local_, options_.min_abs_log_odds, options_.max_abs_log_odds, [&](const Vec2& at, double l) {
    points_.push_back(at);
    weights_.push_back(static_cast<float>(l));
  });

  // Weigh each particle by its own map as it was before this ring.
  if (rings_ > 0 && !points_.empty()) {
    forEachParticle([&](Particle& p) {
      const double ll = logLikelihood(points_, weights_, p.pose, *p.map);
      p.log_weight += ll;
      p.lineage += ll;
    });
  }
  double top = -1e300;
  for (const Particle& p : particles_) top = std::max(top, p.log_weight);
  double sum = 0.0, sum2 = 0.0;
  for (const Particle& p : particles_) {
    const double w = std::exp(p.log_weight - top);
    sum += w;
    sum2 += w * w;
  }
  last_neff_ = sum * sum / sum2;
  if (particles_.size() > 1 && last_neff_ < options_.resample_share * static_cast<double>(particles_.size())) resample();

  // Fuse the ring into every particle's map at its pose (a map shared since resampling is
  // copied first).
  for (Particle& p : particles_) {
    if (p.map.use_count() > 1) p.map = std::make_shared<SonarGridMap>(*p.map);
  }
  forEachParticle([&](Particle& p) {
    SonarRing at = ring;
    at.pose = p.pose;
    localMapInserter(*p.map).insertLocalMap(at, local_, *p.map);
  });
  for (Particle& p : particles_) {
    nodes_.push_back(Node{ring.time_s, p.pose, p.history});
    p.history = static_cast<int>(nodes_.size()) - 1;
  }
  last_odometry_ = ring.pose;
  ++rings_;
  if (options_.history_compaction_rings > 0 && rings_ % static_cast<size_t>(options_.history_compaction_rings) == 0) {
    compactHistory();
  }
}

}  // namespace sonar_nn
