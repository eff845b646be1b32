// Training data from simulated plants and back-propagation training with early stopping.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sonar_nn_mapping/sensor/local_map.h"
#include "sonar_nn_mapping/nn/sensor_net.h"
#include "sonar_nn_mapping/world/ground_truth.h"
#include "sonar_nn_mapping/world/presets.h"

namespace sonar_nn {

/// Cell labels of the local map against the plant's exact geometry.
enum class CellLabel : std::uint8_t { kFree = 0, kOccupied = 1, kUnobservable = 2 };

/// One robot pose in a plant with its ring of readings and the local map's true labels.
struct LabelledView {
  SonarRing ring;
  std::vector<CellLabel> labels;  ///< per local-map cell (footprint cells: unobservable)
  double roughness = 0.0;         ///< mean roughness of the plant's walls
};

/// Labels a local map at `pose`: a cell whose centre lies within `occupied_within_m` of a
/// surface that the robot centre can see is occupied; a cell of the free interior in line
/// of sight is free; everything else (behind walls, inside obstacles, outside) is
/// unobservable.
std::vector<CellLabel> labelLocalMap(const Plant& plant, const TruthGrid& truth, const Pose2& pose,
                                     const LocalMapGeometry& geometry, double occupied_within_m = 0.07);

/// `count` random views in the plant's free interior (robot footprint clear of surfaces).
std::vector<LabelledView> sampleViews(const Plant& plant, const RobotConfig& robot, const LocalMapGeometry& geometry,
                                      int count, std::uint64_t seed);

/// Feature matrix (9 x N), targets and weights. Occupied cells target 1, free 0,
/// unobservable 0.5 (the cross-entropy optimum of labelling them both 0 and 1 once), and the
/// three classes carry equal total weight, so the network's log-odds behave as evidence
/// against the 0.5 prior when fused over many views.
struct SampleSet {
  Eigen::MatrixXd features;
  Eigen::RowVectorXd target;
  Eigen::RowVectorXd weight;
  size_t occupied = 0, free = 0, unobservable = 0;
  size_t size() const { return static_cast<size_t>(target.size()); }
};

SampleSet buildSamples(const std::vector<LabelledView>& views, const RobotConfig& robot, const LocalMapGeometry& geometry,
                       FeatureEncoding encoding);

struct TrainingOptions {
  std::uint64_t seed = 1;
  int epochs = 40;                     ///< at most; early stopping usually ends sooner
  int patience = 4;                    ///< epochs without validation improvement before stopping
  std::vector<int> hidden{32, 32};
  Activation activation = Activation::kTanh;
  int train_plants = 48;               ///< random plants, seeds from 0 (surfaces cycle smooth, rough, mixed)
  int validation_plants = 12;          ///< random plants, seeds from 500
  int views_per_plant = 40;
  int near_wall_obstacles = 2;         ///< obstacles added near walls in each training and validation plant (addNearWallObstacles())
  int batch_size = 512;
  double learning_rate = 2e-3;
  double weight_decay = 1e-6;
  FeatureEncoding encoding = FeatureEncoding::kMirrored;
  LocalMapGeometry geometry;
};

/// Adds up to `count` obstacles (cylinders of radius 0.1-0.3 m, with the surface of the wall
/// they stand by) to a plant, each a narrow passage away from one wall: the gap between it and
/// the wall is between a little more than the robot's diameter and 0.5 m more, and nothing
/// else is nearer. Random plants keep their obstacles 0.9 m from walls; training on these as
/// well teaches the network what a passage beside an obstacle looks like. Returns how many
/// were placed (fewer when the plant has no room for them). Deterministic per seed.
int addNearWallObstacles(Plant& plant, int count, double robot_radius_m, std::uint64_t seed);

/// Seeds of the training and validation plants: [0, train) and [500, 500 + validation),
/// both within [0, 999]. Throws InputError when the counts leave that range.
std::vector<std::uint64_t> trainingSeeds(const TrainingOptions& o);
std::vector<std::uint64_t> validationSeeds(const TrainingOptions& o);
/// The surface mix a random training, validation or test plant of this seed uses.
SurfaceMix surfaceForSeed(std::uint64_t seed);

struct EpochReport {
  int epoch = 0;
  double train_loss = 0, validation_loss = 0, validation_accuracy = 0;
  bool improved = false;
};

/// Trains a network (Adam, mini-batches, early stopping on validation loss; the best epoch's
/// weights are kept). `progress` is called after every epoch.
SensorNet trainSensorNet(const RobotConfig& robot, const TrainingOptions& options,
                         const std::function<void(const std::string&)>& log = {},
                         const std::function<void(const EpochReport&)>& progress = {});

}  // namespace sonar_nn
