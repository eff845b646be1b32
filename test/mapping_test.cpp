#include <gtest/gtest.h>

#include <limits>

#include <mrpt/config/CConfigFileMemory.h>
#include <mrpt/io/CFileGZInputStream.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/maps/CMultiMetricMap.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationRange.h>
#include <mrpt/serialization/CArchive.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <tuple>

#include "cli.h"
#include "sonar_nn_mapping/eval/map_score.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/io/map_server.h"
#include "sonar_nn_mapping/io/rawlog.h"
#include "sonar_nn_mapping/mapping/map_raster.h"
#include "sonar_nn_mapping/mapping/mlp_model.h"
#include "sonar_nn_mapping/mapping/pose_correction.h"
#include "sonar_nn_mapping/mapping/pose_graph.h"
#include "sonar_nn_mapping/nn/sensor_net.h"
#include "sonar_nn_mapping/mapping/replay.h"
#include "sonar_nn_mapping/mapping/resample.h"
#include "sonar_nn_mapping/mapping/ring_assembler.h"
#include "sonar_nn_mapping/mapping/sonar_grid_map.h"
#include "sonar_nn_mapping/mapping/sensor_model_registry.h"
#include "sonar_nn_mapping/sim/simulator.h"
#include "sonar_nn_mapping/sim/trajectory.h"
#include "sonar_nn_mapping/world/plant_io.h"
#include "sonar_nn_mapping/world/presets.h"
#include "test_util.h"

namespace sonar_nn {
namespace {

namespace fs = std::filesystem;
const std::string kParams = std::string(SONAR_NN_SOURCE_DIR) + "/params/";

LocalMap rampMap() {
  LocalMap m;  // p = 0.01 * i + 0.001 * j: every cell different
  for (int j = 0; j < m.geometry.cells; ++j)
    for (int i = 0; i < m.geometry.cells; ++i) m.p_occ[m.geometry.index(i, j)] = 0.2 + 0.01 * i + 0.001 * j;
  return m;
}

TEST(RingAssembler, CompleteRingsOnlyWithMotionCompensation) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  RingAssembler a(robot);
  // A robot driving +x at 0.2 m/s, sonars firing one by one 10 ms apart: sonar 0 (facing +x)
  // first, at x = 0, reading 2.0 m to a wall at x = 2.26.
  std::optional<SonarRing> ring;
  for (int i = 0; i < 24; ++i) {
    const double t = 0.01 * i;
    const Pose2 pose{0.2 * t, 0.0, 0.0};
    ASSERT_FALSE(ring.has_value()) << "a ring completes only when every sonar has reported";
    ring = a.add(i, i == 0 ? 2.0 : (i == 12 ? 6.0 : 1.0), pose, t);
  }
  ASSERT_TRUE(ring.has_value());
  EXPECT_NEAR(ring->pose.x, 0.2 * 0.23, 1e-12);  // the newest reading's pose
  // Sonar 0's echo point is at x = 2.26; from the ring pose the same sonar reads 2.0 - 0.046.
  EXPECT_NEAR(ring->range_m[0], 2.0 - 0.2 * 0.23, 1e-9);
  EXPECT_DOUBLE_EQ(ring->range_m[12], 6.0) << "no echo stays no echo";
  EXPECT_DOUBLE_EQ(ring->range_m[23], 1.0) << "the newest reading is unchanged";
  // A repeated sonar replaces its older reading; the next ring needs all sonars again.
  EXPECT_FALSE(a.add(3, 1.0, Pose2{}, 1.0).has_value());
  EXPECT_FALSE(a.add(3, 1.1, Pose2{}, 1.01).has_value());
  EXPECT_EQ(a.readingsReplaced(), 1u);
  // Too much motion within a ring: dropped and counted.
  RingAssembler b(robot);
  for (int i = 0; i < 24; ++i) ring = b.add(i, 1.0, Pose2{0.05 * i, 0.0, 0.0}, 0.01 * i);
  EXPECT_FALSE(ring.has_value());
  EXPECT_EQ(b.ringsDropped(), 1u);
}

TEST(Eq4, MatchesHandComputedValues) {
  const LocalMap m = rampMap();
  const LocalMapGeometry& g = m.geometry;
  double p = 0;
  // A point coinciding with cell (13, 5)'s centre takes that cell's value.
  ASSERT_TRUE(resampleEq4(m, g.cellCentre(13, 5), p));
  EXPECT_DOUBLE_EQ(p, 0.2 + 0.13 + 0.005);
  // The point midway between the centres of cells (3,4), (4,4), (3,5), (4,5): equal weights.
  ASSERT_TRUE(resampleEq4(m, (g.cellCentre(3, 4) + g.cellCentre(4, 5)) / 2, p));
  EXPECT_NEAR(p, (0.2 + 0.03 + 0.004 + 0.2 + 0.04 + 0.004 + 0.2 + 0.03 + 0.005 + 0.2 + 0.04 + 0.005) / 4, 1e-12);
  // A quarter of a cell from (3, 4) towards (4, 4) on the row: distances 0.03, 0.09,
  // hypot(0.03, 0.12), hypot(0.09, 0.12); weights 1/d.
  const Vec2 q = g.cellCentre(3, 4) + Vec2(0.03, 0.0);
  ASSERT_TRUE(resampleEq4(m, q, p));
  const double d[4] = {0.03, 0.09, std::hypot(0.03, 0.12), std::hypot(0.09, 0.12)};
  const double v[4] = {0.234, 0.244, 0.235, 0.245};
  double num = 0, den = 0;
  for (int k = 0; k < 4; ++k) {
    num += v[k] / d[k];
    den += 1 / d[k];
  }
  EXPECT_NEAR(p, num / den, 1e-12);
  // Outside the ring of cell centres there are not four neighbours.
  EXPECT_FALSE(resampleEq4(m, Vec2(1.43, 0.0), p));
}

TEST(Bayes, HalfLeavesACellAndRepeatedEvidenceSaturates) {
  SonarGridMap grid(-1, 1, -1, 1, 0.1f);
  grid.fuseOccupancy(3, 3, 0.5);
  grid.flushToCells();
  EXPECT_DOUBLE_EQ(grid.occupancyLogOdds(3, 3), 0.0);
  EXPECT_NEAR(grid.getCell(3, 3), 0.5, 1e-2);
  double previous = 0.0;
  for (int k = 0; k < 40; ++k) {
    grid.fuseOccupancy(3, 3, 0.7);
    const double l = grid.occupancyLogOdds(3, 3);
    EXPECT_GE(l, previous);
    previous = l;
  }
  EXPECT_NEAR(previous, grid.sonarOptions.max_log_odds, 1e-6);
  grid.flushToCells();
  EXPECT_LT(grid.getCell(3, 3), 0.01) << "MRPT stores P(free)";
}

// MRPT keeps P(free) as 8-bit log-odds. Weak evidence (outputs near 0.5) sent straight to
// MRPT's updateCell is lost to quantisation; the exact layer keeps it.
TEST(Bayes, WeakEvidenceSurvivesThe8BitGrid) {
  SonarGridMap ours(-1, 1, -1, 1, 0.1f);
  mrpt::maps::COccupancyGridMap2D naive(-1, 1, -1, 1, 0.1f);
  for (int k = 0; k < 100; ++k) {
    ours.fuseOccupancy(2, 2, 0.51);
    ours.fuseOccupancy(5, 5, 0.49);
    naive.updateCell(2, 2, 1.0f - 0.51f);
  }
  ours.flushToCells();
  const double p_ours = 1.0 - ours.getCell(2, 2);
  const double p_naive = 1.0 - naive.getCell(2, 2);
  const double exact = fromLogOdds(100 * logOdds(0.51));  // 0.982
  std::printf("[ figures  ] 100 x P(occ)=0.51: exact %.4f, exact layer -> cell %.4f, MRPT updateCell -> %.4f\n", exact,
              p_ours, p_naive);
  EXPECT_NEAR(p_ours, exact, 0.01);  // one 8-bit quantisation, not a hundred
  EXPECT_NEAR(1.0 - ours.getCell(5, 5), 1.0 - exact, 0.01);
  // Balanced evidence cancels exactly.
  for (int k = 0; k < 50; ++k) {
    ours.fuseOccupancy(7, 7, 0.51);
    naive.updateCell(7, 7, 1.0f - 0.51f);
  }
  for (int k = 0; k < 50; ++k) {
    ours.fuseOccupancy(7, 7, 0.49);
    naive.updateCell(7, 7, 1.0f - 0.49f);
  }
  ours.flushToCells();
  std::printf("[ figures  ] 50 x 0.51 then 50 x 0.49: exact layer -> %.4f, MRPT updateCell -> %.4f\n",
              1.0 - ours.getCell(7, 7), 1.0 - naive.getCell(7, 7));
  EXPECT_NEAR(ours.occupancyLogOdds(7, 7), 0.0, 1e-4);
  EXPECT_NEAR(1.0 - ours.getCell(7, 7), 0.5, 0.01);
}

// A scene model: walls are where the world says; fills the local map from the ring's pose.
class SceneModel : public InverseSensorModel {
 public:
  std::string name() const override { return "scene"; }
  const LocalMapGeometry& geometry() const override { return g_; }
  void fillLocalMap(const SonarRing& ring, LocalMap& out) const override {
    out = LocalMap(g_);
    const double c = std::cos(ring.pose.phi), s = std::sin(ring.pose.phi);
    for (int j = 0; j < g_.cells; ++j)
      for (int i = 0; i < g_.cells; ++i) {
        const Vec2 l = g_.cellCentre(i, j);
        const Vec2 w(ring.pose.x + c * l.x() - s * l.y(), ring.pose.y + s * l.x() + c * l.y());
        out.p_occ[g_.index(i, j)] = std::abs(w.y() - 0.9) < 0.1 ? 0.9 : 0.3;  // a wall along y = 0.9
      }
  }

