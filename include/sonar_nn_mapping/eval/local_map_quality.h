// How well an inverse sensor model's local maps match the true labels of held-out views.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "sonar_nn_mapping/mapping/inverse_model.h"
#include "sonar_nn_mapping/nn/training.h"
#include "sonar_nn_mapping/world/presets.h"

namespace sonar_nn {

/// Accuracy and ROC AUC of P(occ) over the observable cells of local maps.
struct LocalMapQuality {
  double accuracy = 0;  ///< P > 0.5 called occupied, < 0.5 free, exactly 0.5 counts as wrong
  double balanced_accuracy = 0;  ///< mean of the occupied and free recalls (same rule)
  double auc = 0;
  size_t cells = 0;
};

LocalMapQuality scoreLocalMaps(const InverseSensorModel& model, const std::vector<LabelledView>& views);

/// ROC AUC of scores for positives vs negatives (ties count half).
double rocAuc(const std::vector<double>& positive_scores, const std::vector<double>& negative_scores);

/// One model's figures on the held-out test plants of one surface.
struct HeldOutScore {
  SurfaceMix surface;
  std::string model;
  LocalMapQuality quality;
};

/// The models on held-out test plants: random plants with seeds kFirstEvaluationSeed ..
/// kFirstEvaluationSeed + plants - 1 (never used for training or any choice), once with
/// smooth and once with rough walls, `views_per_plant` views each; smooth first, then
/// rough, each in the order of `models`.
std::vector<HeldOutScore> scoreOnTestPlants(const std::vector<const InverseSensorModel*>& models, const RobotConfig& robot,
                                            const LocalMapGeometry& geometry, int plants, int views_per_plant);

}  // namespace sonar_nn
