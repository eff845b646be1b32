#include <gtest/gtest.h>

#include "sonar_nn_mapping/io/map_server.h"
#include "sonar_nn_mapping/world/ground_truth.h"
#include "test_util.h"

namespace sonar_nn {
namespace {

TEST(GroundTruth, WallsOccupyTheirCellsAndTheInteriorIsFree) {
  const Plant room = test::lShapedRoom();
  const double res = 0.05;
  const TruthGrid g = rasteriseTruth(room, RasterOptions{res, 0.5});
  int checked = 0;
  for (int iy = 0; iy < g.height; ++iy) {
    for (int ix = 0; ix < g.width; ++ix) {
      const Vec2 c = g.cellCentre(ix, iy);
      double d = 1e9;
      for (const auto& w : room.walls) d = std::min(d, distanceToSegment(c, w.a, w.b));
      const TruthCell cell = g.at(ix, iy);
      // A wall through a cell is within half a diagonal of its centre.
      if (d < 0.5 * res - 1e-9) {
        EXPECT_EQ(cell, TruthCell::kOcc) << "cell centre " << c.transpose();
      } else if (d > 0.75 * res) {
        const bool inside = (c.x() > 0 && c.x() < 4 && c.y() > 0 && c.y() < 2) ||
                            (c.x() > 0 && c.x() < 2 && c.y() > 0 && c.y() < 4);
        EXPECT_EQ(cell, inside ? TruthCell::kFree : TruthCell::kOut) << "cell centre " << c.transpose();
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(GroundTruth, ObstaclesAreOccupiedOutlinesWithUnknownInside) {
  Plant room = test::lShapedRoom();
  room.cylinders.push_back(Cylinder{Vec2(1.0, 1.0), 0.3, Surface{}});
  room.polygons.push_back(PolygonObstacle{{Vec2(2.82, 0.82), Vec2(3.42, 0.82), Vec2(3.42, 1.42), Vec2(2.82, 1.42)}, Surface{}});
  const TruthGrid g = rasteriseTruth(room, RasterOptions{0.05, 0.5});
  auto at = [&](double x, double y) { return g.at(g.xToIndex(x), g.yToIndex(y)); };
  EXPECT_EQ(at(1.0, 1.0), TruthCell::kOut);
  EXPECT_EQ(at(1.29, 1.01), TruthCell::kOcc);
  EXPECT_EQ(at(1.01, 0.71), TruthCell::kOcc);
  EXPECT_EQ(at(1.0, 1.45), TruthCell::kFree);
  EXPECT_EQ(at(3.1, 1.1), TruthCell::kOut);
  EXPECT_EQ(at(2.83, 1.11), TruthCell::kOcc);
  EXPECT_EQ(at(3.1, 1.6), TruthCell::kFree);
}

TEST(GroundTruth, OpenRoomIsNotClosed) {
  Plant open = test::lShapedRoom();
  open.walls.pop_back();  // remove the west wall
  const TruthGrid g = rasteriseTruth(open);
  EXPECT_EQ(analyseInterior(g, open).free_cells, 0u);
}

TEST(GroundTruth, TruthSurvivesMapServerRoundTrip) {
  const Plant room = test::lShapedRoom();
  const TruthGrid g = rasteriseTruth(room, RasterOptions{0.05, 0.5});
  const std::string dir = test::scratchDir("truth");
  MapServerMeta meta;
  meta.resolution_m = g.resolution_m;
  meta.origin = g.origin;
  writeMapServer(dir + "/truth.yaml", truthToGrey(g), meta);
  const TruthGrid back = loadTruth(dir + "/truth.yaml");
  ASSERT_EQ(back.width, g.width);
  ASSERT_EQ(back.height, g.height);
  EXPECT_NEAR(back.origin.x(), g.origin.x(), 1e-9);
  EXPECT_NEAR(back.origin.y(), g.origin.y(), 1e-9);
  EXPECT_TRUE(back.cells == g.cells);
}

}  // namespace
}  // namespace sonar_nn