 private:
  LocalMapGeometry g_;
};

// A fixed local map with unknown (0.5) patches, so that the fast path's skipping of blocks
// that say nothing is exercised too.
class PatchModel : public InverseSensorModel {
 public:
  std::string name() const override { return "patch"; }
  const LocalMapGeometry& geometry() const override { return g_; }
  void fillLocalMap(const SonarRing&, LocalMap& out) const override {
    out = LocalMap(g_);
    for (int j = 0; j < g_.cells; ++j)
      for (int i = 0; i < g_.cells; ++i) {
        const bool unknown = (i / 5 + j / 7) % 3 == 0;
        out.p_occ[g_.index(i, j)] = unknown ? 0.5 : 0.05 + 0.9 * std::abs(std::sin(0.7 * i + 1.3 * j));
      }
  }

 private:
  LocalMapGeometry g_;
};

// Every cell outside the footprint says the same: a reading that found nothing near.
class UniformModel : public InverseSensorModel {
 public:
  explicit UniformModel(double p) : p_(p) {}
  std::string name() const override { return "uniform"; }
  const LocalMapGeometry& geometry() const override { return g_; }
  void fillLocalMap(const SonarRing&, LocalMap& out) const override {
    out = LocalMap(g_);
    out.p_occ.assign(g_.count(), p_);
    markFootprintFree(out);
  }

 private:
  double p_;
  LocalMapGeometry g_;
};

// A grid whose cells along x = `wall_x` (from y = -2 to 2) are surely occupied.
void saturateWall(SonarGridMap& grid, double wall_x) {
  const int ix = grid.x2idx(wall_x);
  for (int iy = grid.y2idx(-2.0); iy <= grid.y2idx(2.0); ++iy)
    for (int k = 0; k < 20; ++k) grid.fuseOccupancy(ix, iy, 0.99);
  grid.flushToCells();
}

// Occlusion: with a wall known at x = 0.8, a ring at the origin whose local map says "free"
// everywhere clears the cells in front of the wall and leaves every cell behind it (beyond
// the wall plus one local cell and one grid cell of Eq. 4's blend) exactly as it was;
// without occlusion it carves through the wall.
TEST(Mapping, OcclusionLeavesWhatLiesBehindAKnownWall) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  for (const double threshold : {0.0, 2.5}) {
    SonarGridMap grid(-3, 3, -3, 3, 0.05f);
    auto inserter = std::make_shared<LocalMapInserter>(std::make_shared<UniformModel>(0.2), threshold);
    grid.configure(robot, inserter);
    saturateWall(grid, 0.8);
    SonarRing ring;
    ring.range_m.assign(24, 6.0);
    ring.pose = Pose2{0.0, 0.0, 0.3};
    LocalMap local;
    UniformModel(0.2).fillLocalMap(ring, local);
    const int occluded = inserter->occlude(ring, local, grid);
    grid.insertRing(ring);
    int behind = 0, behind_changed = 0, in_front = 0, in_front_cleared = 0;
    for (unsigned iy = 0; iy < grid.getSizeY(); ++iy)
      for (unsigned ix = 0; ix < grid.getSizeX(); ++ix) {
        const double x = grid.idx2x(ix), y = grid.idx2y(iy);
        // Inside the (rotated) local map, short of its edge cells, and within the wall's span.
        const double lx = std::cos(0.3) * x + std::sin(0.3) * y, ly = -std::sin(0.3) * x + std::cos(0.3) * y;
        if (std::abs(y) > 1.0 || std::abs(lx) > 1.3 || std::abs(ly) > 1.3) continue;
        if (x > 0.8 + 0.12 + 0.05) {
          ++behind;
          behind_changed += grid.occupancyLogOdds(ix, iy) != 0.0;
        } else if (x > 0.3 && x < 0.8 - 0.12) {
          ++in_front;
          in_front_cleared += grid.occupancyLogOdds(ix, iy) < -0.5;
        }
      }
    std::printf("[ figures  ] occlusion %.1f: %d local cells occluded; behind the wall %d of %d cells changed, in front %d of %d cleared\n",
                threshold, occluded, behind_changed, behind, in_front_cleared, in_front);
    ASSERT_GT(behind, 100);
    ASSERT_GT(in_front, 100);
    EXPECT_EQ(in_front_cleared, in_front);
    if (threshold > 0.0) {
      EXPECT_GT(occluded, 30);
      EXPECT_EQ(behind_changed, 0);
      // The wall itself keeps its certainty.
      EXPECT_GT(grid.occupancyLogOdds(grid.x2idx(0.8), grid.y2idx(0.0)), 9.0);
    } else {
      EXPECT_EQ(occluded, 0);
      EXPECT_EQ(behind_changed, behind);
    }
  }
}

// Explaining away: a post known at (1.0, 0.0) and a ring whose local map puts an arc of
// occupied cells 1 m away across the beam (bearings -0.3 to 0.3 rad). The post explains the
// echo: the arc's cells beside it (within the beam's half angle of it), whose own cells the
// map does not hold, lose nearly all their occupied evidence, the cells on the post keep
// theirs, free cells are untouched; an arc on the other side, with nothing known on it, is
// left as it is; with strength 0 nothing moves.
TEST(Mapping, ExplainAwayLeavesTheGapBesideAKnownObstacleOpen) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  for (const double strength : {0.0, 1.0}) {
    SonarGridMap grid(-3, 3, -3, 3, 0.05f);
    auto inserter = std::make_shared<LocalMapInserter>(std::make_shared<UniformModel>(0.5), 0.0);
    inserter->setExplainAway(strength, robot.beam.main_lobe_half_angle_rad);
    grid.configure(robot, inserter);
    for (int iy = grid.y2idx(-0.08); iy <= grid.y2idx(0.08); ++iy)
      for (int ix = grid.x2idx(0.95); ix <= grid.x2idx(1.1); ++ix)
        for (int k = 0; k < 20; ++k) grid.fuseOccupancy(ix, iy, 0.99);
    grid.flushToCells();
    SonarRing ring;
    ring.range_m.assign(24, 6.0);
    ring.pose = Pose2{0.0, 0.0, 0.0};
    LocalMap local;
    const LocalMapGeometry& g = local.geometry;
    std::vector<int> post, beside, behind, free_cells;
    for (int j = 0; j < g.cells; ++j)
      for (int i = 0; i < g.cells; ++i) {
        const Vec2 q = g.cellCentre(i, j);
        const double rho = q.norm(), bearing = std::atan2(q.y(), q.x());
        const int k = g.index(i, j);
        const bool on_arc = std::abs(rho - 1.0) < 0.07;
        if (on_arc && std::abs(bearing) < 0.3) {
          local.p_occ[k] = 0.9;
          // Beside: off the post but within the beam's half angle (12.5 degrees) of it.
          if (std::abs(q.y()) < 0.07) post.push_back(k);
          if (std::abs(q.y()) > 0.15 && std::abs(bearing) < 0.2) beside.push_back(k);
        } else if (on_arc && std::abs(std::abs(bearing) - M_PI) < 0.3) {
          local.p_occ[k] = 0.9;
          behind.push_back(k);
        } else if (rho < 0.85 && rho > 0.4 && std::abs(bearing) < 0.3) {
          local.p_occ[k] = 0.2;
          free_cells.push_back(k);
        }
      }
    ASSERT_GE(post.size(), 1u);
    ASSERT_GE(beside.size(), 2u);
    ASSERT_GE(free_cells.size(), 4u);
    const int scaled = inserter->explainAway(ring, local, grid);
    double beside_max = 0.0;
    for (int k : beside) beside_max = std::max(beside_max, local.p_occ[k]);
    std::printf("[ figures  ] explain away %.1f: %d cells scaled; beside the post P <= %.3f\n", strength, scaled, beside_max);
    for (int k : post) EXPECT_DOUBLE_EQ(local.p_occ[k], 0.9);
    for (int k : free_cells) EXPECT_DOUBLE_EQ(local.p_occ[k], 0.2);
    for (int k : behind) EXPECT_DOUBLE_EQ(local.p_occ[k], 0.9);
    if (strength > 0.0) {
      EXPECT_GE(scaled, static_cast<int>(beside.size()));
      EXPECT_LT(beside_max, 0.55);
    } else {
      EXPECT_EQ(scaled, 0);
      EXPECT_DOUBLE_EQ(beside_max, 0.9);
    }
  }
  LocalMapInserter inserter(std::make_shared<UniformModel>(0.5));
  EXPECT_THROW(inserter.setExplainAway(-1.0, 0.2), InputError);
  EXPECT_THROW(inserter.setExplainAway(1.0, 0.0), InputError);
}

