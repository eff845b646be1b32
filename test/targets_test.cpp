#include <gtest/gtest.h>

#include <cmath>

#include "sonar_nn_mapping/world/ground_truth.h"
#include "sonar_nn_mapping/world/targets.h"
#include "test_util.h"

namespace sonar_nn {
namespace {

Vec2 probeInWedge(const PointTarget& t, double distance_m) {
  const double bisector = t.wedge_start_rad + t.wedge_width_rad / 2.0;
  return t.position + distance_m * Vec2(std::cos(bisector), std::sin(bisector));
}

TEST(Targets, LShapedRoomHasFiveConcaveCornersAndOneConvexEdgeInside) {
  const Plant room = test::lShapedRoom();
  const TruthGrid truth = rasteriseTruth(room, RasterOptions{0.02, 0.5});
  const auto targets = derivePointTargets(room);
  // Every junction of two walls gives two wedges: one inside, one outside.
  ASSERT_EQ(targets.size(), 12u);
  int inside_corners = 0, inside_edges = 0;
  for (const auto& t : targets) {
    const Vec2 probe = probeInWedge(t, 0.1);
    const TruthCell cell = truth.at(truth.xToIndex(probe.x()), truth.yToIndex(probe.y()));
    if (cell != TruthCell::kFree) continue;  // the outside wedge
    if (t.kind == PointTarget::Kind::kCorner) {
      ++inside_corners;
      EXPECT_NEAR(t.wedge_width_rad, M_PI / 2, 1e-9);
    } else {
      ++inside_edges;
      EXPECT_EQ(t.position, Vec2(2, 2)) << "the reflex vertex is the only convex edge";
      EXPECT_NEAR(t.wedge_width_rad, 3 * M_PI / 2, 1e-9);
    }
  }
  EXPECT_EQ(inside_corners, 5);
  EXPECT_EQ(inside_edges, 1);
}

TEST(Targets, VisibilityFollowsTheWedge) {
  const Plant room = test::lShapedRoom();
  for (const auto& t : derivePointTargets(room)) {
    if (t.position != Vec2(0, 0)) continue;
    // The room's corner at the origin is seen from inside the room, not from outside.
    if (t.kind == PointTarget::Kind::kCorner) {
      EXPECT_TRUE(t.visibleFrom(Vec2(1, 1)));
      EXPECT_FALSE(t.visibleFrom(Vec2(-1, -1)));
    } else {
      EXPECT_FALSE(t.visibleFrom(Vec2(1, 1)));
      EXPECT_TRUE(t.visibleFrom(Vec2(-1, 1)));
    }
  }
}

TEST(Targets, TJunctionGivesTwoCornersAndAFreeWallEndAnEdge) {
  Plant p;
  // A long wall with a partition ending on its middle, and a free-standing stub.
  p.walls.push_back(Wall{Vec2(0, 0), Vec2(4, 0), Surface{}});
  p.walls.push_back(Wall{Vec2(2, 0), Vec2(2, 2), Surface{}});
  const auto targets = derivePointTargets(p);
  int corners_at_t = 0, edges_at_free_end = 0, flat = 0;
  for (const auto& t : targets) {
    if (t.position == Vec2(2, 0) && t.kind == PointTarget::Kind::kCorner) ++corners_at_t;
    if (t.position == Vec2(2, 0) && t.kind == PointTarget::Kind::kEdge) ++flat;
    if (t.position == Vec2(2, 2) && t.kind == PointTarget::Kind::kEdge) {
      ++edges_at_free_end;
      EXPECT_NEAR(t.wedge_width_rad, 2 * M_PI, 1e-12);
    }
  }
  EXPECT_EQ(corners_at_t, 2);
  EXPECT_EQ(flat, 0) << "the 180-degree side of a T is a plane, not an edge";
  EXPECT_EQ(edges_at_free_end, 1);
}

TEST(Targets, CollinearJunctionIsNoTarget) {
  Plant p;
  p.walls.push_back(Wall{Vec2(0, 0), Vec2(1, 0), Surface{}});
  p.walls.push_back(Wall{Vec2(1, 0), Vec2(2, 0), Surface{}});
  for (const auto& t : derivePointTargets(p)) EXPECT_NE(t.position, Vec2(1, 0));
}

}  // namespace
}  // namespace sonar_nn
