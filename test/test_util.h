// Helpers shared by the tests: scratch directories and small plants.
#pragma once

#include <filesystem>
#include <random>
#include <string>

#include "sonar_nn_mapping/world/ground_truth.h"
#include "sonar_nn_mapping/world/plant.h"

namespace sonar_nn::test {

/// A fresh, empty scratch directory under the system temp directory.
inline std::string scratchDir(const std::string& name) {
  static std::mt19937_64 rng(std::random_device{}());
  const auto dir = std::filesystem::temp_directory_path() /
                   ("sonar_nn_test_" + name + "_" + std::to_string(rng() % 1000000000ULL));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

inline bool isEmptyOrMissing(const std::string& dir) {
  return !std::filesystem::exists(dir) || std::filesystem::is_empty(dir);
}

/// An L-shaped room: 4 m x 4 m with the top-right 2 m x 2 m quarter cut away. Its six
/// vertices: five convex-room (concave, 90 degree) corners and one reflex vertex at (2, 2).
inline Plant lShapedRoom(double roughness = Surface::kSmooth) {
  Plant p;
  p.name = "l-room";
  const std::vector<Vec2> v{Vec2(0, 0), Vec2(4, 0), Vec2(4, 2), Vec2(2, 2), Vec2(2, 4), Vec2(0, 4)};
  for (size_t i = 0; i < v.size(); ++i) p.walls.push_back(Wall{v[i], v[(i + 1) % v.size()], Surface{roughness}});
  p.start = Pose2{1.0, 1.0, 0.0};
  return p;
}

// A 10 x 7.5 m two-room plan at 5 cm in map_saver's grey values (0 occupied, 254 free, 205
// unknown), drawn the way architects' plans and laser SLAM maps show it: outer and
// dividing walls `wall_px` pixels thick, a 0.9 m doorway in the dividing wall, a filled
// box, an unknown (grey) box in open space and a round pillar. Without the doorway the
// two rooms are separate.
struct DrawnPlan {
  Raster<std::uint8_t> grey;
  Vec2 doorway_centre;
  std::vector<Vec2> box_points, unknown_box_points, pillar_points;  ///< cell centres inside each
};

inline DrawnPlan drawTwoRoomPlan(int wall_px, bool doorway = true) {
  constexpr std::uint8_t kOcc = 0, kFree = 254, kUnknown = 205;
  DrawnPlan plan;
  auto& g = plan.grey;
  g.resolution_m = 0.05;
  g.width = 200 + 20;  // 10 m of plan and 0.5 m of unknown around it
  g.height = 150 + 20;
  g.origin = Vec2(-0.5, -0.5);
  g.cells.assign(static_cast<size_t>(g.width) * g.height, kUnknown);
  auto fill = [&](int x0, int y0, int x1, int y1, std::uint8_t v) {  // inclusive pixel box, row 0 at the bottom
    for (int iy = y0; iy <= y1; ++iy) {
      for (int ix = x0; ix <= x1; ++ix) g.at(ix, iy) = v;
    }
  };
  const int x0 = 10, y0 = 10, x1 = 10 + 199, y1 = 10 + 149;
  fill(x0, y0, x1, y1, kOcc);
  fill(x0 + wall_px, y0 + wall_px, x1 - wall_px, y1 - wall_px, kFree);
  // The dividing wall at x = 6 m, with a doorway of 18 pixels (0.9 m) from y = 3 m.
  const int xd = x0 + 120;
  fill(xd, y0, xd + wall_px - 1, y1, kOcc);
  const int door_y0 = y0 + 60, door_y1 = door_y0 + 17;
  if (doorway) fill(xd, door_y0, xd + wall_px - 1, door_y1, kFree);
  plan.doorway_centre = g.cellCentre(xd + wall_px / 2, (door_y0 + door_y1) / 2);
  auto inside = [&](int bx0, int by0, int bx1, int by1, std::vector<Vec2>& out) {
    for (int iy = by0 + 1; iy < by1; ++iy) {
      for (int ix = bx0 + 1; ix < bx1; ++ix) out.push_back(g.cellCentre(ix, iy));
    }
  };
  // A filled box (0.6 x 0.4 m) in the left room, an unknown box (0.5 x 0.5 m) in the right.
  fill(x0 + 40, y0 + 90, x0 + 51, y0 + 97, kOcc);
  inside(x0 + 40, y0 + 90, x0 + 51, y0 + 97, plan.box_points);
  fill(x0 + 150, y0 + 100, x0 + 159, y0 + 109, kUnknown);
  inside(x0 + 150, y0 + 100, x0 + 159, y0 + 109, plan.unknown_box_points);
  // A pillar of radius 0.15 m at (2.5, 2.0) m.
  const Vec2 pillar(2.5, 2.0);
  for (int iy = 0; iy < g.height; ++iy) {
    for (int ix = 0; ix < g.width; ++ix) {
      const double d = (g.cellCentre(ix, iy) - pillar).norm();
      if (d <= 0.15) g.at(ix, iy) = kOcc;
      if (d <= 0.08) plan.pillar_points.push_back(g.cellCentre(ix, iy));
    }
  }
  return plan;
}

}  // namespace sonar_nn::test