// The robot stands on its footprint: a confident cell under it (drift, an old smear) hides
// nothing, and a wall known behind the cell being updated does not stop the cell's update.
TEST(Mapping, OcclusionIgnoresTheFootprintAndWallsBeyondTheCell) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  SonarGridMap grid(-3, 3, -3, 3, 0.05f);
  grid.configure(robot, std::make_shared<LocalMapInserter>(std::make_shared<UniformModel>(0.2), 2.5));
  for (int k = 0; k < 20; ++k) grid.fuseOccupancy(grid.x2idx(0.1), grid.y2idx(0.0), 0.99);
  saturateWall(grid, 1.3);
  SonarRing ring;
  ring.range_m.assign(24, 6.0);
  ring.pose = Pose2{0.0, 0.0, 0.0};
  grid.insertRing(ring);
  int cleared = 0, cells = 0;
  for (double x = 0.4; x < 1.1; x += 0.05) {
    ++cells;
    cleared += grid.occupancyLogOdds(grid.x2idx(x), grid.y2idx(0.0)) < -0.5;
  }
  EXPECT_EQ(cleared, cells);
}

// Footprint clearing: a model that calls every cell around the robot occupied (a jamb's arc,
// a smear) cannot put a wall where the robot has been. Driving 1 m along x in 10 cm steps,
// every cell within the robot's radius of the path stays free with clearing on; with it off,
// the cells the robot left behind are occupied. A jump of more than kMaxClearedStep_m clears
// only where the robot stood, not the space between.
TEST(Mapping, FootprintClearingKeepsThePathFree) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  const double r = robot.clearingRadius();
  for (const bool clearing : {true, false}) {
    SonarGridMap grid(-3, 5, -3, 3, 0.05f);
    grid.configure(robot, std::make_shared<LocalMapInserter>(std::make_shared<UniformModel>(0.9), 0.0, clearing));
    SonarRing ring;
    ring.range_m.assign(24, 1.0);
    for (int k = 0; k <= 10; ++k) {
      ring.pose = Pose2{0.1 * k, 0.0, 0.0};
      grid.insertRing(ring);
    }
    // A jump to x = 3: nothing between 1.2 and 2.7 is on the path.
    ring.pose = Pose2{3.0, 0.0, 0.0};
    grid.insertRing(ring);
    int on_path = 0, on_path_free = 0, on_path_occupied = 0, between = 0, between_cleared = 0, beside = 0, beside_occupied = 0;
    for (unsigned iy = 0; iy < grid.getSizeY(); ++iy)
      for (unsigned ix = 0; ix < grid.getSizeX(); ++ix) {
        const double x = grid.idx2x(ix), y = grid.idx2y(iy);
        const double to_path = std::hypot(x - std::clamp(x, 0.0, 1.0), y);
        const double l = grid.occupancyLogOdds(ix, iy);
        if (to_path <= r - 0.01) {
          ++on_path;
          on_path_free += l <= -grid.sonarOptions.max_log_odds + 1e-3 && grid.isCleared(ix, iy);
          on_path_occupied += l > 0.5;
        } else if (x > 1.0 + r + 0.05 && x < 3.0 - r - 0.05 && std::abs(y) < r) {
          ++between;
          between_cleared += grid.isCleared(ix, iy);
        } else if (x > 0.2 && x < 0.8 && std::abs(y) > r + 0.2 && std::abs(y) < 1.0) {
          ++beside;
          beside_occupied += l > 0.5;
        }
      }
    std::printf("[ figures  ] clearing %s: %d of %d cells on the path free (%d occupied); %d of %d between the jump's ends cleared; "
                "%d of %d beside the path occupied\n",
                clearing ? "on" : "off", on_path_free, on_path, on_path_occupied, between_cleared, between, beside_occupied, beside);
    ASSERT_GT(on_path, 250);
    ASSERT_GT(between, 200);
    ASSERT_GT(beside, 200);
    EXPECT_EQ(between_cleared, 0);
    EXPECT_EQ(beside_occupied, beside) << "what lies beside the path is the sonar's to decide";
    if (clearing) {
      EXPECT_EQ(on_path_free, on_path);
    } else {
      EXPECT_EQ(on_path_free, 0);
      EXPECT_GT(on_path_occupied, on_path / 2);
    }
  }
}

// The insertion's fast path (single precision, rows stepped, blocks of 0.5 skipped) against
// the definition: Eq. 4 in double at every global cell centre under the local map, then
// log-odds Bayes with the clamp.
TEST(Mapping, FastInsertionMatchesEq4AndBayesComputedCellByCell) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  PatchModel model;
  LocalMap local;
  model.fillLocalMap(SonarRing{}, local);
  SonarGridMap grid(-3, 3, -3, 3, 0.05f);
  grid.configure(robot, std::make_shared<LocalMapInserter>(std::make_shared<PatchModel>()));
  std::vector<double> expected(grid.getSizeX() * grid.getSizeY(), 0.0);
  // The last pose puts rows of global cell centres exactly on lines of local centres
  // (y = 0.775 - 0.3 = 0.475 is a cell centre of this grid, 0.3 m = 2.5 local cells), where
  // Eq. 4's four nearest centres change: decided as the definition decides.
  const std::vector<Pose2> poses{{0.0, 0.0, 0.0}, {0.31, -0.17, 0.6}, {-0.4, 0.25, -2.2}, {0.02, 0.5, M_PI / 2},
                                 {0.5814, 0.775, 0.0}};
  for (const Pose2& pose : poses) {
    SonarRing ring;
    ring.range_m.assign(24, 1.0);
    ring.pose = pose;
    grid.insertRing(ring);
    const double c = std::cos(pose.phi), s = std::sin(pose.phi);
    for (unsigned iy = 0; iy < grid.getSizeY(); ++iy)
      for (unsigned ix = 0; ix < grid.getSizeX(); ++ix) {
        const double dx = grid.idx2x(ix) - pose.x, dy = grid.idx2y(iy) - pose.y;
        double p = 0.5;
        if (!resampleEq4(local, Vec2(c * dx + s * dy, -s * dx + c * dy), p) || p == 0.5) continue;
        double& l = expected[iy * grid.getSizeX() + ix];
        l = std::clamp(l + logOdds(p), -grid.sonarOptions.max_log_odds, grid.sonarOptions.max_log_odds);
      }
  }
  double worst = 0.0;
  int updated = 0, cells_differing = 0;
  for (unsigned iy = 0; iy < grid.getSizeY(); ++iy)
    for (unsigned ix = 0; ix < grid.getSizeX(); ++ix) {
      const double want = expected[iy * grid.getSizeX() + ix], got = grid.occupancyLogOdds(ix, iy);
      updated += want != 0.0;
      worst = std::max(worst, std::abs(got - want));
      // MRPT's 8-bit cell holds the same probability (within one of its 1/16 log-odds steps).
      const double cell_p = 1.0 - grid.getCell(ix, iy), want_p = fromLogOdds(want);
      cells_differing += std::abs(cell_p - want_p) > 0.02;
    }
  std::printf("[ figures  ] fast insertion vs cell-by-cell Eq. 4: %d cells updated, max |d log-odds| %.2e, %d MRPT cells off\n",
              updated, worst, cells_differing);
  EXPECT_GT(updated, 3000);
  EXPECT_LT(worst, 2e-4);
  EXPECT_EQ(cells_differing, 0);
}

