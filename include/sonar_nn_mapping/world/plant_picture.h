// Pictures of plants: walls coloured by surface over the ground truth.
#pragma once

#include <opencv2/core.hpp>

#include "sonar_nn_mapping/common/picture.h"
#include "sonar_nn_mapping/world/ground_truth.h"

namespace sonar_nn {

/// Draws the plant's walls and obstacles coloured by surface, and its start pose.
void drawPlant(Canvas& canvas, const Plant& plant);

/// A picture of the plant over its ground-truth raster, with a title and a legend.
cv::Mat plantPicture(const Plant& plant, const TruthGrid& truth);

}  // namespace sonar_nn
