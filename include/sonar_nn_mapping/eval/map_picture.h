// A map drawn for people on the ground truth's frame.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "sonar_nn_mapping/eval/map_score.h"
#include "sonar_nn_mapping/world/ground_truth.h"

namespace sonar_nn {

/// The map (grey = P(free)) over the truth raster's extent, true walls the map misses in
/// red, the path in green, the plant's doorways across their openings (blue when the robot can
/// pass, thick red when the map closes them), a title on top.
cv::Mat mapPicture(const Raster<double>& p_occ, const TruthGrid& truth, const std::vector<Vec2>& path,
                   const std::string& title, const std::vector<DoorwayScore>& doorways = {});

}  // namespace sonar_nn