// The learned model's inference (first layer split into a per-cell part and a per-ring part,
// single precision, the kernel chosen for the CPU) against the network evaluated in double on
// the full feature vector, for random rings.
TEST(Mapping, LearnedLocalMapMatchesTheNetworkInDouble) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  const SensorNet net = loadSensorNet(kParams + "b21_mlp.yaml");
  std::vector<std::string> kernels{"", "avx2-fma", "baseline"};  // the best for this CPU, then capped
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> range(0.15, robot.range.max_m);
  std::vector<SonarRing> rings(5);
  for (auto& ring : rings)
    for (size_t i = 0; i < robot.sonars.size(); ++i) ring.range_m.push_back(range(rng));
  std::vector<LocalMap> first_kernel;
  for (const std::string& kernel : kernels) {
    if (kernel.empty()) unsetenv("SONAR_NN_KERNELS");
    else setenv("SONAR_NN_KERNELS", kernel.c_str(), 1);
    const MlpInverseModel model(net, robot);
    unsetenv("SONAR_NN_KERNELS");
    SCOPED_TRACE(model.kernelName());
    double worst = 0.0, worst_kernels = 0.0;
    for (size_t r = 0; r < rings.size(); ++r) {
      LocalMap local;
      model.fillLocalMap(rings[r], local);
      const LocalMapGeometry& g = local.geometry;
      for (int j = 0; j < g.cells; ++j)
        for (int i = 0; i < g.cells; ++i) {
          if (g.isFootprint(i, j) || !sonarsCover(g.cellCentre(i, j), robot)) continue;
          Eigen::VectorXd x(kFeatureCount);
          writeFeatures(describePoint(g.cellCentre(i, j), robot.sonars, net.encoding), rings[r].range_m, x);
          Eigen::RowVectorXd out(1);
          net.net.forward(((x - net.input_mean).cwiseQuotient(net.input_scale)), out);
          const double v = out(0), dz = net.output_dead_zone;
          const double want = std::abs(v - 0.5) <= dz ? 0.5 : (v > 0.5 ? v - dz : v + dz);
          const double got = local.p_occ[g.index(i, j)];
          // A value at the dead zone's edge may fall on either side in single precision.
          if (std::abs(std::abs(v - 0.5) - dz) > 1e-4) worst = std::max(worst, std::abs(got - want));
        }
      if (first_kernel.size() < rings.size()) {
        first_kernel.push_back(local);
      } else {
        for (size_t k = 0; k < local.p_occ.size(); ++k)
          worst_kernels = std::max(worst_kernels, std::abs(local.p_occ[k] - first_kernel[r].p_occ[k]));
      }
    }
    std::printf("[ figures  ] kernel %s: max |dP| against the network in double %.2e, against the first kernel %.2e\n",
                model.kernelName().c_str(), worst, worst_kernels);
    EXPECT_LT(worst, 1e-4);
    EXPECT_LT(worst_kernels, 1e-4);
  }
}

// A dead zone of its own for the occupied side: outputs above 0.5 move by that zone, those below
// by the free side's, as the network in double says; either side may be the wider.
TEST(Mapping, OccupiedSideDeadZoneOfItsOwn) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> range(0.15, robot.range.max_m);
  SonarRing ring;
  for (size_t i = 0; i < robot.sonars.size(); ++i) ring.range_m.push_back(range(rng));
  for (const auto& [free_zone, occupied_zone] : {std::pair{0.1, 0.3}, std::pair{0.3, 0.1}}) {
    SensorNet net = loadSensorNet(kParams + "b21_mlp.yaml");
    net.output_dead_zone = free_zone;
    net.output_dead_zone_occupied = occupied_zone;
    const MlpInverseModel model(net, robot);
    LocalMap local;
    model.fillLocalMap(ring, local);
    const LocalMapGeometry& g = local.geometry;
    double worst = 0.0;
    int above = 0, below = 0;
    for (int j = 0; j < g.cells; ++j)
      for (int i = 0; i < g.cells; ++i) {
        if (g.isFootprint(i, j) || !sonarsCover(g.cellCentre(i, j), robot)) continue;
        Eigen::VectorXd x(kFeatureCount);
        writeFeatures(describePoint(g.cellCentre(i, j), robot.sonars, net.encoding), ring.range_m, x);
        Eigen::RowVectorXd out(1);
        net.net.forward(((x - net.input_mean).cwiseQuotient(net.input_scale)), out);
        const double v = out(0), dz = v > 0.5 ? occupied_zone : free_zone;
        const double want = std::abs(v - 0.5) <= dz ? 0.5 : (v > 0.5 ? v - dz : v + dz);
        if (want > 0.5) ++above;
        if (want < 0.5) ++below;
        if (std::abs(std::abs(v - 0.5) - dz) > 1e-4) worst = std::max(worst, std::abs(local.p_occ[g.index(i, j)] - want));
      }
    std::printf("[ figures  ] dead zones free %.1f occupied %.1f: max |dP| %.2e, %d cells above 0.5, %d below\n", free_zone,
                occupied_zone, worst, above, below);
    EXPECT_LT(worst, 1e-4);
    EXPECT_GT(above, 5);  // both sides are exercised
    EXPECT_GT(below, 5);
  }
}

// The occupied side's zone is kept in the model file, and a value outside [0, 0.5) there is
// refused with the file and the key named.
TEST(Mapping, OccupiedSideDeadZoneInTheModelFile) {
  const std::string dir = (std::filesystem::temp_directory_path() / "sonar_nn_occupied_zone").string();
  std::filesystem::create_directories(dir);
  SensorNet net = loadSensorNet(kParams + "b21_mlp.yaml");
  EXPECT_EQ(net.occupiedDeadZone(), net.output_dead_zone);  // the shipped file: one zone for both sides
  net.output_dead_zone_occupied = 0.3;
  saveSensorNet(dir + "/net.yaml", net);
  const SensorNet back = loadSensorNet(dir + "/net.yaml");
  EXPECT_DOUBLE_EQ(back.occupiedDeadZone(), 0.3);
  EXPECT_DOUBLE_EQ(back.output_dead_zone, net.output_dead_zone);
  std::string text = readTextFile(dir + "/net.yaml");
  const size_t at = text.find("output_dead_zone_occupied:");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, text.find('\n', at) - at, "output_dead_zone_occupied: 0.7");
  std::ofstream(dir + "/bad.yaml") << text;
  try {
    loadSensorNet(dir + "/bad.yaml");
    ADD_FAILURE() << "a zone of 0.7 was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("output_dead_zone_occupied"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

// The B21 driven through plant2 with exact odometry, readings seeded by `seed`.
SimulatedRun plant2Run(const RobotConfig& robot, uint64_t seed) {
  const Plant plant = makePreset("plant2");
  SimulationOptions sim;
  sim.seed = seed;
  return simulateRun(plant, robot, planAutoTrajectory(plant, robot), sim);
}

// Cells whose exact log-odds or MRPT cell differ between two maps of one size (each counts once
// per layer).
int differingCells(const SonarGridMap& a, const SonarGridMap& b) {
  int differing = 0;
  for (unsigned iy = 0; iy < a.getSizeY(); ++iy)
    for (unsigned ix = 0; ix < a.getSizeX(); ++ix) {
      differing += a.occupancyLogOdds(ix, iy) != b.occupancyLogOdds(ix, iy);
      differing += a.getCell(ix, iy) != b.getCell(ix, iy);
    }
  return differing;
}

// Cells of `map` whose exact log-odds is not 0 (evidence has reached them).
int knownCells(const SonarGridMap& map) {
  int known = 0;
  for (unsigned iy = 0; iy < map.getSizeY(); ++iy)
    for (unsigned ix = 0; ix < map.getSizeX(); ++ix) known += map.occupancyLogOdds(ix, iy) != 0.0;
  return known;
}

// Offline replay's pipeline (local maps and Eq. 4 on worker threads, evidence applied in ring
// order) makes the same map as inserting ring by ring.
TEST(Mapping, PipelinedInsertionMakesTheSameMap) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  const SimulatedRun run = plant2Run(robot, 3);
  // With occlusion (the default) the pipeline must still see the grid as each ring's turn
  // finds it; without, the workers compute everything ahead.
  for (const double occlusion : {-1.0, 0.0}) {
    ModelSettings settings;
    settings.occlusion_log_odds = occlusion;
    std::vector<std::unique_ptr<SonarGridMap>> maps;
    for (bool pipelined : {false, true}) {
      auto map = std::make_unique<SonarGridMap>(-3, 10, -3, 8, 0.05f);
      map->configure(robot, makeInserter("mlp", robot, "", LocalMapGeometry{}, nullptr, settings));
      map->setPipelined(pipelined);
      for (const auto& f : run.firings)
        for (const auto& r : f.readings) map->addReading(r.sonar_index, r.range_m, f.odometry, f.t);
      map->finishInsertions();
      maps.push_back(std::move(map));
    }
    const int differing = differingCells(*maps[0], *maps[1]), known = knownCells(*maps[0]);
    std::printf("[ figures  ] pipelined vs ring by ring (occlusion %s): %llu rings, %d cells known, %d differing\n",
                occlusion < 0 ? "default" : "off", static_cast<unsigned long long>(maps[1]->stats().rings), known, differing);
    EXPECT_EQ(maps[0]->stats().rings, maps[1]->stats().rings);
    EXPECT_GT(known, 10000);
    EXPECT_EQ(differing, 0);
  }
}

