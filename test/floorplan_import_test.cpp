#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <random>

#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/io/map_server.h"
#include "sonar_nn_mapping/world/floorplan_import.h"
#include "sonar_nn_mapping/world/ground_truth.h"
#include "sonar_nn_mapping/world/presets.h"
#include "test_util.h"

namespace sonar_nn {
namespace {

LoadedMap writeAndLoad(const TruthGrid& truth, const std::string& dir) {
  MapServerMeta meta;
  meta.resolution_m = truth.resolution_m;
  meta.origin = truth.origin;
  writeMapServer(dir + "/map.yaml", truthToGrey(truth), meta);
  return loadMapServer(dir + "/map.yaml");
}

double distanceToWalls(const Vec2& p, const std::vector<Wall>& walls) {
  double d = 1e9;
  for (const auto& w : walls) d = std::min(d, distanceToSegment(p, w.a, w.b));
  return d;
}

TEST(FloorplanImport, RoundTripPutsWallsWithinOneCell) {
  for (const char* name : {"plant2", "corridor2", "plant1"}) {
    SCOPED_TRACE(name);
    const Plant original = makePreset(name);
    const double res = 0.05;
    const TruthGrid truth = rasteriseTruth(original, RasterOptions{res, 0.5});
    const Plant imported = importFloorplan(writeAndLoad(truth, test::scratchDir("fp")), Surface{}, name);
    ASSERT_FALSE(imported.walls.empty());
    const auto reference = original.allSegments();
    // Every imported wall lies within one cell of an original surface ...
    for (const auto& w : imported.allSegments()) {
      for (double t = 0.0; t <= 1.0; t += 0.05) {
        const Vec2 p = w.a + t * (w.b - w.a);
        double d = distanceToWalls(p, reference);
        for (const auto& c : original.cylinders) d = std::min(d, std::abs((p - c.centre).norm() - c.radius_m));
        EXPECT_LE(d, res) << "imported point " << p.transpose();
      }
    }
    // ... and the original walls are covered by imported ones.
    int covered = 0, total = 0;
    for (const auto& w : original.walls) {
      for (double t = 0.0; t <= 1.0; t += 0.02) {
        ++total;
        covered += distanceToWalls(w.a + t * (w.b - w.a), imported.walls) <= res;
      }
    }
    EXPECT_GE(covered, 0.97 * total);
    // The imported plant is closed again.
    EXPECT_GT(analyseInterior(rasteriseTruth(imported), imported).free_cells, 0u);
  }
}

TEST(FloorplanImport, SpeckleAndGapsDoNotMultiplyWalls) {
  const Plant original = makePreset("plant2");
  const TruthGrid clean = rasteriseTruth(original, RasterOptions{0.05, 0.5});
  TruthGrid noisy = clean;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int speckles = 0, holes = 0;
  for (auto& c : noisy.cells) {
    if (c == TruthCell::kFree && u(rng) < 0.01) {
      c = TruthCell::kOcc;  // isolated false returns, as in a scanned map
      ++speckles;
    } else if (c == TruthCell::kOcc && u(rng) < 0.05) {
      c = TruthCell::kFree;  // single-pixel gaps in walls
      ++holes;
    }
  }
  ASSERT_GT(speckles, 50);
  ASSERT_GT(holes, 10);
  const size_t clean_walls = importFloorplan(writeAndLoad(clean, test::scratchDir("fpc")), Surface{}, "c").walls.size();
  const size_t noisy_walls = importFloorplan(writeAndLoad(noisy, test::scratchDir("fpn")), Surface{}, "n").walls.size();
  std::printf("[ figures  ] plant2 raster import: %zu walls clean, %zu with %d speckles and %d wall holes\n", clean_walls,
              noisy_walls, speckles, holes);
  // Stated bar: the noisy import has at most 1.5 times the clean import's walls.
  EXPECT_LE(noisy_walls, 1.5 * clean_walls) << "clean " << clean_walls << ", noisy " << noisy_walls;
  EXPECT_GE(noisy_walls, clean_walls / 2);
}

TEST(FloorplanImport, ThickWallsAndFilledObstaclesBecomeSolid) {
  for (const int wall_px : {1, 3, 6}) {
    SCOPED_TRACE("walls " + std::to_string(wall_px) + " px");
    const test::DrawnPlan plan = test::drawTwoRoomPlan(wall_px);
    const std::string dir = test::scratchDir("thick");
    MapServerMeta meta;
    meta.resolution_m = plan.grey.resolution_m;
    meta.origin = plan.grey.origin;
    writeMapServer(dir + "/plan.yaml", plan.grey, meta);
    Plant imported = importFloorplanFile(dir + "/plan.yaml", Surface{});
    imported.start = Pose2{1.0, 1.0, 0.0};
    // What --check asks: closed, one connected interior holding the start.
    EXPECT_NO_THROW(checkClosedAndConnected(imported, "imported"));
    const TruthGrid truth = rasteriseTruth(imported);
    const InteriorReport interior = analyseInterior(truth, imported);
    EXPECT_EQ(interior.components, 1u);
    auto cellAt = [&](const Vec2& p) { return truth.at(truth.xToIndex(p.x()), truth.yToIndex(p.y())); };
    // No cell inside a wall or an obstacle is free.
    const auto& g = plan.grey;
    size_t wall_cells = 0, wall_cells_free = 0;
    for (int iy = 0; iy < g.height; ++iy) {
      for (int ix = 0; ix < g.width; ++ix) {
        if (g.at(ix, iy) != 0) continue;
        const Vec2 p = g.cellCentre(ix, iy);
        if (!truth.contains(truth.xToIndex(p.x()), truth.yToIndex(p.y()))) continue;
        ++wall_cells;
        wall_cells_free += cellAt(p) == TruthCell::kFree;
      }
    }
    EXPECT_EQ(wall_cells_free, 0u) << "of " << wall_cells << " occupied plan pixels";
    for (const auto* points : {&plan.box_points, &plan.unknown_box_points, &plan.pillar_points}) {
      for (const auto& p : *points) EXPECT_NE(cellAt(p), TruthCell::kFree) << "obstacle point " << p.transpose();
    }
    // The open space is still open: free plan pixels two cells away from anything else stay free.
    size_t open = 0, open_lost = 0;
    for (int iy = 2; iy < g.height - 2; ++iy) {
      for (int ix = 2; ix < g.width - 2; ++ix) {
        bool clear = true;
        for (int dy = -2; dy <= 2 && clear; ++dy) {
          for (int dx = -2; dx <= 2 && clear; ++dx) clear = g.at(ix + dx, iy + dy) == 254;
        }
        if (!clear) continue;
        ++open;
        open_lost += cellAt(g.cellCentre(ix, iy)) != TruthCell::kFree;
      }
    }
    EXPECT_EQ(open_lost, 0u) << "of " << open << " open plan pixels";
    EXPECT_EQ(cellAt(plan.doorway_centre), TruthCell::kFree) << "the doorway is closed";
    // The obstacles are solid polygons; thick walls carry a solid region.
    EXPECT_GE(imported.polygons.size(), 3u);
    if (wall_px > 1) {
      EXPECT_GE(imported.solids.size(), 1u);
    }
    std::printf("[ figures  ] %d px walls: %zu walls, %zu polygons, %zu solid regions, %zu interior cells\n", wall_px,
                imported.walls.size(), imported.polygons.size(), imported.solids.size(), interior.free_cells);
  }
}

TEST(FloorplanImport, HonoursNegateAndThresholds) {
  const std::string dir = test::scratchDir("neg");
  Raster<std::uint8_t> grey;
  grey.width = 4;
  grey.height = 2;
  grey.cells = {0, 100, 200, 255, 255, 255, 255, 255};  // bottom row first
  MapServerMeta meta;
  meta.negate = true;
  meta.occupied_thresh = 0.7;
  meta.free_thresh = 0.3;
  writeMapServer(dir + "/m.yaml", grey, meta);
  const LoadedMap m = loadMapServer(dir + "/m.yaml");
  // Negated: p = value / 255.
  EXPECT_EQ(m.cells.at(0, 0), MapCell::kFree);       // p = 0
  EXPECT_EQ(m.cells.at(1, 0), MapCell::kUnknown);    // p = 0.39
  EXPECT_EQ(m.cells.at(2, 0), MapCell::kOccupied);   // p = 0.78
  EXPECT_EQ(m.cells.at(3, 1), MapCell::kOccupied);
}

TEST(FloorplanImport, BadMapFilesNameTheProblem) {
  const std::string dir = test::scratchDir("badmap");
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  write("broken.pgm", "P5\n10 10\n255\nxx");  // truncated image data
  const struct {
    std::string yaml;
    std::string fragment;
  } cases[] = {
      {write("a.yaml", "resolution: 0.05\norigin: [0, 0, 0]\n"), "missing required field 'image'"},
      {write("b.yaml", "image: none.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"), "none.pgm: no such file"},
      {write("c.yaml", "image: broken.pgm\nresolution: fine\norigin: [0, 0, 0]\n"), "resolution: 'fine' is not a number"},
      {write("d.yaml", "image: broken.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"), "not a readable PGM or PNG image"},
      {write("e.yaml", "image: broken.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nfree_thresh: 0.9\n"),
       "free_thresh and occupied_thresh"},
      {dir + "/missing.yaml", "missing.yaml: no such file"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.yaml);
    try {
      loadMapServer(c.yaml);
      ADD_FAILURE() << "accepted a bad map";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.fragment), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace sonar_nn
