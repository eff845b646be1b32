#include "sonar_nn_mapping/world/presets.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "sonar_nn_mapping/common/error.h"

namespace sonar_nn {
namespace {

constexpr double kSmooth = Surface::kSmooth;
constexpr double kRough = Surface::kRough;

// A closed chain of walls through the given corners.
void addLoop(Plant& plant, const std::vector<Vec2>& corners, double roughness) {
  for (size_t i = 0; i < corners.size(); ++i) {
    plant.walls.push_back(Wall{corners[i], corners[(i + 1) % corners.size()], Surface{roughness}});
  }
}

std::vector<Vec2> box(double x0, double y0, double x1, double y1) {
  return {Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)};
}

Plant plant1() {
  Plant p;
  p.name = "plant1";
  p.description = "Smooth veneered-wood room, 4.8 m x 3.6 m, with a cabinet and a pillar (seed paper Figs. 2-4)";
  addLoop(p, box(0.0, 0.0, 4.8, 3.6), kSmooth);
  p.polygons.push_back(PolygonObstacle{box(3.3, 2.5, 4.1, 3.0), Surface{kSmooth}});
  p.cylinders.push_back(Cylinder{Vec2(1.4, 2.5), 0.15, Surface{kSmooth}});
  p.start = Pose2{1.2, 1.2, 0.0};
  p.waypoints = {Vec2(1.2, 1.2), Vec2(3.6, 1.2), Vec2(2.4, 1.8)};
  p.doorways = {Doorway{"pillar to north wall", Vec2(1.4, 2.65), Vec2(1.4, 3.6)},
                Doorway{"pillar to cabinet", Vec2(1.55, 2.75), Vec2(3.3, 2.75)}};
  return p;
}

// The room used by plant2 (smooth) and plant3 (rough): an L-shaped 6 m x 4.5 m room with a
// wall pier, a cylinder and a box, so that planes, corners, edges and cylinders all appear.
Plant lRoom(const std::string& name, const std::string& description, double roughness) {
  Plant p;
  p.name = name;
  p.description = description;
  addLoop(p,
          {Vec2(0.0, 0.0), Vec2(6.0, 0.0), Vec2(6.0, 3.0), Vec2(4.0, 3.0), Vec2(4.0, 4.5),
           Vec2(1.6, 4.5), Vec2(1.6, 4.1), Vec2(1.2, 4.1), Vec2(1.2, 4.5), Vec2(0.0, 4.5)},
          roughness);
  p.cylinders.push_back(Cylinder{Vec2(2.9, 2.0), 0.2, Surface{roughness}});
  p.polygons.push_back(PolygonObstacle{box(4.8, 0.0 + 0.9, 5.4, 1.4), Surface{roughness}});
  p.start = Pose2{1.0, 1.0, 0.0};
  p.doorways = {Doorway{"mouth of the north wing", Vec2(0.0, 3.0), Vec2(4.0, 3.0)},
                Doorway{"pillar to south wall", Vec2(2.9, 0.0), Vec2(2.9, 1.8)},
                Doorway{"box to south wall", Vec2(5.1, 0.0), Vec2(5.1, 0.9)}};
  return p;
}

Plant corridor1() {
  Plant p;
  p.name = "corridor1";
  p.description = "Corridor 10 m x 1.8 m: the south wall painted (rough), the north wall tiled (smooth), with a door recess (seed paper Fig. 8)";
  const double kPainted = kRough;
  const double kTiled = kSmooth;
  p.walls.push_back(Wall{Vec2(0.0, 0.0), Vec2(10.0, 0.0), Surface{kPainted}});
  p.walls.push_back(Wall{Vec2(10.0, 0.0), Vec2(10.0, 1.8), Surface{kPainted}});
  p.walls.push_back(Wall{Vec2(10.0, 1.8), Vec2(6.0, 1.8), Surface{kTiled}});
  // Door recess in the tiled wall.
  p.walls.push_back(Wall{Vec2(6.0, 1.8), Vec2(6.0, 2.1), Surface{kTiled}});
  p.walls.push_back(Wall{Vec2(6.0, 2.1), Vec2(5.0, 2.1), Surface{kTiled}});
  p.walls.push_back(Wall{Vec2(5.0, 2.1), Vec2(5.0, 1.8), Surface{kTiled}});
  p.walls.push_back(Wall{Vec2(5.0, 1.8), Vec2(0.0, 1.8), Surface{kTiled}});
  p.walls.push_back(Wall{Vec2(0.0, 1.8), Vec2(0.0, 0.0), Surface{kPainted}});
  p.start = Pose2{0.7, 0.9, 0.0};
  p.doorways = {Doorway{"west part", Vec2(2.5, 0.0), Vec2(2.5, 1.8)}, Doorway{"east part", Vec2(8.0, 0.0), Vec2(8.0, 1.8)}};
  return p;
}

Plant corridor2() {
  Plant p;
  p.name = "corridor2";
  p.description = "L-shaped corridor with wooden (smooth) walls, 1.6 m wide, 8 m and 5 m legs (seed paper Fig. 9)";
  addLoop(p,
          {Vec2(0.0, 0.0), Vec2(8.0, 0.0), Vec2(8.0, 5.0), Vec2(6.4, 5.0), Vec2(6.4, 1.6),
           Vec2(0.0, 1.6)},
          kSmooth);
  p.start = Pose2{0.7, 0.8, 0.0};
  p.doorways = {Doorway{"long leg", Vec2(4.0, 0.0), Vec2(4.0, 1.6)}, Doorway{"short leg", Vec2(6.4, 3.3), Vec2(8.0, 3.3)}};
  return p;
}

// The random plants' dimensions and odds (changing any changes every random plant).
constexpr double kRoomMin_m = 2.6, kRoomMaxX_m = 4.6, kRoomMaxY_m = 4.2;  // grid cell sides
constexpr double kRoomSidesPerMetre = 20.0;                               // sides rounded to 5 cm
constexpr double kDoorMin_m = 0.9, kDoorMax_m = 1.4;                      // doorway widths
constexpr double kDoorJamb_m = 0.4;          // wall kept at each end of a doorway's wall piece
constexpr double kMergeChance = 0.25;        // a tree edge becomes no wall: rooms merge
constexpr double kExtraDoorChance = 0.4;     // a non-tree edge still gets a doorway
constexpr double kObstacleChance = 0.6;      // a room gets an obstacle ...
constexpr double kCylinderChance = 0.5;      // ... a cylinder, else a box
constexpr double kBoxMin_m = 0.3, kBoxMax_m = 0.7;            // box sides
constexpr double kObstacleStartGap_m = 0.8;  // obstacles keep this far from the start
constexpr double kMixedRoughnessMin = 0.1, kMixedRoughnessMax = 0.9;


// Deterministic uniform numbers from the raw 64-bit engine output, so that a seed gives the
// same plant with any standard library.
class Uniform {
 public:
  explicit Uniform(std::uint64_t seed) : engine_(seed) {}
  double real(double lo, double hi) {
    const double u = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
    return lo + (hi - lo) * u;
  }
  int integer(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(engine_() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  bool chance(double p) { return real(0.0, 1.0) < p; }

 private:
  std::mt19937_64 engine_;
};

double drawRoughness(Uniform& u, SurfaceMix mix) {
  switch (mix) {
    case SurfaceMix::kSmooth:
      return kSmooth;
    case SurfaceMix::kRough:
      return kRough;
    case SurfaceMix::kMixed:
      break;
  }
  const int kind = u.integer(0, 2);
  if (kind == 0) return kSmooth;
  if (kind == 1) return kRough;
  return std::round(u.real(kMixedRoughnessMin, kMixedRoughnessMax) * 100.0) / 100.0;
}

struct GridLayout {
  std::vector<double> xs;  // column boundaries
  std::vector<double> ys;  // row boundaries
  int cols() const { return static_cast<int>(xs.size()) - 1; }
  int rows() const { return static_cast<int>(ys.size()) - 1; }
};

// A wall piece along a grid edge from p to q, optionally with a doorway (recorded in `doors`).
void addEdgeWall(std::vector<Wall>& walls, std::vector<Doorway>& doors, const Vec2& p, const Vec2& q, bool doorway, Uniform& u,
                 double roughness) {
  if (!doorway) {
    walls.push_back(Wall{p, q, Surface{roughness}});
    return;
  }
  const double len = (q - p).norm();
  const double width = u.real(kDoorMin_m, std::min(kDoorMax_m, len - 2 * kDoorJamb_m));
  const double start = u.real(kDoorJamb_m, len - kDoorJamb_m - width);
  const Vec2 dir = (q - p) / len;
  walls.push_back(Wall{p, p + dir * start, Surface{roughness}});
  walls.push_back(Wall{p + dir * (start + width), q, Surface{roughness}});
  doors.push_back(Doorway{"door " + std::to_string(doors.size() + 1), p + dir * start, p + dir * (start + width)});
}

}  // namespace

std::vector<PresetInfo> listPresets() {
  std::vector<PresetInfo> out;
  for (const char* name : {"plant1", "plant2", "plant3", "corridor1", "corridor2"}) {
    out.push_back(PresetInfo{name, makePreset(name).description});
  }
  return out;
}

Plant makePreset(const std::string& name) {
  if (name == "plant1") return plant1();
  if (name == "plant2") {
    return lRoom("plant2", "Smooth-walled L-shaped room, 6 m x 4.5 m, high specular probability (seed paper Fig. 6)", kSmooth);
  }
  if (name == "plant3") {
    return lRoom("plant3", "The plant2 room with rough (granular paint) walls: near-ideal sonar (seed paper Fig. 7)", kRough);
  }
  if (name == "corridor1") return corridor1();
  if (name == "corridor2") return corridor2();
  throw InputError("unknown preset '" + name + "' (known: plant1, plant2, plant3, corridor1, corridor2)");
}

SurfaceMix parseSurfaceMix(const std::string& text, const std::string& where) {
  if (text == "smooth") return SurfaceMix::kSmooth;
  if (text == "rough") return SurfaceMix::kRough;
  if (text == "mixed") return SurfaceMix::kMixed;
  throw InputError(where + ": '" + text + "' is not one of smooth, rough, mixed");
}

std::string surfaceMixName(SurfaceMix mix) {
  switch (mix) {
    case SurfaceMix::kSmooth:
      return "smooth";
    case SurfaceMix::kRough:
      return "rough";
    case SurfaceMix::kMixed:
      return "mixed";
  }
  return "smooth";
}

std::vector<Wall> mergeCollinearWalls(const std::vector<Wall>& walls) {
  constexpr double kTol = 1e-6;
  std::vector<Wall> out;
  std::vector<bool> used(walls.size(), false);
  for (size_t i = 0; i < walls.size(); ++i) {
    if (used[i]) continue;
    Wall merged = walls[i];
    used[i] = true;
    bool grew = true;
    while (grew) {
      grew = false;
      const Vec2 dir = (merged.b - merged.a).normalized();
      for (size_t j = 0; j < walls.size(); ++j) {
        if (used[j] || walls[j].surface.roughness != merged.surface.roughness) continue;
        const Wall& w = walls[j];
        const Vec2 normal(-dir.y(), dir.x());
        if (std::abs(normal.dot(w.a - merged.a)) > kTol || std::abs(normal.dot(w.b - merged.a)) > kTol) continue;
        // Projections on the merged wall's axis.
        const double m0 = 0.0, m1 = (merged.b - merged.a).dot(dir);
        const double w0 = (w.a - merged.a).dot(dir), w1 = (w.b - merged.a).dot(dir);
        const double lo = std::min(w0, w1), hi = std::max(w0, w1);
        if (lo > m1 + kTol || hi < m0 - kTol) continue;  // disjoint
        const double nlo = std::min(m0, lo), nhi = std::max(m1, hi);
        const Vec2 base = merged.a;
        merged.a = base + dir * nlo;
        merged.b = base + dir * nhi;
        used[j] = true;
        grew = true;
      }
    }
    out.push_back(merged);
  }
  return out;
}

namespace {

// Column and row boundaries of the room grid.
GridLayout drawGrid(Uniform& u) {
  GridLayout grid;
  const int cols = u.integer(2, 3);
  const int rows = u.integer(1, 2);
  grid.xs.push_back(0.0);
  for (int c = 0; c < cols; ++c) grid.xs.push_back(grid.xs.back() + std::round(u.real(kRoomMin_m, kRoomMaxX_m) * kRoomSidesPerMetre) / kRoomSidesPerMetre);
  grid.ys.push_back(0.0);
  for (int r = 0; r < rows; ++r) grid.ys.push_back(grid.ys.back() + std::round(u.real(kRoomMin_m, kRoomMaxY_m) * kRoomSidesPerMetre) / kRoomSidesPerMetre);
  return grid;
}

// A connected set of grid cells grown from a random one, and the edges it grew along.
struct RoomSet {
  std::vector<int> in_set;                     ///< per grid cell
  std::vector<int> order;                      ///< cells in the order they joined; order[0] holds the start
  std::vector<std::pair<int, int>> tree_edges;  ///< (lower cell, higher cell)
  bool inside(const GridLayout& g, int cx, int cy) const {
    return cx >= 0 && cy >= 0 && cx < g.cols() && cy < g.rows() && in_set[cy * g.cols() + cx];
  }
  bool isTreeEdge(int a, int b) const {
    return std::find(tree_edges.begin(), tree_edges.end(), std::make_pair(std::min(a, b), std::max(a, b))) != tree_edges.end();
  }
};

RoomSet growRooms(Uniform& u, const GridLayout& grid) {
  const int cols = grid.cols(), rows = grid.rows(), cells = cols * rows;
  const int wanted = u.integer(2, cells);
  RoomSet rooms;
  rooms.in_set.assign(cells, 0);
  rooms.order = {u.integer(0, cells - 1)};
  rooms.in_set[rooms.order[0]] = 1;
  while (static_cast<int>(rooms.order.size()) < wanted) {
    std::vector<std::pair<int, int>> frontier;
    for (int c : rooms.order) {
      const int cx = c % cols, cy = c / cols;
      const int nx[4] = {cx + 1, cx - 1, cx, cx};
      const int ny[4] = {cy, cy, cy + 1, cy - 1};
      for (int k = 0; k < 4; ++k) {
        if (nx[k] < 0 || ny[k] < 0 || nx[k] >= cols || ny[k] >= rows) continue;
        const int n = ny[k] * cols + nx[k];
        if (!rooms.in_set[n]) frontier.emplace_back(c, n);
      }
    }
    const auto [from, to] = frontier[u.integer(0, static_cast<int>(frontier.size()) - 1)];
    rooms.in_set[to] = 1;
    rooms.order.push_back(to);
    rooms.tree_edges.emplace_back(std::min(from, to), std::max(from, to));
  }
  return rooms;
}

// Walls along every grid edge that has a room on at least one side: between two rooms a
// tree edge may vanish (the rooms merge) or gets a doorway, another edge sometimes gets one.
// Each grid line keeps one surface so that straight runs merge into single walls.
std::vector<Wall> roomWalls(Uniform& u, SurfaceMix mix, const GridLayout& grid, const RoomSet& rooms, std::vector<Doorway>& doors) {
  const int cols = grid.cols(), rows = grid.rows();
  std::map<std::pair<int, int>, double> line_roughness;  // (axis, index) -> roughness
  auto roughnessOf = [&](int axis, int index) {
    auto it = line_roughness.find({axis, index});
    if (it == line_roughness.end()) it = line_roughness.emplace(std::make_pair(axis, index), drawRoughness(u, mix)).first;
    return it->second;
  };
  std::vector<Wall> walls;
  auto edge = [&](const Vec2& p, const Vec2& q, bool side_a, bool side_b, int cell_a, int cell_b, double rough) {
    if (side_a && side_b) {
      const bool tree = rooms.isTreeEdge(cell_a, cell_b);
      if (tree && u.chance(kMergeChance)) {  // merged into one larger room: the whole edge is open
        doors.push_back(Doorway{"opening " + std::to_string(doors.size() + 1), p, q});
        return;
      }
      addEdgeWall(walls, doors, p, q, tree || u.chance(kExtraDoorChance), u, rough);
    } else {
      addEdgeWall(walls, doors, p, q, false, u, rough);
    }
  };
  for (int cy = 0; cy < rows; ++cy) {
    for (int cx = 0; cx <= cols; ++cx) {  // vertical edges, between (cx-1, cy) and (cx, cy)
      const bool left = rooms.inside(grid, cx - 1, cy), right = rooms.inside(grid, cx, cy);
      if (!left && !right) continue;
      const double rough = roughnessOf(0, cx);
      edge(Vec2(grid.xs[cx], grid.ys[cy]), Vec2(grid.xs[cx], grid.ys[cy + 1]), left, right, cy * cols + cx - 1, cy * cols + cx,
           rough);
    }
  }
  for (int cy = 0; cy <= rows; ++cy) {
    for (int cx = 0; cx < cols; ++cx) {  // horizontal edges, between (cx, cy-1) and (cx, cy)
      const bool below = rooms.inside(grid, cx, cy - 1), above = rooms.inside(grid, cx, cy);
      if (!below && !above) continue;
      const double rough = roughnessOf(1, cy);
      edge(Vec2(grid.xs[cx], grid.ys[cy]), Vec2(grid.xs[cx + 1], grid.ys[cy]), below, above, (cy - 1) * cols + cx,
           cy * cols + cx, rough);
    }
  }
  return walls;
}

// At most one obstacle per room, kept at least 0.9 m from the room's walls and away from
// the start.
void addObstacles(Uniform& u, SurfaceMix mix, const GridLayout& grid, const RoomSet& rooms, const Vec2& start, Plant& plant) {
  constexpr double kClearance_m = 0.9;
  const int cols = grid.cols();
  for (int c : rooms.order) {
    if (!u.chance(kObstacleChance)) continue;
    const double x0 = grid.xs[c % cols] + kClearance_m, x1 = grid.xs[c % cols + 1] - kClearance_m;
    const double y0 = grid.ys[c / cols] + kClearance_m, y1 = grid.ys[c / cols + 1] - kClearance_m;
    const bool cylinder = u.chance(kCylinderChance);
    const double rough = drawRoughness(u, mix);
    if (cylinder) {
      const double r = std::round(u.real(kRandomCylinderMinRadius_m, kRandomCylinderMaxRadius_m) * 100.0) / 100.0;
      const Vec2 centre(u.real(x0 + r, std::max(x0 + r, x1 - r)), u.real(y0 + r, std::max(y0 + r, y1 - r)));
      if ((centre - start).norm() < r + kObstacleStartGap_m) continue;
      plant.cylinders.push_back(Cylinder{centre, r, Surface{rough}});
    } else {
      const double w = std::round(u.real(kBoxMin_m, kBoxMax_m) * 100.0) / 100.0;
      const double h = std::round(u.real(kBoxMin_m, kBoxMax_m) * 100.0) / 100.0;
      const double bx = u.real(x0, std::max(x0, x1 - w)), by = u.real(y0, std::max(y0, y1 - h));
      const Vec2 centre(bx + w / 2, by + h / 2);
      if ((centre - start).norm() < std::hypot(w, h) / 2 + kObstacleStartGap_m) continue;
      plant.polygons.push_back(PolygonObstacle{box(bx, by, bx + w, by + h), Surface{rough}});
    }
  }
}

}  // namespace

Plant makeRandomPlant(std::uint64_t seed, SurfaceMix mix) {
  Uniform u(seed * 0x9E3779B97F4A7C15ULL + 0x5EED);
  const GridLayout grid = drawGrid(u);
  const RoomSet rooms = growRooms(u, grid);
  std::vector<Doorway> doors;
  const std::vector<Wall> walls = roomWalls(u, mix, grid, rooms, doors);

  Plant plant;
  plant.name = "random-" + std::to_string(seed) + "-" + surfaceMixName(mix);
  plant.description = "Random plant, seed " + std::to_string(seed) + ", " + surfaceMixName(mix) + " surfaces, " +
                      std::to_string(rooms.order.size()) + " rooms";
  plant.walls = mergeCollinearWalls(walls);
  plant.doorways = std::move(doors);
  // The start: the centre of the first room.
  const int first = rooms.order[0], cols = grid.cols();
  const Vec2 start((grid.xs[first % cols] + grid.xs[first % cols + 1]) / 2.0,
                   (grid.ys[first / cols] + grid.ys[first / cols + 1]) / 2.0);
  plant.start = Pose2{start.x(), start.y(), 0.0};
  addObstacles(u, mix, grid, rooms, start, plant);
  return plant;
}

}  // namespace sonar_nn
