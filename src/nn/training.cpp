#include "sonar_nn_mapping/nn/training.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iomanip>
#include <numeric>
#include <random>
#include <sstream>

#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/sensor/sonar_model.h"
#include "sonar_nn_mapping/world/ground_truth.h"
#include "sonar_nn_mapping/world/presets.h"
#include "sonar_nn_mapping/world/raycast.h"

namespace sonar_nn {
namespace {

constexpr std::uint64_t kValidationSeedBase = 500;
// The gap to the wall beyond the robot's diameter that addNearWallObstacles() leaves; its
// cylinders have the random plants' radii.
constexpr double kNearWallGapMin_m = 0.05, kNearWallGapMax_m = 0.5;

Vec2 toWorld(const Pose2& pose, const Vec2& local) {
  const double c = std::cos(pose.phi), s = std::sin(pose.phi);
  return Vec2(pose.x + c * local.x() - s * local.y(), pose.y + s * local.x() + c * local.y());
}

std::vector<CellLabel> labelWithCaster(const Plant& plant, const RayCaster& caster, const TruthGrid& truth,
                                       const Pose2& pose, const LocalMapGeometry& geometry, double occupied_within_m,
                                       const RobotConfig* robot) {
  std::vector<CellLabel> labels(geometry.count(), CellLabel::kUnobservable);
  const Vec2 centre(pose.x, pose.y);
  for (int j = 0; j < geometry.cells; ++j) {
    for (int i = 0; i < geometry.cells; ++i) {
      if (geometry.isFootprint(i, j)) continue;
      // No sonar looks there (behind a front array): nothing can be learned but "unknown".
      if (robot && !sonarsCover(geometry.cellCentre(i, j), *robot)) continue;
      const Vec2 q = toWorld(pose, geometry.cellCentre(i, j));
      const double d = distanceToNearestSurface(plant, q);
      const Vec2 towards_robot = (centre - q).normalized();
      CellLabel label = CellLabel::kUnobservable;
      if (d <= occupied_within_m) {
        if (caster.clearLine(centre, q + towards_robot * (occupied_within_m + 0.03), 1e-4)) label = CellLabel::kOccupied;
      } else {
        const int ix = truth.xToIndex(q.x()), iy = truth.yToIndex(q.y());
        const bool interior = truth.contains(ix, iy) && truth.at(ix, iy) == TruthCell::kFree;
        if (interior && !insideObstacle(plant, q) && caster.clearLine(centre, q, 1e-4)) label = CellLabel::kFree;
      }
      labels[geometry.index(i, j)] = label;
    }
  }
  return labels;
}

double meanRoughness(const Plant& plant) {
  double sum = 0, len = 0;
  for (const auto& w : plant.allSegments()) {
    sum += w.surface.roughness * w.length();
    len += w.length();
  }
  return len > 0 ? sum / len : 0.0;
}

std::string nowIso() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::ostringstream s;
  s << std::put_time(&tm, "%Y-%m-%dT%H:%M:%SZ");
  return s.str();
}

double accuracyOf(const Eigen::RowVectorXd& p, const Eigen::RowVectorXd& target) {
  size_t right = 0, n = 0;
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    if (target(i) == 0.5) continue;
    ++n;
    right += (target(i) == 1.0 && p(i) > 0.5) || (target(i) == 0.0 && p(i) < 0.5);
  }
  return n ? static_cast<double>(right) / n : 0.0;
}

}  // namespace

std::vector<CellLabel> labelLocalMap(const Plant& plant, const TruthGrid& truth, const Pose2& pose,
                                     const LocalMapGeometry& geometry, double occupied_within_m) {
  return labelWithCaster(plant, RayCaster(plant), truth, pose, geometry, occupied_within_m, nullptr);
}