// Collecting only (map --poses and the pose graph's first pass): the rings are counted and
// observed but the grid stays unknown; fused afterwards at their own poses, they make the map
// a direct replay makes.
TEST(Mapping, CollectingOnlyLeavesTheGridUnknownAndTheRingsFuseLater) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  const SimulatedRun run = plant2Run(robot, 4);
  auto fresh = [&]() {
    auto map = std::make_unique<SonarGridMap>(-3, 10, -3, 8, 0.05f);
    map->configure(robot, makeInserter("mlp", robot, "", LocalMapGeometry{}));
    return map;
  };
  auto replay = [&](SonarGridMap& map) {
    for (const auto& f : run.firings)
      for (const auto& r : f.readings) map.addReading(r.sonar_index, r.range_m, f.odometry, f.t);
    map.finishInsertions();
  };
  const auto direct = fresh();
  replay(*direct);
  const auto collecting = fresh();
  std::vector<SonarRing> rings;
  collecting->setRingObserver([&rings](const SonarRing& ring) { rings.push_back(ring); });
  collecting->setCollectOnly(true);
  replay(*collecting);
  EXPECT_EQ(collecting->stats().rings, direct->stats().rings);
  EXPECT_EQ(collecting->stats().readings_used, direct->stats().readings_used);
  EXPECT_EQ(rings.size(), direct->stats().rings);
  EXPECT_EQ(knownCells(*collecting), 0);

  const auto later = fresh();
  std::vector<Pose2> poses;
  for (const SonarRing& r : rings) poses.push_back(r.pose);
  insertRingsAt(rings, poses, *later);
  const int differing = differingCells(*direct, *later), direct_known = knownCells(*direct);
  std::printf("[ figures  ] %zu rings collected, then fused: %d cells known, %d differing from the direct replay\n", rings.size(),
              direct_known, differing);
  EXPECT_GT(direct_known, 10000);
  EXPECT_EQ(differing, 0);

  // A pose corrector fuses as it corrects: not while collecting only.
  collecting->setPoseCorrector(std::make_unique<PoseCorrector>(makeLearnedModel(robot, "")));
  EXPECT_THROW(collecting->insertRing(rings.front()), std::logic_error);
}

TEST(Mapping, HeadingDoesNotChangeTheGlobalMap) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  std::vector<Raster<double>> maps;
  for (double heading_deg : {0.0, 37.0, 90.0}) {
    SonarGridMap grid(-2, 2, -2, 2, 0.05f);
    grid.configure(robot, std::make_shared<LocalMapInserter>(std::make_shared<SceneModel>()));
    SonarRing ring;
    ring.range_m.assign(24, 1.0);
    ring.pose = Pose2{0.0, 0.0, heading_deg * M_PI / 180};
    grid.insertRing(ring);
    maps.push_back(occupancyRaster(grid));
  }
  // Compare on the disc every heading's local map covers (radius 1.4 m).
  for (size_t m = 1; m < maps.size(); ++m) {
    double worst = 0, sum = 0;
    int n = 0;
    for (int iy = 0; iy < maps[0].height; ++iy)
      for (int ix = 0; ix < maps[0].width; ++ix) {
        if (maps[0].cellCentre(ix, iy).norm() > 1.4) continue;
        const double d = std::abs(maps[m].at(ix, iy) - maps[0].at(ix, iy));
        worst = std::max(worst, d);
        sum += d;
        ++n;
      }
    std::printf("[ figures  ] heading %s vs 0 deg: mean |dP| %.4f, max %.3f\n", m == 1 ? "37" : "90", sum / n, worst);
    EXPECT_LT(sum / n, 0.03);  // stated tolerance: mean difference below 0.03 (12 cm cells resampled at 5 cm)
    EXPECT_LT(worst, 0.65);    // only cells on the wall's edge can flip
  }
  // The wall is where the scene has it, at every heading.
  for (const auto& m : maps) EXPECT_GT(m.at(m.xToIndex(0.3), m.yToIndex(0.9)), 0.65);  // called occupied after one view
}

// A ring far outside the grid changes nothing, and a pose no robot can have (NaN, a
// million kilometres out, as a corrupt transform gives) is counted and not used.
TEST(Mapping, RingsFarOutsideTheGridAndUnusablePosesChangeNothing) {
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  SonarGridMap grid(-2, 2, -2, 2, 0.05f);
  grid.configure(robot, std::make_shared<LocalMapInserter>(std::make_shared<SceneModel>()));
  const Raster<double> before = occupancyRaster(grid);
  SonarRing ring;
  ring.range_m.assign(24, 1.0);
  for (const Pose2& far : {Pose2{50.0, 0.0, 0.3}, Pose2{-9e4, 9e4, 1.0}}) {
    ring.pose = far;
    grid.insertRing(ring);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Pose2& bad : {Pose2{nan, 0.0, 0.0}, Pose2{0.0, 0.0, nan}, Pose2{1e9, 0.0, 0.0}, Pose2{0.0, -2e5, 0.0}}) {
    for (int i = 0; i < 24; ++i) grid.offerReading(i, 1.0, bad, 1.0);
  }
  EXPECT_EQ(grid.stats().skipped[SkipReason::kBadPose], 4u * 24u);
  EXPECT_EQ(grid.stats().readings_used, 0u);
  const Raster<double> after = occupancyRaster(grid);
  int changed = 0;
  for (int iy = 0; iy < after.height; ++iy)
    for (int ix = 0; ix < after.width; ++ix) changed += after.at(ix, iy) != before.at(ix, iy);
  EXPECT_EQ(changed, 0);
}

TEST(Mapping, IniRouteCreatesThePluginThroughCMultiMetricMap) {
  mrpt::config::CConfigFileMemory ini;
  ini.write("map", "mlpSonarGrid_count", 1);
  ini.write("map_mlpSonarGrid_00_creationOpts", "min_x", -3.0);
  ini.write("map_mlpSonarGrid_00_creationOpts", "max_x", 4.0);
  ini.write("map_mlpSonarGrid_00_creationOpts", "resolution", 0.1);
  ini.write("map_mlpSonarGrid_00_creationOpts", "model_file", kParams + "b21_mlp.yaml");
  ini.write("map_mlpSonarGrid_00_creationOpts", "robot_config", kParams + "b21.yaml");
  ini.write("map_mlpSonarGrid_00_insertOpts", "sensor_model", "mlp");
  mrpt::maps::TSetOfMetricMapInitializers inits;
  inits.loadFromConfigFile(ini, "map");
  mrpt::maps::CMultiMetricMap multi(inits);
  ASSERT_EQ(multi.maps.size(), 1u);
  auto grid = std::dynamic_pointer_cast<SonarGridMap>(multi.maps[0]);
  ASSERT_TRUE(grid);
  EXPECT_FLOAT_EQ(grid->getXMin(), -3.0f);
  EXPECT_FLOAT_EQ(grid->getResolution(), 0.1f);
  // Insert one full ring in front of a wall through the multi-map.
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  mrpt::obs::CObservationRange obs;
  obs.maxSensorDistance = 6.0f;
  for (const auto& m : robot.sonars) {
    mrpt::obs::CObservationRange::TMeasurement meas;
    meas.sensorID = static_cast<uint16_t>(m.id);
    meas.sensorPose = mrpt::math::TPose3D(m.x_m, m.y_m, 0, m.yaw_rad, 0, 0);
    meas.sensedDistance = m.id == 0 ? 0.74f : 6.0f;
    obs.sensedData.push_back(meas);
  }
  EXPECT_TRUE(multi.insertObservation(obs, mrpt::poses::CPose3D()));
  EXPECT_EQ(grid->stats().rings, 1u);
  EXPECT_NE(grid->getCell(grid->x2idx(0.5), grid->y2idx(0.0)), 0.5f);
  // The learned model's default occlusion, unless the .ini sets one.
  const auto* local = dynamic_cast<const LocalMapInserter*>(&grid->inserter());
  ASSERT_TRUE(local);
  EXPECT_DOUBLE_EQ(local->occlusionLogOdds(), kDefaultOcclusionLogOdds);
  // The map the .ini makes with `key` set to `value` for `model`.
  auto remade = [&](const char* model, const char* key, auto value) {
    ini.write("map_mlpSonarGrid_00_insertOpts", "sensor_model", model);
    ini.write("map_mlpSonarGrid_00_insertOpts", key, value);
    inits.loadFromConfigFile(ini, "map");
    mrpt::maps::CMultiMetricMap again(inits);
    return std::dynamic_pointer_cast<SonarGridMap>(again.maps[0]);
  };
  for (const auto& [model, value, want] : {std::tuple<const char*, double, double>{"mlp", 1.5, 1.5}, {"mlp", 0.0, 0.0}, {"cone", -1.0, 0.0},
                                           {"cone", 3.0, 3.0}}) {
    const auto g = remade(model, "occlusion_log_odds", value);
    ASSERT_TRUE(g);
    const auto* l = dynamic_cast<const LocalMapInserter*>(&g->inserter());
    ASSERT_TRUE(l) << model;
    EXPECT_DOUBLE_EQ(l->occlusionLogOdds(), want) << model << " " << value;
  }
  // Footprint clearing: on for the learned model, off for the others, unless the .ini says.
  for (const auto& [model, value, want] : {std::tuple<const char*, int, bool>{"mlp", -1, true}, {"mlp", 0, false}, {"cone", -1, false},
                                           {"cone", 1, true}}) {
    const auto g = remade(model, "footprint_clearing", value);
    ASSERT_TRUE(g);
    const auto* l = dynamic_cast<const LocalMapInserter*>(&g->inserter());
    ASSERT_TRUE(l) << model;
    EXPECT_EQ(l->footprintClearing(), want) << model << " " << value;
  }
  // Explaining away: kDefaultExplainAway for the learned model, off for the others, unless the .ini says.
  for (const auto& [model, value, want] : {std::tuple<const char*, double, double>{"mlp", -1.0, kDefaultExplainAway}, {"mlp", 1.0, 1.0},
                                           {"cone", -1.0, 0.0}, {"cone", 2.0, 2.0}}) {
    const auto g = remade(model, "explain_away", value);
    ASSERT_TRUE(g);
    const auto* l = dynamic_cast<const LocalMapInserter*>(&g->inserter());
    ASSERT_TRUE(l) << model;
    EXPECT_DOUBLE_EQ(l->explainAwayStrength(), want) << model << " " << value;
  }
}

