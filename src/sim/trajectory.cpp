#include "sonar_nn_mapping/sim/trajectory.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <queue>
#include <sstream>

#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/world/raycast.h"

namespace sonar_nn {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kGridResolution_m = 0.05;   // the planning grid
constexpr double kGridMargin_m = 0.5;        // of OUT cells around the plant
constexpr double kCrowdingReach_m = 0.8;     // cells nearer a wall than this cost more ...
constexpr double kCrowdingWeight = 2.0;      // ... up to 1 + this times the plain step
constexpr double kStopSampleStep_m = 0.1;    // wall samples a candidate stop must see
constexpr double kSightBackoff_m = 0.02;     // a sight line ends this short of its wall sample
constexpr double kCoverageSampleStep_m = 0.05;


// Points every `step_m` along every reflecting outline.
std::vector<Vec2> wallSamples(const Plant& plant, double step_m) {
  std::vector<Vec2> out;
  for (const auto& w : plant.allSegments()) {
    const int n = std::max(1, static_cast<int>(std::ceil(w.length() / step_m)));
    for (int k = 0; k <= n; ++k) out.push_back(w.a + (w.b - w.a) * (static_cast<double>(k) / n));
  }
  for (const auto& c : plant.cylinders) {
    const int n = std::max(8, static_cast<int>(std::ceil(2 * M_PI * c.radius_m / step_m)));
    for (int k = 0; k < n; ++k) {
      const double a = 2 * M_PI * k / n;
      out.push_back(c.centre + c.radius_m * Vec2(std::cos(a), std::sin(a)));
    }
  }
  return out;
}

// The planning grid: which cells a robot centre may occupy, and their clearance.
struct PlanningGrid {
  TruthGrid truth;
  cv::Mat clearance_m;  // CV_32F, rows = iy (not flipped)
  std::vector<char> safe;
  double needed_m = 0.0;

  int index(int ix, int iy) const { return iy * truth.width + ix; }
  bool isSafe(int ix, int iy) const { return truth.contains(ix, iy) && safe[index(ix, iy)]; }
  float clearance(int ix, int iy) const { return clearance_m.at<float>(iy, ix); }
};

PlanningGrid makePlanningGrid(const Plant& plant, const RobotConfig& robot) {
  PlanningGrid g;
  g.truth = rasteriseTruth(plant, RasterOptions{kGridResolution_m, kGridMargin_m});
  cv::Mat free_mask(g.truth.height, g.truth.width, CV_8UC1);
  for (int iy = 0; iy < g.truth.height; ++iy) {
    for (int ix = 0; ix < g.truth.width; ++ix) {
      free_mask.at<std::uint8_t>(iy, ix) = g.truth.at(ix, iy) == TruthCell::kFree ? 255 : 0;
    }
  }
  cv::distanceTransform(free_mask, g.clearance_m, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  g.clearance_m *= kGridResolution_m;
  // One extra cell absorbs the raster's quantisation; exact checks happen on the final path.
  g.needed_m = robot.robot_radius_m + robot.motion.clearance_margin_m + kGridResolution_m;
  g.safe.assign(g.truth.cells.size(), 0);
  for (int iy = 0; iy < g.truth.height; ++iy) {
    for (int ix = 0; ix < g.truth.width; ++ix) g.safe[g.index(ix, iy)] = g.clearance(ix, iy) >= g.needed_m;
  }
  return g;
}

// Dijkstra over safe cells (8-connected), preferring open space. Returns the cost field and
// predecessors.
struct CostField {
  std::vector<double> cost;
  std::vector<int> previous;
};

CostField dijkstra(const PlanningGrid& g, int source) {
  CostField f;
  f.cost.assign(g.safe.size(), kInf);
  f.previous.assign(g.safe.size(), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  f.cost[source] = 0.0;
  queue.emplace(0.0, source);
  const int w = g.truth.width;
  while (!queue.empty()) {
    const auto [c, i] = queue.top();
    queue.pop();
    if (c > f.cost[i]) continue;
    const int ix = i % w, iy = i / w;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !g.isSafe(ix + dx, iy + dy)) continue;
        const int j = g.index(ix + dx, iy + dy);
        // Cells near walls cost more, so paths keep to the middle of open space.
        const double crowding =
            1.0 + kCrowdingWeight * std::max(0.0, kCrowdingReach_m - g.clearance(ix + dx, iy + dy)) / kCrowdingReach_m;
        const double step = std::hypot(dx, dy) * kGridResolution_m * crowding;
        if (c + step < f.cost[j]) {
          f.cost[j] = c + step;
          f.previous[j] = i;
          queue.emplace(c + step, j);
        }
      }
    }
  }
  return f;
}

bool straightLegIsSafe(const PlanningGrid& g, const Vec2& a, const Vec2& b) {
  const double len = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(len / (kGridResolution_m / 2))));
  for (int k = 0; k <= n; ++k) {
    const Vec2 p = a + (b - a) * (static_cast<double>(k) / n);
    if (!g.isSafe(g.truth.xToIndex(p.x()), g.truth.yToIndex(p.y()))) return false;
  }
  return true;
}