std::vector<LabelledView> sampleViews(const Plant& plant, const RobotConfig& robot, const LocalMapGeometry& geometry,
                                      int count, std::uint64_t seed) {
  const TruthGrid truth = rasteriseTruth(plant, RasterOptions{0.05, 0.5});
  const RayCaster caster(plant);
  const SonarModel model(plant, robot.beam, robot.range);
  const auto [lo, hi] = plant.bounds();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(lo.x(), hi.x()), uy(lo.y(), hi.y()), uphi(-M_PI, M_PI);
  const double roughness = meanRoughness(plant);
  std::vector<LabelledView> views;
  int attempts = 0;
  while (static_cast<int>(views.size()) < count && attempts < 1000 * count) {
    ++attempts;
    const Vec2 p(ux(rng), uy(rng));
    const int ix = truth.xToIndex(p.x()), iy = truth.yToIndex(p.y());
    if (!truth.contains(ix, iy) || truth.at(ix, iy) != TruthCell::kFree || insideObstacle(plant, p)) continue;
    if (distanceToNearestSurface(plant, p) < robot.robot_radius_m + 0.02) continue;
    const Pose2 pose{p.x(), p.y(), uphi(rng)};
    LabelledView v;
    v.roughness = roughness;
    for (const auto& mount : robot.sonars) {
      const Pose2 s = sonarWorldPose(pose, mount);
      v.ring.range_m.push_back(model.reading(Vec2(s.x, s.y), s.phi, rng));
    }
    v.labels = labelWithCaster(plant, caster, truth, pose, geometry, 0.07, &robot);
    views.push_back(std::move(v));
  }
  return views;
}

SampleSet buildSamples(const std::vector<LabelledView>& views, const RobotConfig& robot, const LocalMapGeometry& geometry,
                       FeatureEncoding encoding) {
  std::vector<PointFeatures> cell_features(geometry.count());
  for (int j = 0; j < geometry.cells; ++j)
    for (int i = 0; i < geometry.cells; ++i)
      cell_features[geometry.index(i, j)] = describePoint(geometry.cellCentre(i, j), robot.sonars, encoding);
  SampleSet s;
  size_t n = 0;
  for (const auto& v : views) {
    for (int k = 0; k < geometry.count(); ++k) {
      const int ci = k % geometry.cells, cj = k / geometry.cells;
      if (geometry.isFootprint(ci, cj)) continue;
      ++n;
      const CellLabel l = v.labels[k];
      s.occupied += l == CellLabel::kOccupied;
      s.free += l == CellLabel::kFree;
      s.unobservable += l == CellLabel::kUnobservable;
    }
  }
  s.features.resize(kFeatureCount, static_cast<Eigen::Index>(n));
  s.target.resize(static_cast<Eigen::Index>(n));
  s.weight.resize(static_cast<Eigen::Index>(n));
  // Equal total weight per class (a class that does not occur gets none).
  auto classWeight = [&](size_t c) { return c ? static_cast<double>(n) / (3.0 * c) : 0.0; };
  const double w_occ = classWeight(s.occupied), w_free = classWeight(s.free), w_unobs = classWeight(s.unobservable);
  Eigen::Index col = 0;
  for (const auto& v : views) {
    for (int k = 0; k < geometry.count(); ++k) {
      const int ci = k % geometry.cells, cj = k / geometry.cells;
      if (geometry.isFootprint(ci, cj)) continue;
      writeFeatures(cell_features[k], v.ring.range_m, s.features.col(col));
      switch (v.labels[k]) {
        case CellLabel::kOccupied:
          s.target(col) = 1.0;
          s.weight(col) = w_occ;
          break;
        case CellLabel::kFree:
          s.target(col) = 0.0;
          s.weight(col) = w_free;
          break;
        case CellLabel::kUnobservable:
          s.target(col) = 0.5;
          s.weight(col) = w_unobs;
          break;
      }
      ++col;
    }
  }
  return s;
}

SurfaceMix surfaceForSeed(std::uint64_t seed) {
  switch (seed % 3) {
    case 0: return SurfaceMix::kSmooth;
    case 1: return SurfaceMix::kRough;
    default: return SurfaceMix::kMixed;
  }
}

