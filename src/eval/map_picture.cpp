#include "sonar_nn_mapping/eval/map_picture.h"

#include <algorithm>
#include <cmath>

#include "sonar_nn_mapping/common/map_image.h"
#include "sonar_nn_mapping/eval/map_score.h"
#include "sonar_nn_mapping/common/picture.h"

namespace sonar_nn {

cv::Mat mapPicture(const Raster<double>& p_occ, const TruthGrid& truth, const std::vector<Vec2>& path,
                   const std::string& title, const std::vector<DoorwayScore>& doorways) {
  const double span = std::max(truth.width, truth.height) * truth.resolution_m;
  const double ppm = std::clamp(600.0 / span, 20.0, 200.0);
  const Vec2 lo = truth.origin;
  const Vec2 hi = truth.origin + Vec2(truth.width, truth.height) * truth.resolution_m;
  Canvas canvas(lo, hi + Vec2(0.0, 30.0 / ppm), ppm);
  cv::Mat& img = canvas.image();
  for (int row = 0; row < img.rows; ++row) {
    for (int col = 0; col < img.cols; ++col) {
      const Vec2 p = lo + Vec2((col + 0.5) / ppm, (img.rows - 1 - row + 0.5) / ppm);
      if (p.y() > hi.y()) continue;
      const double occ = sampleOccupancy(p_occ, p);
      const auto v = static_cast<std::uint8_t>(std::lround(255 * (1 - occ)));
      img.at<cv::Vec3b>(row, col) = cv::Vec3b(v, v, v);
      const int ix = truth.xToIndex(p.x()), iy = truth.yToIndex(p.y());
      if (truth.contains(ix, iy) && truth.at(ix, iy) == TruthCell::kOcc && occ < kMapOccupiedThreshold) {
        img.at<cv::Vec3b>(row, col) = cv::Vec3b(120, 120, 255);  // a true wall the map misses
      }
    }
  }
  canvas.polyline(path, cv::Scalar(0, 170, 0), 1);
  for (const DoorwayScore& d : doorways) {
    canvas.polyline({d.a, d.b}, d.passable ? cv::Scalar(220, 120, 0) : cv::Scalar(0, 0, 230), d.passable ? 1 : 3);
  }
  canvas.textAt(cv::Point(6, 20), title, cv::Scalar(0, 0, 0), 0.55);
  return img;
}

}  // namespace sonar_nn
