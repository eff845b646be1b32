#include <gtest/gtest.h>

#include "sonar_nn_mapping/eval/map_score.h"
#include "sonar_nn_mapping/io/map_server.h"
#include "sonar_nn_mapping/world/presets.h"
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

// The truth as a map: occupied 1, free 0, outside 0.5.
Raster<double> truthMap(const TruthGrid& truth) {
  return truth.transformed<double>([](TruthCell c) { return c == TruthCell::kOcc ? 1.0 : c == TruthCell::kFree ? 0.0 : 0.5; });
}

// Paints the cells within `half_width_m` of the segment [a, b] with p.
void paint(Raster<double>& map, const Vec2& a, const Vec2& b, double half_width_m, double p) {
  for (int iy = 0; iy < map.height; ++iy)
    for (int ix = 0; ix < map.width; ++ix)
      if (distanceToSegment(map.cellCentre(ix, iy), a, b) <= half_width_m) map.at(ix, iy) = p;
}

constexpr double kB21Radius_m = 0.265;

// Every doorway the presets and random plants name is an opening in their walls that the
// B21 can cross on the exact map; a wall drawn across it, or unknown cells in it, close it.
TEST(Doorways, EveryNamedDoorwayIsPassableOnTheTruthAndClosedByAWallOrUnknownCells) {
  std::vector<Plant> plants;
  for (const auto& info : listPresets()) plants.push_back(makePreset(info.name));
  for (std::uint64_t seed = 0; seed < 12; ++seed) plants.push_back(makeRandomPlant(seed, SurfaceMix::kMixed));
  size_t doorways = 0, random_doorways = 0;
  for (const Plant& plant : plants) {
    SCOPED_TRACE(plant.name);
    const Raster<double> map = truthMap(rasteriseTruth(plant, RasterOptions{0.05, 0.5}));
    const std::vector<DoorwayScore> scored = scoreDoorways(map, plant, kB21Radius_m, kMapFreeThreshold);
    for (const DoorwayScore& d : scored) EXPECT_TRUE(d.passable) << d.name << ", " << d.width_m << " m";
    EXPECT_EQ(scored.size(), plant.doorways.size()) << "every named doorway is wider than the B21";
    doorways += scored.size();
    if (plant.name.rfind("random", 0) == 0) random_doorways += scored.size();
    for (const Doorway& d : plant.doorways) {
      Raster<double> walled = map;
      paint(walled, d.a, d.b, 0.03, 1.0);  // a thin wall across the opening
      EXPECT_FALSE(doorwayPassable(walled, d, kB21Radius_m, kMapFreeThreshold)) << d.name;
      Raster<double> unknown = map;
      paint(unknown, d.a, d.b, 0.1, 0.5);  // a band the map knows nothing of
      EXPECT_FALSE(doorwayPassable(unknown, d, kB21Radius_m, kMapFreeThreshold)) << d.name;
      // Jambs grown along the doorway's line: an opening a little narrower than the footprint
      // is closed, one 10 cm wider is open.
      const Vec2 along = (d.b - d.a) / d.width();
      for (const auto& [opening, open] : {std::pair<double, bool>{2 * kB21Radius_m - 0.05, false}, {2 * kB21Radius_m + 0.1, true}}) {
        const double jamb = (d.width() - opening) / 2;
        if (jamb <= 0.0) continue;
        Raster<double> narrowed = map;
        paint(narrowed, d.a, d.a + along * jamb, 0.03, 1.0);
        paint(narrowed, d.b, d.b - along * jamb, 0.03, 1.0);
        EXPECT_EQ(doorwayPassable(narrowed, d, kB21Radius_m, kMapFreeThreshold), open) << d.name << ", opening " << opening << " m";
      }
    }
  }
  std::printf("[ figures  ] %zu doorways checked, %zu of them in random plants\n", doorways, random_doorways);
  EXPECT_GT(random_doorways, 20u);
  EXPECT_GT(doorways, random_doorways + 8);
}

TEST(Doorways, ShareIsNaNWithoutDoorways) {
  EXPECT_TRUE(std::isnan(passableShare({})));
  EXPECT_DOUBLE_EQ(passableShare({DoorwayScore{"a", 1.0, true}, DoorwayScore{"b", 1.0, false}}), 0.5);
}

// The trajectory error, raw and after the best rigid fit: a path turned and shifted as a whole
// is off by metres but has no shape error, and the fit finds the turn; noise on top of it stays
// as shape error.
TEST(TrajectoryError, AlignedErrorIsTheShapeErrorLeftAfterTheBestTurnAndShift) {
  std::vector<TimedPose> truth, turned, bent;
  const double turn = 3.0 * M_PI / 180.0, c = std::cos(turn), s = std::sin(turn);
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.1 * k, a = 0.05 * k;
    const Pose2 p{4.0 * std::cos(a), 2.0 * std::sin(a), a + M_PI / 2.0};
    truth.push_back({t, p});
    // The estimate: the truth turned by -3 degrees about (1, 1) and shifted by (0.3, -0.2).
    const double dx = p.x - 1.0, dy = p.y - 1.0;
    const Pose2 q{1.0 + c * dx + s * dy + 0.3, 1.0 - s * dx + c * dy - 0.2, p.phi - turn};
    turned.push_back({t, q});
    const double wobble = (k % 2 == 0 ? 1.0 : -1.0) * 0.05;  // 5 cm either side, alternately
    bent.push_back({t, Pose2{q.x + wobble, q.y, q.phi}});
  }
  const TrajectoryError e = trajectoryError(turned, truth);
  EXPECT_EQ(e.poses, truth.size());
  EXPECT_GT(e.rms_position_m, 0.3);
  EXPECT_LT(e.rms_position_aligned_m, 1e-9);
  EXPECT_NEAR(e.alignment_turn_deg, 3.0, 1e-9);
  EXPECT_NEAR(e.rms_heading_deg, 3.0, 1e-9);
  const TrajectoryError w = trajectoryError(bent, truth);
  EXPECT_NEAR(w.rms_position_aligned_m, 0.05, 0.002);
  EXPECT_NEAR(w.alignment_turn_deg, 3.0, 0.05);
  const TrajectoryError self = trajectoryError(truth, truth);
  EXPECT_LT(self.rms_position_m, 1e-12);
  EXPECT_LT(self.rms_position_aligned_m, 1e-12);
  EXPECT_NEAR(self.alignment_turn_deg, 0.0, 1e-9);
}

}  // namespace
}  // namespace sonar_nn
