// Pictures for people: a canvas in world coordinates, drawn with OpenCV and written to PNG.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "sonar_nn_mapping/common/raster.h"

namespace sonar_nn {

/// A drawing surface in world coordinates (metres, y up), scaled to pixels.
class Canvas {
 public:
  /// A white canvas showing the world box [lo, hi] at `pixels_per_m`.
  Canvas(const Vec2& lo, const Vec2& hi, double pixels_per_m);

  cv::Point toPixel(const Vec2& p) const;
  void line(const Vec2& a, const Vec2& b, const cv::Scalar& bgr, int thickness = 1);
  void polyline(const std::vector<Vec2>& points, const cv::Scalar& bgr, int thickness = 1);
  void circle(const Vec2& centre, double radius_m, const cv::Scalar& bgr, int thickness = 1);
  void dot(const Vec2& p, int radius_px, const cv::Scalar& bgr);
  void text(const Vec2& p, const std::string& s, const cv::Scalar& bgr, double scale = 0.45);
  /// Text at a pixel position (for titles and legends).
  void textAt(const cv::Point& px, const std::string& s, const cv::Scalar& bgr, double scale = 0.5);
  /// Draws a raster of grey values (0 black .. 255 white) under everything else.
  void greyRaster(const Raster<std::uint8_t>& grey);

  cv::Mat& image() { return image_; }
  const cv::Mat& image() const { return image_; }

 private:
  Vec2 lo_;
  double scale_;
  cv::Mat image_;
};

/// Colour for a surface roughness: blue for smooth through to orange for rough.
cv::Scalar surfaceColour(double roughness);

/// Places pictures side by side (tops aligned) on a white background.
cv::Mat sideBySide(const std::vector<cv::Mat>& pictures, int gap_px = 10);

/// Encodes to PNG and writes atomically. Throws std::runtime_error on failure.
void writePng(const std::string& path, const cv::Mat& image);

}  // namespace sonar_nn