// An observation of the given sonars of the B21 ring: sonar 0 reads `front_m`, the rest no echo.
mrpt::obs::CObservationRange ringObservation(const RobotConfig& robot, int first, int last, float front_m, double t) {
  mrpt::obs::CObservationRange obs;
  obs.maxSensorDistance = 6.0f;
  obs.timestamp = mrpt::Clock::fromDouble(t);
  for (int i = first; i <= last; ++i) {
    const SonarMount& m = robot.sonars[i];
    mrpt::obs::CObservationRange::TMeasurement meas;
    meas.sensorID = static_cast<uint16_t>(m.id);
    meas.sensorPose = mrpt::math::TPose3D(m.x_m, m.y_m, 0, m.yaw_rad, 0, 0);
    meas.sensedDistance = m.id == 0 ? front_m : 6.0f;
    obs.sensedData.push_back(meas);
  }
  return obs;
}

void expectSameGrid(const SonarGridMap& a, const SonarGridMap& b) {
  ASSERT_EQ(a.getSizeX(), b.getSizeX());
  ASSERT_EQ(a.getSizeY(), b.getSizeY());
  EXPECT_TRUE(a.getRawMap() == b.getRawMap()) << "MRPT cells differ";
  size_t differing = 0;
  for (unsigned iy = 0; iy < a.getSizeY(); ++iy)
    for (unsigned ix = 0; ix < a.getSizeX(); ++ix) differing += a.occupancyLogOdds(ix, iy) != b.occupancyLogOdds(ix, iy);
  EXPECT_EQ(differing, 0u) << "exact log-odds cells differ";
  EXPECT_EQ(a.stats().rings, b.stats().rings);
  EXPECT_EQ(a.stats().readings_used, b.stats().readings_used);
}

TEST(Mapping, ClonesAndMultiMapCopiesMapOnIndependently) {
  mrpt::config::CConfigFileMemory ini;
  ini.write("map", "mlpSonarGrid_count", 1);
  ini.write("map_mlpSonarGrid_00_creationOpts", "min_x", -3.0);
  ini.write("map_mlpSonarGrid_00_creationOpts", "max_x", 4.0);
  ini.write("map_mlpSonarGrid_00_creationOpts", "model_file", kParams + "b21_mlp.yaml");
  ini.write("map_mlpSonarGrid_00_creationOpts", "robot_config", kParams + "b21.yaml");
  mrpt::maps::TSetOfMetricMapInitializers inits;
  inits.loadFromConfigFile(ini, "map");
  mrpt::maps::CMultiMetricMap multi(inits);
  auto grid = std::dynamic_pointer_cast<SonarGridMap>(multi.maps.at(0));
  ASSERT_TRUE(grid);
  ASSERT_TRUE(grid->isConfigured()) << "a map made from its definition is configured at once";
  const RobotConfig robot = loadRobotConfig(kParams + "b21.yaml");
  // One complete ring, then half of the next: readings wait in the ring assembler.
  ASSERT_TRUE(multi.insertObservation(ringObservation(robot, 0, 23, 0.74f, 1.0), mrpt::poses::CPose3D()));
  const mrpt::poses::CPose3D moved(0.05, 0.0, 0.0, 0.1, 0.0, 0.0);
  ASSERT_TRUE(multi.insertObservation(ringObservation(robot, 0, 11, 0.70f, 1.1), moved));
  ASSERT_EQ(grid->stats().rings, 1u);

  // The copies equal the original at the moment of copying.
  mrpt::maps::CMultiMetricMap copy = multi;
  auto copied = std::dynamic_pointer_cast<SonarGridMap>(copy.maps.at(0));
  ASSERT_TRUE(copied);
  ASSERT_NE(copied.get(), grid.get()) << "the multi-map copy must be deep";
  std::unique_ptr<SonarGridMap> cloned(dynamic_cast<SonarGridMap*>(grid->clone()));
  ASSERT_TRUE(cloned);
  expectSameGrid(*copied, *grid);
  expectSameGrid(*cloned, *grid);
  const SonarGridMap before(*grid);

  // The copy maps on; the original does not change.
  const auto rest = ringObservation(robot, 12, 23, 0.70f, 1.2);
  ASSERT_TRUE(copy.insertObservation(rest, moved));
  EXPECT_EQ(copied->stats().rings, 2u) << "the copy completed the ring begun before copying";
  expectSameGrid(*grid, before);
  ASSERT_TRUE(cloned->insertObservation(rest, moved));
  EXPECT_EQ(cloned->stats().rings, 2u);
  // The original, given the same readings, arrives at the same map.
  ASSERT_TRUE(multi.insertObservation(rest, moved));
  expectSameGrid(*grid, *copied);
  expectSameGrid(*grid, *cloned);
  EXPECT_FALSE(grid->getRawMap() == before.getRawMap()) << "the second ring changed the map";
  // A map never configured says so instead of loading files on its first insertion.
  SonarGridMap bare;
  EXPECT_THROW(bare.insertObservation(rest, moved), std::logic_error);
}

TEST(Mapping, SerializedPluginMapReadsBack) {
  registerSonarGridMap();
  SonarGridMap grid(-1, 1, -1, 1, 0.1f);
  grid.sonarOptions.occlusion_log_odds = 1.5;
  grid.sonarOptions.footprint_clearing = 1;
  grid.sonarOptions.explain_away = 0.7;
  grid.fuseOccupancy(4, 6, 0.8);
  grid.flushToCells();
  grid.clearFootprint(Pose2{0.5, 0.5, 0.0});
  const std::string path = test::scratchDir("ser") + "/g.bin";
  {
    mrpt::io::CFileGZOutputStream out(path);
    mrpt::serialization::archiveFrom(out) << grid;
  }
  mrpt::io::CFileGZInputStream in(path);
  mrpt::serialization::CSerializable::Ptr obj;
  mrpt::serialization::archiveFrom(in) >> obj;
  auto back = std::dynamic_pointer_cast<SonarGridMap>(obj);
  ASSERT_TRUE(back);
  EXPECT_FLOAT_EQ(static_cast<float>(back->occupancyLogOdds(4, 6)), static_cast<float>(grid.occupancyLogOdds(4, 6)));
  EXPECT_EQ(back->getSizeX(), grid.getSizeX());
  EXPECT_DOUBLE_EQ(back->sonarOptions.occlusion_log_odds, 1.5);
  EXPECT_DOUBLE_EQ(back->sonarOptions.explain_away, 0.7);
  // The cleared cells come back: a copy goes on keeping them free.
  EXPECT_EQ(back->sonarOptions.footprint_clearing, 1);
  int cleared = 0, same = 0;
  for (int iy = 0; iy < static_cast<int>(grid.getSizeY()); ++iy)
    for (int ix = 0; ix < static_cast<int>(grid.getSizeX()); ++ix) {
      cleared += grid.isCleared(ix, iy);
      same += grid.isCleared(ix, iy) == back->isCleared(ix, iy);
    }
  EXPECT_GT(cleared, 15);  // a disc of 0.265 m in 10 cm cells
  EXPECT_EQ(same, static_cast<int>(grid.getSizeX() * grid.getSizeY()));
  EXPECT_FALSE(back->isCleared(0, 0));
}

