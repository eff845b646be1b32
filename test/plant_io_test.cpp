#include <gtest/gtest.h>

#include <fstream>

#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/world/plant_io.h"
#include "sonar_nn_mapping/world/presets.h"
#include "test_util.h"

namespace sonar_nn {
namespace {

void expectSamePlant(const Plant& a, const Plant& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.description, b.description);
  ASSERT_EQ(a.walls.size(), b.walls.size());
  for (size_t i = 0; i < a.walls.size(); ++i) {
    EXPECT_EQ(a.walls[i].a, b.walls[i].a);
    EXPECT_EQ(a.walls[i].b, b.walls[i].b);
    EXPECT_EQ(a.walls[i].surface.roughness, b.walls[i].surface.roughness);
  }
  ASSERT_EQ(a.cylinders.size(), b.cylinders.size());
  for (size_t i = 0; i < a.cylinders.size(); ++i) {
    EXPECT_EQ(a.cylinders[i].centre, b.cylinders[i].centre);
    EXPECT_EQ(a.cylinders[i].radius_m, b.cylinders[i].radius_m);
    EXPECT_EQ(a.cylinders[i].surface.roughness, b.cylinders[i].surface.roughness);
  }
  ASSERT_EQ(a.polygons.size(), b.polygons.size());
  for (size_t i = 0; i < a.polygons.size(); ++i) {
    EXPECT_EQ(a.polygons[i].vertices, b.polygons[i].vertices);
    EXPECT_EQ(a.polygons[i].surface.roughness, b.polygons[i].surface.roughness);
  }
  ASSERT_EQ(a.doorways.size(), b.doorways.size());
  for (size_t i = 0; i < a.doorways.size(); ++i) {
    EXPECT_EQ(a.doorways[i].name, b.doorways[i].name);
    EXPECT_EQ(a.doorways[i].a, b.doorways[i].a);
    EXPECT_EQ(a.doorways[i].b, b.doorways[i].b);
  }
  ASSERT_EQ(a.start.has_value(), b.start.has_value());
  if (a.start) {
    EXPECT_EQ(a.start->x, b.start->x);
    EXPECT_EQ(a.start->y, b.start->y);
    EXPECT_EQ(a.start->phi, b.start->phi);
  }
  EXPECT_EQ(a.waypoints, b.waypoints);
}

TEST(PlantIo, RoundTripIsExactForPresetsAndRandomPlants) {
  std::vector<Plant> plants;
  for (const auto& p : listPresets()) plants.push_back(makePreset(p.name));
  plants.push_back(makeRandomPlant(7, SurfaceMix::kMixed));  // non-round roughness values
  EXPECT_FALSE(plants.back().doorways.empty());
  for (const auto& plant : plants) {
    SCOPED_TRACE(plant.name);
    expectSamePlant(plant, parsePlantYaml(plantToYaml(plant), "roundtrip.yaml"));
  }
}

TEST(PlantIo, ReadsHandWrittenFormat) {
  const std::string yaml = R"(
name: demo
walls:
  - {from: [0, 0], to: [3, 0], surface: smooth}
  - {points: [[3, 0], [3, 2], [0, 2], [0, 0]], surface: 0.25}
cylinders:
  - {centre: [1, 1], radius: 0.2, surface: rough}
polygons:
  - {points: [[2, 1], [2.5, 1], [2.5, 1.5], [2, 1]]}
start: [0.5, 0.5, 1.57]
)";
  const Plant p = parsePlantYaml(yaml, "demo.yaml");
  EXPECT_EQ(p.name, "demo");
  ASSERT_EQ(p.walls.size(), 4u);
  EXPECT_DOUBLE_EQ(p.walls[2].surface.roughness, 0.25);
  EXPECT_EQ(p.walls[3].b, Vec2(0, 0));
  ASSERT_EQ(p.cylinders.size(), 1u);
  EXPECT_DOUBLE_EQ(p.cylinders[0].surface.roughness, 1.0);
  ASSERT_EQ(p.polygons.size(), 1u);
  EXPECT_EQ(p.polygons[0].vertices.size(), 3u);  // closing point dropped
  EXPECT_DOUBLE_EQ(p.start->phi, 1.57);
}

// Each malformed input must fail with a message naming the file, the line and the field.
struct BadCase {
  const char* yaml;
  const char* expected_fragment;
};

TEST(PlantIo, MalformedInputNamesFileLineAndField) {
  const BadCase cases[] = {
      {"name: x\nwalls:\n  - {from: [0, 0], to: [1, 0], colour: red}\n", "bad.yaml:3: walls[0]: unknown key 'colour'"},
      {"name: x\nwallz: []\n", "bad.yaml:2: unknown key 'wallz'"},
      {"name: x\nwalls:\n  - {from: [0, 0], to: [1, 0]}\n  - {from: [2, 2], to: [2, 2]}\n",
       "bad.yaml:4: walls[1]: zero-length wall"},
      {"name: x\nwalls:\n  - {from: [0, zero], to: [1, 0]}\n", "bad.yaml:3: walls[0].from[1]: 'zero' is not a number"},
      {"name: x\npolygons:\n  - {points: [[0, 0], [1, 0], [1, 1]]}\n", "bad.yaml:3: polygons[0].points: open polygon"},
      {"name: x\nwalls:\n  - {from: [0, 0], to: [1, 0], surface: glossy}\n",
       "bad.yaml:3: walls[0].surface: 'glossy' is not a surface"},
      {"name: x\ncylinders:\n  - {centre: [0, 0], radius: -1}\n", "bad.yaml:3: cylinders[0].radius: must be > 0"},
      {"name: x\nwalls:\n  - {from: [0, 0]}\n", "bad.yaml:3: walls[0]: missing required key 'to'"},
      {"name: x\nwalls: [\n", "bad.yaml"},
      {"name: x\nwalls:\n  - {from: [0, 0], to: [1, 0]}\ndoorways:\n  - {name: d, from: [0, 0]}\n",
       "bad.yaml:5: doorways[0]: missing required key 'to'"},
      {"name: x\nwalls:\n  - {from: [0, 0], to: [1, 0]}\ndoorways:\n  - {from: [0, 0], to: [0, 0]}\n",
       "bad.yaml:5: doorways[0]: zero-width doorway"},
      {"name: x\nwalls:\n  - {from: [0, 0], to: [1, 0]}\ndoorways:\n  - {name: d, from: [0, 0], to: [1, 0]}\n  - {name: d, from: [0, 1], to: [1, 1]}\n",
       "bad.yaml:6: doorways[1].name: 'd' names two doorways"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.yaml);
    try {
      parsePlantYaml(c.yaml, "bad.yaml");
      ADD_FAILURE() << "accepted a malformed plant";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expected_fragment), std::string::npos) << e.what();
    }
  }
}

TEST(PlantIo, MissingFileIsAnInputError) {
  try {
    loadPlant("/nonexistent/plant.yaml");
    FAIL() << "loaded a missing file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/plant.yaml: no such file"), std::string::npos);
  }
}

TEST(PlantIo, SurfaceParsing) {
  EXPECT_EQ(parseSurface("smooth", "s").roughness, 0.0);
  EXPECT_EQ(parseSurface("rough", "s").roughness, 1.0);
  EXPECT_EQ(parseSurface("0.3", "s").roughness, 0.3);
  EXPECT_THROW(parseSurface("1.5", "s"), InputError);
  EXPECT_THROW(parseSurface("0.3x", "s"), InputError);
}

}  // namespace
}  // namespace sonar_nn