// Removes intermediate points wherever a straight leg stays on safe cells.
std::vector<Vec2> shortcut(const PlanningGrid& g, const std::vector<Vec2>& path) {
  if (path.size() < 3) return path;
  std::vector<Vec2> out{path.front()};
  size_t i = 0;
  while (i + 1 < path.size()) {
    size_t j = path.size() - 1;
    while (j > i + 1 && !straightLegIsSafe(g, path[i], path[j])) --j;
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

}  // namespace

double Trajectory::duration(const MotionLimits& motion) const {
  double t = 0.0, heading = start_heading_rad;
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    const Vec2 d = points[i + 1] - points[i];
    if (d.norm() < 1e-9) continue;
    const double h = std::atan2(d.y(), d.x());
    t += std::abs(wrapPi(h - heading)) / motion.turn_rate_radps + d.norm() / motion.speed_mps;
    heading = h;
  }
  return t;
}

Pose2 Trajectory::poseAt(double t, const MotionLimits& motion) const {
  double heading = start_heading_rad;
  if (points.empty()) return Pose2{};
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    const Vec2 d = points[i + 1] - points[i];
    const double len = d.norm();
    if (len < 1e-9) continue;
    const double h = std::atan2(d.y(), d.x());
    const double turn = wrapPi(h - heading);
    const double turn_time = std::abs(turn) / motion.turn_rate_radps;
    if (t <= turn_time) {
      const double a = heading + (turn_time > 0 ? turn * t / turn_time : 0.0);
      return Pose2{points[i].x(), points[i].y(), wrapPi(a)};
    }
    t -= turn_time;
    const double drive_time = len / motion.speed_mps;
    if (t <= drive_time) {
      const Vec2 p = points[i] + d * (t / drive_time);
      return Pose2{p.x(), p.y(), h};
    }
    t -= drive_time;
    heading = h;
  }
  return Pose2{points.back().x(), points.back().y(), wrapPi(heading)};
}

Trajectory planAutoTrajectory(const Plant& plant, const RobotConfig& robot, const AutoTrajectoryOptions& options) {
  if (!plant.start) throw InputError(plant.name + ": the plant has no start pose for the automatic trajectory");
  const PlanningGrid g = makePlanningGrid(plant, robot);
  const Vec2 start(plant.start->x, plant.start->y);
  const int sx = g.truth.xToIndex(start.x()), sy = g.truth.yToIndex(start.y());
  if (!g.isSafe(sx, sy)) {
    throw InputError(plant.name + ": start: the start pose (" + std::to_string(start.x()) + ", " + std::to_string(start.y()) +
                     ") is too close to a surface for the robot's footprint");
  }
  const int source = g.index(sx, sy);
  const CostField from_start = dijkstra(g, source);

  // Candidate stops on a lattice, reachable from the start.
  const RayCaster caster(plant);
  const std::vector<Vec2> samples = wallSamples(plant, kStopSampleStep_m);
  std::vector<Vec2> candidates;
  std::vector<std::vector<int>> sees;
  const int stride = std::max(1, static_cast<int>(std::round(options.candidate_spacing_m / kGridResolution_m)));
  for (int iy = 0; iy < g.truth.height; iy += stride) {
    for (int ix = 0; ix < g.truth.width; ix += stride) {
      if (!g.isSafe(ix, iy) || from_start.cost[g.index(ix, iy)] == kInf) continue;
      const Vec2 c = g.truth.cellCentre(ix, iy);
      std::vector<int> seen;
      for (size_t k = 0; k < samples.size(); ++k) {
        const Vec2 to = samples[k] - c;
        const double d = to.norm();
        if (d > options.sensing_reach_m) continue;
        if (caster.clearLine(c, samples[k] - kSightBackoff_m * to / d, 1e-4)) seen.push_back(static_cast<int>(k));
      }
      if (!seen.empty()) {
        candidates.push_back(c);
        sees.push_back(std::move(seen));
      }
    }
  }
  // Greedy set cover of the wall samples that any stop can see.
  std::vector<char> coverable(samples.size(), 0), covered(samples.size(), 0);
  for (const auto& s : sees) for (int k : s) coverable[k] = 1;
  const size_t total = std::count(coverable.begin(), coverable.end(), 1);
  size_t done = 0;
  std::vector<Vec2> stops;
  while (total > 0 && done < options.min_coverage * total) {
    size_t best = 0, best_gain = 0;
    for (size_t c = 0; c < candidates.size(); ++c) {
      size_t gain = 0;
      for (int k : sees[c]) gain += !covered[k];
      if (gain > best_gain) {
        best_gain = gain;
        best = c;
      }
    }
    if (best_gain == 0) break;
    for (int k : sees[best]) {
      if (!covered[k]) {
        covered[k] = 1;
        ++done;
      }
    }
    stops.push_back(candidates[best]);
  }

  // Visit the stops nearest-first along grid shortest paths.
  std::vector<Vec2> path{start};
  int current = source;
  std::vector<char> visited(stops.size(), 0);
  for (size_t n = 0; n < stops.size(); ++n) {
    const CostField field = n == 0 ? from_start : dijkstra(g, current);
    int next = -1;
    double next_cost = kInf;
    for (size_t s = 0; s < stops.size(); ++s) {
      if (visited[s]) continue;
      const double c = field.cost[g.index(g.truth.xToIndex(stops[s].x()), g.truth.yToIndex(stops[s].y()))];
      if (c < next_cost) {
        next_cost = c;
        next = static_cast<int>(s);
      }
    }
    if (next < 0) break;
    visited[next] = 1;
    const int goal = g.index(g.truth.xToIndex(stops[next].x()), g.truth.yToIndex(stops[next].y()));
    std::vector<Vec2> leg;
    for (int i = goal; i != current && i >= 0; i = field.previous[i]) leg.push_back(g.truth.cellCentre(i % g.truth.width, i / g.truth.width));
    std::reverse(leg.begin(), leg.end());
    std::vector<Vec2> with_start{path.back()};
    with_start.insert(with_start.end(), leg.begin(), leg.end());
    const std::vector<Vec2> short_leg = shortcut(g, with_start);
    path.insert(path.end(), short_leg.begin() + 1, short_leg.end());
    current = goal;
  }
  return Trajectory{path, plant.start->phi};
}

