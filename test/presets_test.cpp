#include <gtest/gtest.h>

#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/world/ground_truth.h"
#include "sonar_nn_mapping/world/plant_io.h"
#include "sonar_nn_mapping/world/presets.h"
#include "sonar_nn_mapping/world/targets.h"

namespace sonar_nn {
namespace {

void expectClosedAndConnected(const Plant& plant) {
  SCOPED_TRACE(plant.name);
  const TruthGrid g = rasteriseTruth(plant);
  const InteriorReport r = analyseInterior(g, plant);
  EXPECT_GT(r.free_cells * 0.05 * 0.05, 5.0) << "interior area in m^2";
  EXPECT_EQ(r.components, 1u);
  EXPECT_TRUE(r.start_in_free);
  EXPECT_NO_THROW(checkClosedAndConnected(plant, plant.name));
}

TEST(Presets, AllPresetsAreClosedAndConnected) {
  const auto presets = listPresets();
  ASSERT_EQ(presets.size(), 5u);
  for (const auto& p : presets) expectClosedAndConnected(makePreset(p.name));
}

TEST(Presets, SurfacesMatchThePaper) {
  for (const auto& w : makePreset("plant2").walls) EXPECT_EQ(w.surface.roughness, Surface::kSmooth);
  for (const auto& w : makePreset("plant3").walls) EXPECT_EQ(w.surface.roughness, Surface::kRough);
  int smooth = 0, rough = 0;
  for (const auto& w : makePreset("corridor1").walls) (w.surface.roughness == 0.0 ? smooth : rough)++;
  EXPECT_GT(smooth, 0);
  EXPECT_GT(rough, 0);
  EXPECT_THROW(makePreset("plant9"), InputError);
}

TEST(RandomPlants, AreClosedConnectedAndDeterministic) {
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    for (SurfaceMix mix : {SurfaceMix::kSmooth, SurfaceMix::kRough, SurfaceMix::kMixed}) {
      const Plant a = makeRandomPlant(seed, mix);
      expectClosedAndConnected(a);
      EXPECT_EQ(plantToYaml(a), plantToYaml(makeRandomPlant(seed, mix)));
    }
  }
  EXPECT_NE(plantToYaml(makeRandomPlant(1, SurfaceMix::kSmooth)), plantToYaml(makeRandomPlant(2, SurfaceMix::kSmooth)));
}

TEST(RandomPlants, SurfaceMixIsHonoured) {
  for (const auto& w : makeRandomPlant(3, SurfaceMix::kRough).walls) EXPECT_EQ(w.surface.roughness, 1.0);
  int distinct_kinds = 0;
  bool seen_smooth = false, seen_rough = false, seen_between = false;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    for (const auto& w : makeRandomPlant(seed, SurfaceMix::kMixed).walls) {
      seen_smooth |= w.surface.roughness == 0.0;
      seen_rough |= w.surface.roughness == 1.0;
      seen_between |= w.surface.roughness > 0.0 && w.surface.roughness < 1.0;
    }
  }
  distinct_kinds = seen_smooth + seen_rough + seen_between;
  EXPECT_EQ(distinct_kinds, 3);
}

TEST(RandomPlants, HaveCornersEdgesAndObstacles) {
  size_t corners = 0, edges = 0, obstacles = 0;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    const Plant p = makeRandomPlant(seed, SurfaceMix::kSmooth);
    obstacles += p.cylinders.size() + p.polygons.size();
    for (const auto& t : derivePointTargets(p)) (t.kind == PointTarget::Kind::kCorner ? corners : edges)++;
  }
  EXPECT_GT(corners, 40u);
  EXPECT_GT(edges, 20u);  // door jambs and obstacle corners
  EXPECT_GT(obstacles, 5u);
}

TEST(MergeCollinearWalls, JoinsTouchingPiecesOnly) {
  const std::vector<Wall> walls{Wall{Vec2(0, 0), Vec2(1, 0), Surface{}}, Wall{Vec2(1, 0), Vec2(2, 0), Surface{}},
                                Wall{Vec2(3, 0), Vec2(4, 0), Surface{}}, Wall{Vec2(4, 0), Vec2(5, 0), Surface{1.0}}};
  const auto merged = mergeCollinearWalls(walls);
  ASSERT_EQ(merged.size(), 3u);
  EXPECT_NEAR(merged[0].length(), 2.0, 1e-12);
}

}  // namespace
}  // namespace sonar_nn