std::vector<std::uint64_t> trainingSeeds(const TrainingOptions& o) {
  if (o.train_plants < 1 || o.train_plants > static_cast<int>(kValidationSeedBase)) {
    throw InputError("--plants: must be between 1 and " + std::to_string(kValidationSeedBase) + " (training seeds 0-499)");
  }
  std::vector<std::uint64_t> s(o.train_plants);
  std::iota(s.begin(), s.end(), 0);
  return s;
}

std::vector<std::uint64_t> validationSeeds(const TrainingOptions& o) {
  const int n = std::max(1, o.validation_plants);
  if (kValidationSeedBase + n > kFirstEvaluationSeed) throw InputError("too many validation plants (seeds 500-999)");
  std::vector<std::uint64_t> s(n);
  std::iota(s.begin(), s.end(), kValidationSeedBase);
  return s;
}

namespace {

void checkTrainingOptions(const TrainingOptions& o) {
  if (o.epochs < 1) throw InputError("--epochs: must be >= 1");
  if (o.hidden.empty()) throw InputError("--hidden: give at least one hidden layer size");
  for (int h : o.hidden) {
    if (h < 1 || h > 1024) throw InputError("--hidden: layer sizes must be in [1, 1024]");
  }
}

using Log = std::function<void(const std::string&)>;

}  // namespace

int addNearWallObstacles(Plant& plant, int count, double robot_radius_m, std::uint64_t seed) {
  if (count <= 0 || plant.walls.empty()) return 0;
  const TruthGrid truth = rasteriseTruth(plant, RasterOptions{0.05, 0.5});
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> cumulative;  // walls drawn by length
  double total = 0.0;
  for (const auto& w : plant.walls) cumulative.push_back(total += w.length());
  auto interior = [&](const Vec2& q) {
    const int ix = truth.xToIndex(q.x()), iy = truth.yToIndex(q.y());
    return truth.contains(ix, iy) && truth.at(ix, iy) == TruthCell::kFree && !insideObstacle(plant, q);
  };
  int added = 0;
  for (int attempt = 0; attempt < 50 * count && added < count; ++attempt) {
    const double pick = unit(rng) * total;
    const Wall& wall = plant.walls[std::lower_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin()];
    const Vec2 along = (wall.b - wall.a) / wall.length();
    const Vec2 normal = Vec2(-along.y(), along.x()) * (unit(rng) < 0.5 ? 1.0 : -1.0);
    // The gap between the obstacle and the wall: from a little more than the robot's
    // diameter (a passage it can just take) to a comfortable one.
    const double gap = 2.0 * robot_radius_m + kNearWallGapMin_m + unit(rng) * (kNearWallGapMax_m - kNearWallGapMin_m);
    // Each attempt draws a kind, box or cylinder, but places only cylinders: trained with boxes
    // beside the walls as well (seed 1), the network lost wall precision on smooth validation
    // plants (0.504 with cylinders alone, 0.436) and balanced accuracy (0.958 to 0.956, mean of
    // the validation groups). The box draws stay in the stream, so that the shipped model's
    // recipe reproduces it.
    const bool cylinder = unit(rng) < 0.5;
    const double radius = cylinder ? kRandomCylinderMinRadius_m + unit(rng) * (kRandomCylinderMaxRadius_m - kRandomCylinderMinRadius_m) : unit(rng);
    const Vec2 foot = wall.a + (wall.b - wall.a) * (0.1 + 0.8 * unit(rng));
    if (!cylinder) continue;
    const Vec2 centre = foot + normal * (gap + radius);
    // Inside the building, and nothing nearer the cylinder than the chosen wall (which is
    // exactly gap + radius from its centre).
    if (!interior(centre) || distanceToNearestSurface(plant, centre) < gap + radius - 1e-9) continue;
    plant.cylinders.push_back(Cylinder{centre, radius, wall.surface});
    ++added;
  }
  return added;
}