Trajectory loadWaypointTrajectory(const std::string& path, const Plant& plant, const RobotConfig& robot) {
  std::istringstream in(readTextFile(path));
  Trajectory t;
  std::string line;
  int line_no = 0;
  const TruthGrid truth = rasteriseTruth(plant, RasterOptions{kGridResolution_m, kGridMargin_m});
  auto where = [&](int n) { return path + ":" + std::to_string(n) + ": "; };
  bool first = true;
  while (std::getline(in, line)) {
    ++line_no;
    const std::vector<double> v = parseNumberLine(line, path + ":" + std::to_string(line_no));
    if (v.empty()) continue;
    if (v.size() != 2 && v.size() != 3) throw InputError(where(line_no) + "expected 'x y' or 'x y phi'");
    const Vec2 p(v[0], v[1]);
    const int ix = truth.xToIndex(p.x()), iy = truth.yToIndex(p.y());
    if (!truth.contains(ix, iy) || truth.at(ix, iy) != TruthCell::kFree || insideObstacle(plant, p)) {
      std::ostringstream xy;
      xy << "(" << p.x() << ", " << p.y() << ")";
      throw InputError(where(line_no) + "waypoint " + xy.str() + " is not in the plant's free interior (inside a wall or obstacle, or outside)");
    }
    const double clearance = distanceToNearestSurface(plant, p);
    if (clearance < robot.robot_radius_m) {
      throw InputError(where(line_no) + "waypoint is " + std::to_string(clearance) + " m from a surface, less than the robot radius " +
                       std::to_string(robot.robot_radius_m) + " m");
    }
    if (!t.points.empty()) {
      Trajectory leg{{t.points.back(), p}, 0.0};
      if (minimumClearance(leg, plant) < robot.robot_radius_m) {
        throw InputError(where(line_no) + "the straight leg to this waypoint passes closer to a surface than the robot radius");
      }
    }
    if (first && v.size() == 3) t.start_heading_rad = v[2];
    first = false;
    t.points.push_back(p);
  }
  if (t.points.size() < 2) throw InputError(path + ": a trajectory needs at least two waypoints");
  return t;
}

double minimumClearance(const Trajectory& trajectory, const Plant& plant, double step_m) {
  double best = kInf;
  for (size_t i = 0; i + 1 < trajectory.points.size() || (i == 0 && trajectory.points.size() == 1); ++i) {
    const Vec2 a = trajectory.points[i];
    const Vec2 b = trajectory.points.size() > 1 ? trajectory.points[i + 1] : a;
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step_m)));
    for (int k = 0; k <= n; ++k) {
      const Vec2 p = a + (b - a) * (static_cast<double>(k) / n);
      const double d = insideObstacle(plant, p) ? -distanceToNearestSurface(plant, p) : distanceToNearestSurface(plant, p);
      best = std::min(best, d);
    }
  }
  return best;
}

double wallCoverage(const Trajectory& trajectory, const Plant& plant, double reach_m) {
  const std::vector<Vec2> samples = wallSamples(plant, kCoverageSampleStep_m);
  if (samples.empty()) return 0.0;
  size_t near = 0;
  for (const auto& s : samples) {
    bool ok = false;
    for (size_t i = 0; i + 1 < trajectory.points.size() && !ok; ++i) {
      ok = distanceToSegment(s, trajectory.points[i], trajectory.points[i + 1]) <= reach_m;
    }
    near += ok;
  }
  return static_cast<double>(near) / samples.size();
}

}  // namespace sonar_nn