// A small simulated run, end to end, with a stated bar.
struct SimRun {
  std::string dir;
};

SimRun simulated(const std::string& preset) {
  SimRun r{test::scratchDir("e2e_" + preset)};
  EXPECT_EQ(cli::run({"plant", "--preset", preset, "--out", r.dir + "/plant"}), 0);
  EXPECT_EQ(cli::run({"simulate", "--plant", r.dir + "/plant/plant.yaml", "--robot", kParams + "b21.yaml", "--out", r.dir + "/run"}), 0);
  return r;
}

MapScore mapAndScore(const SimRun& r, const std::string& model) {
  const std::string out = r.dir + "/map_" + model;
  EXPECT_EQ(cli::run({"map", "--rawlog", r.dir + "/run/run.rawlog", "--model", model, "--robot", kParams + "b21.yaml",
                      "--nn-model", kParams + "b21_mlp.yaml", "--plant", r.dir + "/plant/plant.yaml", "--out", out}),
            0);
  const LoadedMap map = loadMapServer(out + "/map.yaml");
  return scoreMap(map.occupancy_probability, loadTruth(r.dir + "/plant/truth.yaml"),
                  loadTrajectoryPoints(r.dir + "/run/truth_path.txt"));
}

TEST(EndToEnd, SmoothCorridorMappedByTheMlpBeatsMrptStock) {
  const SimRun r = simulated("corridor2");
  const MapScore mlp = mapAndScore(r, "mlp");
  const MapScore mrpt = mapAndScore(r, "mrpt");
  std::printf("[ figures  ] corridor2 MLP: wall recall %.3f precision %.3f, false-free %.3f, balanced %.3f\n", mlp.wall_recall,
              mlp.wall_precision, mlp.false_free_rate, mlp.balanced_accuracy);
  std::printf("[ figures  ] corridor2 MRPT stock: wall recall %.3f precision %.3f, false-free %.3f, balanced %.3f\n",
              mrpt.wall_recall, mrpt.wall_precision, mrpt.false_free_rate, mrpt.balanced_accuracy);
  // Stated bar: the learned map keeps the smooth walls.
  EXPECT_GT(mlp.balanced_accuracy, 0.8);
  EXPECT_GT(mlp.wall_recall, 0.8);
  EXPECT_LT(mlp.false_free_rate, 0.15);
  EXPECT_GT(mlp.balanced_accuracy, mrpt.balanced_accuracy);
  EXPECT_LT(mlp.false_free_rate, mrpt.false_free_rate / 2);
  // The written files: map_server pair read by MRPT's tool, gridmap, summary.
  const std::string out = r.dir + "/map_mlp";
  for (const char* f : {"map.png", "map.yaml", "map.pgm", "map.gridmap.gz", "summary.json"}) EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  EXPECT_EQ(std::system(("cd " + out + " && ros-map-yaml2mrpt -q -w -i map.yaml > /dev/null 2>&1").c_str()), 0);
  const auto summary = nlohmann::json::parse(readTextFile(out + "/summary.json"));
  EXPECT_GT(summary["rings"].get<int>(), 50);
  EXPECT_EQ(summary["readings_skipped"].get<int>(), 0);
  EXPECT_FALSE(summary["partial"].get<bool>());
}

TEST(EndToEnd, ObservationsToMapLoadsThePlugin) {
  const SimRun r = simulated("plant1");
  const std::string plugin = std::string(SONAR_NN_PLUGIN_PATH);
  const std::string ini = r.dir + "/map.ini";
  std::ofstream(ini) << "[MappingApplication]\nmlpSonarGrid_count=1\n[MappingApplication_mlpSonarGrid_00_creationOpts]\n"
                        "min_x=-1\nmax_x=6\nmin_y=-1\nmax_y=5\nresolution=0.05\nmodel_file=" << kParams << "b21_mlp.yaml\n"
                     << "robot_config=" << kParams << "b21.yaml\n";
  // A sanitized build's plugin needs the sanitizer runtimes loaded first into MRPT's own
  // (unsanitized) program; its leaks are not ours to report.
  const char* runtimes = std::getenv("SONAR_NN_SANITIZER_PRELOAD");
  const std::string preload = runtimes && *runtimes ? "ASAN_OPTIONS=detect_leaks=0 LD_PRELOAD=" + std::string(runtimes) + ":" + plugin
                                                    : "LD_PRELOAD=" + plugin;
  const std::string cmd = preload + " observations2map " + ini + " " + r.dir + "/run/run.simplemap " + r.dir +
                          "/o2m < /dev/null > " + r.dir + "/o2m.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << readTextFile(r.dir + "/o2m.log");
  EXPECT_TRUE(fs::exists(r.dir + "/o2m_sonar_nn__SonarGridMap_00.png"));
  // The saved grid has walls and free space.
  mrpt::io::CFileGZInputStream in(r.dir + "/o2m_gridmap_no00.gridmap");
  mrpt::serialization::CSerializable::Ptr obj;
  mrpt::serialization::archiveFrom(in) >> obj;  // observations2map saved our class: RTTI must know it
  auto grid = std::dynamic_pointer_cast<SonarGridMap>(obj);
  ASSERT_TRUE(grid);
  EXPECT_LT(grid->getPos(0.0, 1.8), 0.35) << "P(free) at the west wall";
  EXPECT_GT(grid->getPos(2.4, 1.8), 0.65) << "P(free) in the room";
}

void writeRawlog(const std::string& path, const std::vector<std::pair<bool, std::vector<float>>>& records) {
  // Each record: (odometry first?, ranges of sonars 0..n-1 in one observation).
  mrpt::io::CFileGZOutputStream out(path);
  auto a = mrpt::serialization::archiveFrom(out);
  double t = 1.7e9;
  for (const auto& [odometry, ranges] : records) {
    if (odometry) {
      mrpt::obs::CObservationOdometry odo;
      odo.timestamp = mrpt::Clock::fromDouble(t);
      odo.odometry = mrpt::poses::CPose2D(1.0, 1.0, 0.0);
      a << odo;
    }
    mrpt::obs::CObservationRange obs;
    obs.timestamp = mrpt::Clock::fromDouble(t);
    obs.maxSensorDistance = 6.0f;
    for (size_t i = 0; i < ranges.size(); ++i) {
      mrpt::obs::CObservationRange::TMeasurement m;
      m.sensorID = static_cast<uint16_t>(i);
      m.sensedDistance = ranges[i];
      obs.sensedData.push_back(m);
    }
    a << obs;
    t += 0.25;
  }
}

TEST(MapCli, Rep117RangesAndMissingPosesAreCounted) {
  const std::string dir = test::scratchDir("rep117");
  std::vector<float> ring(24, 2.0f);
  ring[0] = std::numeric_limits<float>::quiet_NaN();
  ring[1] = std::numeric_limits<float>::infinity();
  ring[2] = -std::numeric_limits<float>::infinity();
  ring[3] = -1.0f;
  writeRawlog(dir + "/r.rawlog", {{false, ring}, {true, ring}, {true, ring}});
  ASSERT_EQ(cli::run({"map", "--rawlog", dir + "/r.rawlog", "--robot", kParams + "b21.yaml", "--out", dir + "/m"}), 0);
  const auto s = nlohmann::json::parse(readTextFile(dir + "/m/summary.json"));
  // Unknown sensor, then an invalid range, then a missing pose: the first ring (before any
  // odometry) has one NaN, one negative and 22 readings without a pose.
  EXPECT_EQ(s["skipped_reasons"]["no_pose"].get<int>(), 22);
  EXPECT_EQ(s["skipped_reasons"]["nan_range"].get<int>(), 3);
  EXPECT_EQ(s["skipped_reasons"]["negative_range"].get<int>(), 3);
  EXPECT_EQ(s["skipped_reasons"]["unknown_sensor"].get<int>(), 0);
  EXPECT_EQ(s["readings_skipped"].get<int>(), 28);
  EXPECT_EQ(s["readings_no_echo"].get<int>(), 2);
  EXPECT_EQ(s["readings_too_close"].get<int>(), 2);
  EXPECT_EQ(s["readings_used"].get<int>(), 2 * 22);
}

