// How well an inverse sensor model's local maps match the true labels of held-out views.
#pragma once

#include <cstddef>
#include <vector>

#include "sonar_nn_mapping/mapping/inverse_model.h"
#include "sonar_nn_mapping/nn/training.h"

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

}  // namespace sonar_nn
