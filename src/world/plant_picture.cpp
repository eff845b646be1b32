#include "sonar_nn_mapping/world/plant_picture.h"

#include <algorithm>
#include <cmath>

namespace sonar_nn {
namespace {

Raster<std::uint8_t> truthToGreyForPicture(const TruthGrid& truth) {
  return truth.transformed<std::uint8_t>([](TruthCell c) -> std::uint8_t {
    return c == TruthCell::kOcc ? 90 : c == TruthCell::kFree ? 255 : 215;
  });
}

}  // namespace

void drawPlant(Canvas& canvas, const Plant& plant) {
  for (const auto& w : plant.walls) canvas.line(w.a, w.b, surfaceColour(w.surface.roughness), 2);
  for (const auto& p : plant.polygons) {
    std::vector<Vec2> loop = p.vertices;
    loop.push_back(p.vertices.front());
    canvas.polyline(loop, surfaceColour(p.surface.roughness), 2);
  }
  for (const auto& c : plant.cylinders) canvas.circle(c.centre, c.radius_m, surfaceColour(c.surface.roughness), 2);
  if (plant.start) {
    const Vec2 s(plant.start->x, plant.start->y);
    canvas.dot(s, 4, cv::Scalar(0, 160, 0));
    canvas.line(s, s + 0.35 * Vec2(std::cos(plant.start->phi), std::sin(plant.start->phi)), cv::Scalar(0, 160, 0), 2);
  }
}

cv::Mat plantPicture(const Plant& plant, const TruthGrid& truth) {
  const Vec2 lo = truth.origin;
  const Vec2 hi = truth.origin + Vec2(truth.width * truth.resolution_m, truth.height * truth.resolution_m);
  const double span = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const double ppm = std::clamp(800.0 / span, 20.0, 200.0);
  Canvas canvas(lo, hi + Vec2(0.0, 40.0 / ppm), ppm);  // room for the title above
  canvas.greyRaster(truthToGreyForPicture(truth));
  drawPlant(canvas, plant);
  canvas.textAt(cv::Point(6, 18), plant.name + "  (blue smooth .. orange rough; grey outside/unknown; green start)",
                cv::Scalar(0, 0, 0));
  return canvas.image();
}

}  // namespace sonar_nn
