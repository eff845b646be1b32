// Helpers shared by the tests: scratch directories and small plants.
#pragma once

#include <filesystem>
#include <random>
#include <string>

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

}  // namespace sonar_nn::test