namespace {

// The labelled views of the random plants of these seeds (each plant's surfaces from its seed).
std::vector<LabelledView> viewsOfPlants(const std::vector<std::uint64_t>& seeds, const char* what, const RobotConfig& robot,
                                        const TrainingOptions& o, const Log& say, int& added_obstacles) {
  constexpr std::uint64_t kViewSeedFactor = 7919;  // a prime: distinct view seeds per plant
  std::vector<LabelledView> views;
  for (size_t i = 0; i < seeds.size(); ++i) {
    Plant plant = makeRandomPlant(seeds[i], surfaceForSeed(seeds[i]));
    constexpr std::uint64_t kObstacleSeedFactor = 104729;  // a prime: the added obstacles' own stream
    added_obstacles += addNearWallObstacles(plant, o.near_wall_obstacles, robot.robot_radius_m, seeds[i] * kObstacleSeedFactor + o.seed);
    auto v = sampleViews(plant, robot, o.geometry, o.views_per_plant, seeds[i] * kViewSeedFactor + o.seed);
    views.insert(views.end(), std::make_move_iterator(v.begin()), std::make_move_iterator(v.end()));
    if ((i + 1) % 10 == 0 || i + 1 == seeds.size()) {
      say(std::string("  ") + what + " plants simulated: " + std::to_string(i + 1) + "/" + std::to_string(seeds.size()));
    }
  }
  return views;
}

// Standardises the inputs with the training set's mean and deviation, stored in the model.
void fitInputScaling(SensorNet& model, SampleSet& train, SampleSet& val) {
  model.input_mean = train.features.rowwise().mean();
  model.input_scale =
      ((train.features.colwise() - model.input_mean).array().square().rowwise().mean()).sqrt().max(1e-6).matrix();
  auto scale = [&](Eigen::MatrixXd& x) { x = (x.colwise() - model.input_mean).array().colwise() / model.input_scale.array(); };
  scale(train.features);
  scale(val.features);
}

struct FitResult {
  Mlp best;
  double best_validation_loss = std::numeric_limits<double>::infinity();
  double best_validation_accuracy = 0.0;
  int best_epoch = 0, epochs_run = 0;
};

// Adam on shuffled mini-batches with early stopping on the validation loss; keeps the best epoch.
FitResult fitNetwork(const SampleSet& train, const SampleSet& val, const TrainingOptions& o, const Log& say,
                     const std::function<void(const EpochReport&)>& progress) {
  std::vector<int> sizes{kFeatureCount};
  sizes.insert(sizes.end(), o.hidden.begin(), o.hidden.end());
  sizes.push_back(1);
  Mlp net(sizes, o.activation, o.seed);
  AdamOptimizer adam(net, o.learning_rate);
  Mlp::Gradients grad;
  std::mt19937_64 rng(o.seed + 17);
  std::vector<Eigen::Index> order(train.size());
  std::iota(order.begin(), order.end(), 0);
  const Eigen::Index batch = o.batch_size;
  Eigen::MatrixXd bx(kFeatureCount, batch);
  Eigen::RowVectorXd bt(batch), bw(batch);
  Eigen::RowVectorXd val_p(val.size());

  FitResult fit{net};
  int since_best = 0;
  for (int epoch = 1; epoch <= o.epochs; ++epoch) {
    std::shuffle(order.begin(), order.end(), rng);
    double train_loss = 0.0;
    int batches = 0;
    for (Eigen::Index start = 0; start + batch <= static_cast<Eigen::Index>(order.size()); start += batch) {
      for (Eigen::Index k = 0; k < batch; ++k) {
        const Eigen::Index i = order[start + k];
        bx.col(k) = train.features.col(i);
        bt(k) = train.target(i);
        bw(k) = train.weight(i);
      }
      train_loss += net.lossAndGradient(bx, bt, bw, o.weight_decay, grad);
      adam.step(net, grad);
      ++batches;
    }
    EpochReport r;
    r.epoch = epoch;
    r.train_loss = batches ? train_loss / batches : 0.0;
    r.validation_loss = net.loss(val.features, val.target, val.weight);
    net.forward(val.features, val_p);
    r.validation_accuracy = accuracyOf(val_p, val.target);
    r.improved = r.validation_loss < fit.best_validation_loss - 1e-5;
    fit.epochs_run = epoch;
    if (r.improved) {
      fit.best_validation_loss = r.validation_loss;
      fit.best_validation_accuracy = r.validation_accuracy;
      fit.best = net;
      fit.best_epoch = epoch;
      since_best = 0;
    } else {
      ++since_best;
    }
    if (progress) progress(r);
    if (since_best >= o.patience) {
      say("early stop: no validation improvement for " + std::to_string(o.patience) + " epochs");
      break;
    }
  }
  return fit;
}

}  // namespace

