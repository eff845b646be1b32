#include <gtest/gtest.h>

#include <cmath>

#include "sonar_nn_mapping/sensor/sonar_model.h"
#include "sonar_nn_mapping/world/presets.h"

namespace sonar_nn {
namespace {

constexpr double kDeg = M_PI / 180.0;

BeamModel beam() {
  BeamModel b;  // the documented defaults: plane 12.5, corner 25, edge 7 degrees
  b.side_lobe_max_range_m = 0.6;
  return b;
}

RangeModel range() {
  RangeModel r;
  r.max_m = 6.0;
  r.noise_sd_m = 0.0;
  r.noise_fraction = 0.0;
  return r;
}

Plant singleWall(double roughness) {
  Plant p;
  p.walls.push_back(Wall{Vec2(-5, 0), Vec2(5, 0), Surface{roughness}});
  return p;
}

TEST(SonarModel, PlaneGivesPerpendicularDistanceInsideVisibility) {
  // Eq. 1: sensor at (0.3, 1.7), wall y = 0 (p_R = 0, p_theta = -90 deg): r = 1.7.
  const SonarModel m(singleWall(0.0), beam(), range());
  for (double off : {0.0, 5.0, 12.0, -12.0}) {
    const SonarEcho e = m.idealEcho(Vec2(0.3, 1.7), (-90.0 + off) * kDeg);
    EXPECT_EQ(e.source, EchoSource::kPlane) << off;
    EXPECT_NEAR(e.range_m, 1.7, 1e-12) << "a Region of Constant Depth: the same value over the visibility angle";
  }
  // Outside the visibility angle a smooth wall mirrors the burst away: no echo.
  EXPECT_FALSE(m.idealEcho(Vec2(0.3, 1.7), (-90.0 + 14.0) * kDeg).hasEcho());
  EXPECT_FALSE(m.idealEcho(Vec2(0.3, 1.7), (-90.0 + 40.0) * kDeg).hasEcho());
}

TEST(SonarModel, SideLobesReturnOnlyAtShortRange) {
  const SonarModel m(singleWall(0.0), beam(), range());
  const SonarEcho near = m.idealEcho(Vec2(0.0, 0.5), (-90.0 + 25.0) * kDeg);
  EXPECT_EQ(near.source, EchoSource::kSideLobe);
  EXPECT_NEAR(near.range_m, 0.5, 1e-12);
  EXPECT_FALSE(m.idealEcho(Vec2(0.0, 1.0), (-90.0 + 25.0) * kDeg).hasEcho());
}

TEST(SonarModel, CornerEchoesWhereTheAdjoiningPlanesGiveNone) {
  Plant p;  // a concave corner at the origin, walls along +x and +y
  p.walls.push_back(Wall{Vec2(0, 0), Vec2(4, 0), Surface{0.0}});
  p.walls.push_back(Wall{Vec2(0, 0), Vec2(0, 4), Surface{0.0}});
  const SonarModel m(p, beam(), range());
  const Vec2 s(1.5, 1.2);
  const double bearing = std::atan2(-1.2, -1.5);  // towards the corner: 38.7 deg off both normals
  for (double off : {0.0, 10.0, -20.0}) {
    const SonarEcho e = m.idealEcho(s, bearing + off * kDeg);
    EXPECT_EQ(e.source, EchoSource::kCorner) << off;
    EXPECT_NEAR(e.range_m, std::hypot(1.5, 1.2), 1e-12);  // Eq. 2
  }
  // Beyond the corner visibility angle (25 deg) and away from both normals: nothing.
  EXPECT_NE(m.idealEcho(s, bearing + 27.0 * kDeg).source, EchoSource::kCorner);
}

TEST(SonarModel, ConvexEdgeIsSeenOnlyNearTheAxisAndFromItsWedge) {
  Plant p;  // a free wall end at (0, 0): an edge visible all round
  p.walls.push_back(Wall{Vec2(0, 0), Vec2(-3, 0), Surface{0.0}});
  const SonarModel m(p, beam(), range());
  const Vec2 s(2.0, 0.8);
  const double bearing = std::atan2(-0.8, -2.0);
  const SonarEcho e = m.idealEcho(s, bearing + 5.0 * kDeg);
  EXPECT_EQ(e.source, EchoSource::kEdge);
  EXPECT_NEAR(e.range_m, std::hypot(2.0, 0.8), 1e-12);
  EXPECT_FALSE(m.idealEcho(s, bearing + 9.0 * kDeg).hasEcho());
}

TEST(SonarModel, CylinderSeenFromAllSides) {
  Plant p;
  p.cylinders.push_back(Cylinder{Vec2(1.0, -2.0), 0.4, Surface{0.0}});
  const SonarModel m(p, beam(), range());
  for (int k = 0; k < 12; ++k) {
    const double a = k * 30.0 * kDeg;
    const Vec2 s = Vec2(1.0, -2.0) + 2.5 * Vec2(std::cos(a), std::sin(a));
    const SonarEcho e = m.idealEcho(s, a + M_PI + 8.0 * kDeg);
    EXPECT_EQ(e.source, EchoSource::kCylinder) << k;
    EXPECT_NEAR(e.range_m, 2.5 - 0.4, 1e-12) << k;  // Eq. 3
  }
}

TEST(SonarModel, NearerSurfacesOccludeFartherOnes) {
  Plant p = singleWall(0.0);
  p.cylinders.push_back(Cylinder{Vec2(0.0, 1.0), 0.3, Surface{0.0}});
  const SonarModel m(p, beam(), range());
  // Straight down at the wall through the cylinder: the cylinder answers first.
  const SonarEcho e = m.idealEcho(Vec2(0.0, 2.5), -90.0 * kDeg);
  EXPECT_EQ(e.source, EchoSource::kCylinder);
  EXPECT_NEAR(e.range_m, 1.2, 1e-12);
  // A wall hidden behind another wall gives no echo of its own.
  Plant two = singleWall(0.0);
  two.walls.push_back(Wall{Vec2(-1, 1), Vec2(1, 1), Surface{0.0}});
  const SonarModel m2(two, beam(), range());
  EXPECT_NEAR(m2.idealEcho(Vec2(0.0, 2.0), -90.0 * kDeg).range_m, 1.0, 1e-12);
}

TEST(SonarModel, SmoothCornerBouncesGiveReadingsLongerThanTheTruth) {
  // A closed smooth room; aim at a wall at 45 degrees incidence near a corner: the burst
  // is mirrored into the corner and comes back along the path (a retro-reflection).
  const Plant room = makePreset("plant2");
  const SonarModel m(room, beam(), range());
  int longer = 0, total = 0;
  for (double x = 1.0; x <= 3.5; x += 0.25) {
    const Vec2 s(x, 1.0);
    const double axis = -45.0 * kDeg;
    const double truth = m.axisDistance(s, axis);
    const SonarEcho e = m.idealEcho(s, axis);
    ++total;
    if (!e.hasEcho() || e.range_m > 1.2 * truth) ++longer;
    if (e.source == EchoSource::kMultipath) {
      EXPECT_GT(e.range_m, truth);
    }
  }
  EXPECT_GE(longer, total * 0.6) << longer << " of " << total;
}

TEST(SonarModel, RoughWallReturnsNearestPointInTheBeam) {
  const SonarModel m(singleWall(1.0), beam(), range());
  const Vec2 s(0.0, 1.0);
  const double axis = (-90.0 + 45.0) * kDeg;  // 45 degrees incidence: a smooth wall is silent
  const SonarEcho e = m.idealEcho(s, axis);
  EXPECT_EQ(e.source, EchoSource::kDiffuse);
  // The nearest point of the wall in a 12.5 degree half-angle lobe is 32.5 deg off normal.
  EXPECT_NEAR(e.range_m, 1.0 / std::cos(32.5 * kDeg), 0.01);
  EXPECT_LT(e.range_m, m.axisDistance(s, axis));
  EXPECT_FALSE(SonarModel(singleWall(0.0), beam(), range()).idealEcho(s, axis).hasEcho());
}

TEST(SonarModel, NoiseAndClampingOfReadings) {
  RangeModel r = range();
  r.noise_sd_m = 0.01;
  const SonarModel m(singleWall(0.0), beam(), r);
  std::mt19937_64 rng(3);
  double sum = 0, sum2 = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const double v = m.reading(Vec2(0, 2.0), -90.0 * kDeg, rng);
    sum += v;
    sum2 += v * v;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 2.0, 0.002);
  EXPECT_NEAR(sd, 0.01, 0.002);
  EXPECT_DOUBLE_EQ(m.reading(Vec2(0, 2.0), 0.0, rng), r.max_m) << "no echo reads as max range";
  EXPECT_DOUBLE_EQ(m.reading(Vec2(0, 0.05), -90.0 * kDeg, rng), r.min_m) << "blanking";
}

}  // namespace
}  // namespace sonar_nn