TEST(MapCli, CorruptRawlogExitsTwoUnlessKeepPartial) {
  const std::string dir = test::scratchDir("corrupt");
  std::vector<float> ring(24, 2.0f);
  std::vector<std::pair<bool, std::vector<float>>> records(40, {true, ring});
  writeRawlog(dir + "/full.rawlog", records);
  // Truncate the decompressed stream: rewrite the first bytes only.
  std::string raw;
  {
    mrpt::io::CFileGZInputStream in(dir + "/full.rawlog");
    std::vector<char> buf(1 << 20);
    const size_t n = in.Read(buf.data(), buf.size());
    raw.assign(buf.data(), n);
  }
  {
    mrpt::io::CFileGZOutputStream out(dir + "/cut.rawlog");
    out.Write(raw.data(), raw.size() * 2 / 3);
  }
  EXPECT_EQ(cli::run({"map", "--rawlog", dir + "/cut.rawlog", "--out", dir + "/m1"}), 2);
  EXPECT_TRUE(test::isEmptyOrMissing(dir + "/m1"));
  ASSERT_EQ(cli::run({"map", "--rawlog", dir + "/cut.rawlog", "--keep-partial", "--out", dir + "/m2"}), 0);
  const auto s = nlohmann::json::parse(readTextFile(dir + "/m2/summary.json"));
  EXPECT_TRUE(s["partial"].get<bool>());
  const std::string why = s["error"].get<std::string>();
  EXPECT_NE(why.find("record"), std::string::npos) << why;
  EXPECT_NE(why.find("truncated: the file ends inside a mrpt::obs::"), std::string::npos) << why;
  EXPECT_EQ(why.find("MRPT exception"), std::string::npos) << "MRPT's banner instead of the reason: " << why;
  // Bytes changed every kilobyte of the compressed file: named as damaged, not as empty.
  {
    std::string gz = readTextFile(dir + "/full.rawlog");
    for (size_t i = 512; i < gz.size(); i += 1024) gz[i] = static_cast<char>(gz[i] ^ 0x5a);
    std::ofstream(dir + "/damaged.rawlog", std::ios::binary) << gz;
  }
  testing::internal::CaptureStderr();
  EXPECT_EQ(cli::run({"map", "--rawlog", dir + "/damaged.rawlog", "--out", dir + "/m6"}), 2);
  const std::string damaged = testing::internal::GetCapturedStderr();
  EXPECT_NE(damaged.find("damaged.rawlog: record "), std::string::npos) << damaged;
  EXPECT_EQ(damaged.find("no odometry"), std::string::npos) << damaged;
  EXPECT_TRUE(test::isEmptyOrMissing(dir + "/m6"));
  // A model for another sonar count is refused; an unknown model name too.
  EXPECT_EQ(cli::run({"map", "--rawlog", dir + "/full.rawlog", "--robot", kParams + "pioneer16.yaml", "--out", dir + "/m3"}), 2);
  EXPECT_EQ(cli::run({"map", "--rawlog", dir + "/full.rawlog", "--model", "magic", "--out", dir + "/m4"}), 2);
  EXPECT_EQ(cli::run({"map", "--rawlog", dir + "/full.rawlog", "--model", "oracle", "--out", dir + "/m5"}), 2);
  for (const char* d : {"/m3", "/m4", "/m5"}) EXPECT_TRUE(test::isEmptyOrMissing(dir + d));
}

TEST(Eval, ResamplesAndPrintsTheFigures) {
  // A perfect map of the L-room's truth scores perfectly, even at another resolution and origin.
  const Plant room = test::lShapedRoom();
  const TruthGrid truth = rasteriseTruth(room, RasterOptions{0.05, 0.5});
  Raster<double> perfect;
  perfect.resolution_m = 0.025;
  perfect.origin = truth.origin - Vec2(0.3, 0.2);
  perfect.width = static_cast<int>(truth.width * 2 + 40);
  perfect.height = static_cast<int>(truth.height * 2 + 40);
  perfect.cells.assign(static_cast<size_t>(perfect.width) * perfect.height, 0.5);
  for (int iy = 0; iy < perfect.height; ++iy)
    for (int ix = 0; ix < perfect.width; ++ix) {
      const Vec2 c = perfect.cellCentre(ix, iy);
      const int tx = truth.xToIndex(c.x()), ty = truth.yToIndex(c.y());
      if (!truth.contains(tx, ty)) continue;
      const TruthCell t = truth.at(tx, ty);
      perfect.at(ix, iy) = t == TruthCell::kOcc ? 1.0 : t == TruthCell::kFree ? 0.0 : 0.5;
    }
  const std::vector<Vec2> path{Vec2(1, 1), Vec2(3, 1), Vec2(1, 3)};
  const MapScore s = scoreMap(perfect, truth, path);
  EXPECT_DOUBLE_EQ(s.wall_recall, 1.0);
  EXPECT_DOUBLE_EQ(s.free_recall, 1.0);
  EXPECT_DOUBLE_EQ(s.false_free_rate, 0.0);
  EXPECT_DOUBLE_EQ(s.auc, 1.0);
  EXPECT_NEAR(s.brier, 0.0, 1e-12);
  EXPECT_GT(s.cells_scored, 1000u);
  // An all-free map (what specular sonar and a cone model produce): walls missed, false free.
  Raster<double> all_free = perfect;
  std::fill(all_free.cells.begin(), all_free.cells.end(), 0.1);
  const MapScore f = scoreMap(all_free, truth, path);
  EXPECT_DOUBLE_EQ(f.wall_recall, 0.0);
  EXPECT_GT(f.false_free_rate, 0.1);
  EXPECT_DOUBLE_EQ(f.balanced_accuracy, 0.5);
  EXPECT_DOUBLE_EQ(s.wall_precision, 1.0);
  // A map that calls one band of free cells beside every wall occupied: thick walls lose
  // precision, not recall.
  Raster<double> thick = perfect;
  for (int iy = 1; iy + 1 < thick.height; ++iy)
    for (int ix = 1; ix + 1 < thick.width; ++ix) {
      if (perfect.at(ix, iy) != 0.0) continue;
      for (int d = -3; d <= 3; ++d) {
        if (perfect.at(std::clamp(ix + d, 0, thick.width - 1), iy) == 1.0 || perfect.at(ix, std::clamp(iy + d, 0, thick.height - 1)) == 1.0) {
          thick.at(ix, iy) = 1.0;
        }
      }
    }
  const MapScore t = scoreMap(thick, truth, path);
  EXPECT_DOUBLE_EQ(t.wall_recall, 1.0);
  EXPECT_LT(t.wall_precision, 0.8);
  EXPECT_GT(t.wall_precision, 0.2);

  // The CLI prints the same figures as JSON.
  const std::string dir = test::scratchDir("eval");
  MapServerMeta meta;
  meta.resolution_m = perfect.resolution_m;
  meta.origin = perfect.origin;
  meta.occupied_thresh = kMapOccupiedThreshold;
  meta.free_thresh = kMapFreeThreshold;
  writeMapServer(dir + "/map.yaml", occupancyToGrey(thick), meta);
  writeMapServer(dir + "/truth.yaml", truthToGrey(truth), MapServerMeta{"", truth.resolution_m, truth.origin});
  std::ofstream(dir + "/path.txt") << "0 1 1 0\n1 3 1 0\n2 1 3 0\n";
  testing::internal::CaptureStdout();
  const int code = cli::run({"eval", "--map", dir + "/map.yaml", "--truth", dir + "/truth.yaml", "--trajectory", dir + "/path.txt"});
  const std::string out = testing::internal::GetCapturedStdout();
  ASSERT_EQ(code, 0);
  const auto j = nlohmann::json::parse(out);
  for (const char* key : {"wall_recall", "wall_precision", "free_recall", "false_free_rate", "balanced_accuracy", "auc", "brier",
                          "cells_scored"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  // The map went through 8-bit grey values: the figures agree to that precision.
  EXPECT_NEAR(j["wall_recall"].get<double>(), t.wall_recall, 1e-9);
  EXPECT_NEAR(j["wall_precision"].get<double>(), t.wall_precision, 0.02);
  EXPECT_NEAR(j["balanced_accuracy"].get<double>(), t.balanced_accuracy, 0.02);
}

}  // namespace
}  // namespace sonar_nn