SensorNet trainSensorNet(const RobotConfig& robot, const TrainingOptions& o, const Log& log,
                         const std::function<void(const EpochReport&)>& progress) {
  const auto started = std::chrono::steady_clock::now();
  auto say = [&](const std::string& s) {
    if (log) log(s);
  };
  checkTrainingOptions(o);
  const auto train_seeds = trainingSeeds(o), val_seeds = validationSeeds(o);
  say("generating training data: " + std::to_string(train_seeds.size()) + " plants (seeds 0-" +
      std::to_string(train_seeds.back()) + "), validation " + std::to_string(val_seeds.size()) + " plants (seeds " +
      std::to_string(val_seeds.front()) + "-" + std::to_string(val_seeds.back()) + "), " + std::to_string(o.views_per_plant) +
      " views each" + (o.near_wall_obstacles > 0 ? ", " + std::to_string(o.near_wall_obstacles) + " obstacles added near walls in each" : std::string()));
  int added_obstacles = 0;
  SampleSet train = buildSamples(viewsOfPlants(train_seeds, "training", robot, o, say, added_obstacles), robot, o.geometry, o.encoding);
  SampleSet val = buildSamples(viewsOfPlants(val_seeds, "validation", robot, o, say, added_obstacles), robot, o.geometry, o.encoding);
  say("samples: training " + std::to_string(train.size()) + " (occupied " + std::to_string(train.occupied) + ", free " +
      std::to_string(train.free) + ", unobservable " + std::to_string(train.unobservable) + "), validation " +
      std::to_string(val.size()));

  SensorNet model;
  model.encoding = o.encoding;
  model.robot_name = robot.name;
  for (const auto& s : robot.sonars) model.sensor_yaw_rad.push_back(s.yaw_rad);
  fitInputScaling(model, train, val);
  const FitResult fit = fitNetwork(train, val, o, say, progress);
  model.net = fit.best;

  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::ostringstream hidden;
  for (size_t i = 0; i < o.hidden.size(); ++i) hidden << (i ? "," : "") << o.hidden[i];
  auto fmt = [](double v) {
    std::ostringstream s;
    s << std::setprecision(6) << v;
    return s.str();
  };
  model.provenance = {
      {"date", nowIso()},
      {"seed", std::to_string(o.seed)},
      {"hidden", hidden.str()},
      {"activation", activationName(o.activation)},
      {"training_plants", "random seeds 0-" + std::to_string(train_seeds.back()) + " (surfaces cycle smooth, rough, mixed)"},
      {"validation_plants", "random seeds " + std::to_string(val_seeds.front()) + "-" + std::to_string(val_seeds.back())},
      {"views_per_plant", std::to_string(o.views_per_plant)},
      {"near_wall_obstacles", std::to_string(o.near_wall_obstacles) + " asked per plant, " + std::to_string(added_obstacles) + " placed in all"},
      {"training_samples", std::to_string(train.size())},
      {"validation_samples", std::to_string(val.size())},
      {"epochs_run", std::to_string(fit.epochs_run)},
      {"best_epoch", std::to_string(fit.best_epoch)},
      {"validation_loss", fmt(fit.best_validation_loss)},
      {"validation_accuracy", fmt(fit.best_validation_accuracy)},
      {"training_seconds", fmt(seconds)},
  };
  return model;
}

}  // namespace sonar_nn
