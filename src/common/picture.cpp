#include "sonar_nn_mapping/common/picture.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "sonar_nn_mapping/common/files.h"

namespace sonar_nn {

Canvas::Canvas(const Vec2& lo, const Vec2& hi, double pixels_per_m) : lo_(lo), scale_(pixels_per_m) {
  const int w = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) * scale_)));
  const int h = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) * scale_)));
  image_ = cv::Mat(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
}

cv::Point Canvas::toPixel(const Vec2& p) const {
  return cv::Point(static_cast<int>(std::lround((p.x() - lo_.x()) * scale_)),
                   image_.rows - 1 - static_cast<int>(std::lround((p.y() - lo_.y()) * scale_)));
}

void Canvas::line(const Vec2& a, const Vec2& b, const cv::Scalar& bgr, int thickness) {
  cv::line(image_, toPixel(a), toPixel(b), bgr, thickness, cv::LINE_AA);
}

void Canvas::polyline(const std::vector<Vec2>& points, const cv::Scalar& bgr, int thickness) {
  if (points.size() < 2) return;
  std::vector<cv::Point> px;
  px.reserve(points.size());
  for (const auto& p : points) px.push_back(toPixel(p));
  cv::polylines(image_, px, false, bgr, thickness, cv::LINE_AA);
}

void Canvas::circle(const Vec2& centre, double radius_m, const cv::Scalar& bgr, int thickness) {
  cv::circle(image_, toPixel(centre), std::max(1, static_cast<int>(std::lround(radius_m * scale_))), bgr,
             thickness, cv::LINE_AA);
}

void Canvas::dot(const Vec2& p, int radius_px, const cv::Scalar& bgr) {
  cv::circle(image_, toPixel(p), radius_px, bgr, cv::FILLED, cv::LINE_AA);
}

void Canvas::text(const Vec2& p, const std::string& s, const cv::Scalar& bgr, double scale) {
  textAt(toPixel(p), s, bgr, scale);
}

void Canvas::textAt(const cv::Point& px, const std::string& s, const cv::Scalar& bgr, double scale) {
  cv::putText(image_, s, px, cv::FONT_HERSHEY_SIMPLEX, scale, bgr, 1, cv::LINE_AA);
}

void Canvas::greyRaster(const Raster<std::uint8_t>& grey) {
  for (int row = 0; row < image_.rows; ++row) {
    for (int col = 0; col < image_.cols; ++col) {
      const Vec2 p = lo_ + Vec2((col + 0.5) / scale_, (image_.rows - 1 - row + 0.5) / scale_);
      const int ix = static_cast<int>(std::floor((p.x() - grey.origin.x()) / grey.resolution_m));
      const int iy = static_cast<int>(std::floor((p.y() - grey.origin.y()) / grey.resolution_m));
      if (!grey.contains(ix, iy)) continue;
      const std::uint8_t v = grey.at(ix, iy);
      image_.at<cv::Vec3b>(row, col) = cv::Vec3b(v, v, v);
    }
  }
}

cv::Scalar surfaceColour(double roughness) {
  const double t = std::clamp(roughness, 0.0, 1.0);
  // BGR: smooth (0) = blue (200, 80, 20), rough (1) = orange (0, 140, 255).
  return cv::Scalar(200 * (1 - t), 80 + 60 * t, 20 + 235 * t);
}

cv::Mat sideBySide(const std::vector<cv::Mat>& pictures, int gap_px) {
  int width = 0, height = 0;
  for (const auto& p : pictures) {
    width += p.cols + gap_px;
    height = std::max(height, p.rows);
  }
  cv::Mat out(std::max(1, height), std::max(1, width - gap_px), CV_8UC3, cv::Scalar(255, 255, 255));
  int x = 0;
  for (const auto& p : pictures) {
    cv::Mat colour;
    if (p.channels() == 1) cv::cvtColor(p, colour, cv::COLOR_GRAY2BGR);
    else colour = p;
    colour.copyTo(out(cv::Rect(x, 0, colour.cols, colour.rows)));
    x += p.cols + gap_px;
  }
  return out;
}

void writePng(const std::string& path, const cv::Mat& image) {
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".png", image, bytes)) throw std::runtime_error(path + ": PNG encoding failed");
  writeFileAtomically(path, std::string(bytes.begin(), bytes.end()));
}

}  // namespace sonar_nn
