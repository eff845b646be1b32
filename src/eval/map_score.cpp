#include "sonar_nn_mapping/eval/map_score.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/eval/local_map_quality.h"

namespace sonar_nn {

std::vector<Vec2> loadTrajectoryPoints(const std::string& path) {
  std::vector<Vec2> points;
  for (const TimedPose& p : loadTimedTrajectory(path)) points.emplace_back(p.pose.x, p.pose.y);
  return points;
}

double sampleOccupancy(const Raster<double>& p_occ, const Vec2& p) {
  const int ix = p_occ.xToIndex(p.x()), iy = p_occ.yToIndex(p.y());
  return p_occ.contains(ix, iy) ? p_occ.at(ix, iy) : 0.5;
}

namespace {

// Distance (in cells) of every truth cell from the polyline of the trajectory.
cv::Mat distanceFromPath(const TruthGrid& truth, const std::vector<Vec2>& trajectory) {
  const double res = truth.resolution_m;
  cv::Mat path_mask(truth.height, truth.width, CV_8UC1, cv::Scalar(255));
  for (size_t i = 0; i < trajectory.size(); ++i) {
    const Vec2 a = trajectory[i], b = i + 1 < trajectory.size() ? trajectory[i + 1] : a;
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (res / 2))));
    for (int k = 0; k <= steps; ++k) {
      const Vec2 p = a + (b - a) * (static_cast<double>(k) / steps);
      const int ix = truth.xToIndex(p.x()), iy = truth.yToIndex(p.y());
      if (truth.contains(ix, iy)) path_mask.at<std::uint8_t>(iy, ix) = 0;
    }
  }
  cv::Mat distance;
  cv::distanceTransform(path_mask, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  return distance;
}

// The map sampled at every truth cell centre, which cells are scored and which are called occupied.
struct SampledMap {
  std::vector<double> p;
  std::vector<char> in_region, called_occ;
};

SampledMap sampleAtTruthCells(const Raster<double>& p_occ, const TruthGrid& truth, const cv::Mat& distance_cells,
                              const ScoreOptions& o) {
  SampledMap m;
  const size_t n = truth.cells.size();
  m.p.assign(n, 0.5);
  m.in_region.assign(n, 0);
  m.called_occ.assign(n, 0);
  for (int iy = 0; iy < truth.height; ++iy) {
    for (int ix = 0; ix < truth.width; ++ix) {
      const size_t k = static_cast<size_t>(iy) * truth.width + ix;
      m.in_region[k] = distance_cells.at<float>(iy, ix) * truth.resolution_m <= o.radius_m;
      m.p[k] = sampleOccupancy(p_occ, truth.cellCentre(ix, iy));
      m.called_occ[k] = m.p[k] >= o.occupied_threshold;
    }
  }
  return m;
}

}  // namespace

MapScore scoreMap(const Raster<double>& p_occ, const TruthGrid& truth, const std::vector<Vec2>& trajectory,
                  const ScoreOptions& o) {
  const int w = truth.width, h = truth.height;
  const double res = truth.resolution_m;
  const SampledMap m = sampleAtTruthCells(p_occ, truth, distanceFromPath(truth, trajectory), o);
  const double tol = o.wall_tolerance_m < 0 ? res : o.wall_tolerance_m;
  const int tol_cells = static_cast<int>(std::floor(tol / res + 1e-9));
  // Whether a cell within the wall tolerance of (ix, iy) satisfies the predicate.
  auto nearby = [&](int ix, int iy, auto&& predicate) {
    for (int dy = -tol_cells; dy <= tol_cells; ++dy)
      for (int dx = -tol_cells; dx <= tol_cells; ++dx) {
        const int x = ix + dx, y = iy + dy;
        if (truth.contains(x, y) && std::hypot(dx, dy) * res <= tol + 1e-9 && predicate(static_cast<size_t>(y) * w + x))
          return true;
      }
    return false;
  };

  size_t occ = 0, occ_hit = 0, free_cells = 0, free_hit = 0, called_free = 0, false_free = 0, called_occupied = 0,
         occ_precise = 0;
  double brier = 0;
  std::vector<double> pos, neg;
  MapScore s;
  for (int iy = 0; iy < h; ++iy) {
    for (int ix = 0; ix < w; ++ix) {
      const size_t k = static_cast<size_t>(iy) * w + ix;
      if (!m.in_region[k]) continue;
      ++s.cells_scored;
      const TruthCell t = truth.cells[k];
      const double p = m.p[k];
      const bool is_free = p <= o.free_threshold;
      if (is_free) {
        ++called_free;
        false_free += t != TruthCell::kFree;
      }
      if (m.called_occ[k]) {
        ++called_occupied;
        occ_precise += nearby(ix, iy, [&](size_t j) { return truth.cells[j] == TruthCell::kOcc; });
      }
      if (t == TruthCell::kOcc) {
        ++occ;
        occ_hit += nearby(ix, iy, [&](size_t j) { return m.called_occ[j] != 0; });
        pos.push_back(p);
        brier += (p - 1.0) * (p - 1.0);
      } else if (t == TruthCell::kFree) {
        ++free_cells;
        free_hit += is_free;
        neg.push_back(p);
        brier += p * p;
      }
    }
  }
  auto ratio = [](size_t a, size_t b) { return b ? static_cast<double>(a) / b : 0.0; };
  s.wall_recall = ratio(occ_hit, occ);
  s.wall_precision = ratio(occ_precise, called_occupied);
  s.free_recall = ratio(free_hit, free_cells);
  s.false_free_rate = ratio(false_free, called_free);
  s.balanced_accuracy = (s.wall_recall + s.free_recall) / 2.0;
  s.auc = rocAuc(pos, neg);
  s.brier = (occ + free_cells) ? brier / (occ + free_cells) : 0.0;
  return s;
}

MapAgreement compareMaps(const Raster<double>& a, const Raster<double>& b) {
  if (a.width != b.width || a.height != b.height || std::abs(a.resolution_m - b.resolution_m) > 1e-9 ||
      (a.origin - b.origin).norm() > 1e-6) {
    throw InputError("the maps differ in size, resolution or origin (map both with the same --resolution and --margin)");
  }
  constexpr double kGreyLevel = 1.0 / 255.0;
  MapAgreement m;
  double sum = 0.0;
  for (size_t k = 0; k < a.cells.size(); ++k) {
    if (std::abs(a.cells[k] - 0.5) <= kGreyLevel && std::abs(b.cells[k] - 0.5) <= kGreyLevel) continue;
    ++m.cells_known;
    const double d = std::abs(a.cells[k] - b.cells[k]);
    sum += d;
    m.max_abs_dp = std::max(m.max_abs_dp, d);
  }
  m.mean_abs_dp = m.cells_known ? sum / m.cells_known : 0.0;
  return m;
}

std::vector<TimedPose> loadTimedTrajectory(const std::string& path) {
  std::istringstream in(readTextFile(path));
  std::vector<TimedPose> poses;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const std::vector<double> v = parseNumberLine(line, path + ":" + std::to_string(n));
    if (v.empty()) continue;
    if (v.size() != 4) throw InputError(path + ":" + std::to_string(n) + ": expected 't x y phi'");
    if (!poses.empty() && v[0] < poses.back().t) throw InputError(path + ":" + std::to_string(n) + ": time goes backwards");
    poses.push_back(TimedPose{v[0], Pose2{v[1], v[2], v[3]}});
  }
  if (poses.empty()) throw InputError(path + ": no trajectory poses");
  return poses;
}

std::optional<Pose2> poseAtTime(const std::vector<TimedPose>& trajectory, double t, size_t& hint) {
  if (trajectory.empty() || !(t >= trajectory.front().t && t <= trajectory.back().t)) return std::nullopt;
  if (hint >= trajectory.size() || trajectory[hint].t > t) hint = 0;
  while (hint + 1 < trajectory.size() && trajectory[hint + 1].t < t) ++hint;
  const TimedPose& a = trajectory[hint];
  const TimedPose& b = trajectory[std::min(hint + 1, trajectory.size() - 1)];
  const double f = b.t > a.t ? (t - a.t) / (b.t - a.t) : 0.0;
  return Pose2{a.pose.x + f * (b.pose.x - a.pose.x), a.pose.y + f * (b.pose.y - a.pose.y), wrapPi(a.pose.phi + f * wrapPi(b.pose.phi - a.pose.phi))};
}

TrajectoryError trajectoryError(const std::vector<TimedPose>& estimated, const std::vector<TimedPose>& truth) {
  TrajectoryError e;
  double sum_d2 = 0.0, sum_h2 = 0.0;
  std::vector<Vec2> at, true_at;  // the estimated positions and the true ones at their times
  size_t k = 0;
  for (const TimedPose& est : estimated) {
    const std::optional<Pose2> at_t = poseAtTime(truth, est.t, k);
    if (!at_t) continue;
    const Vec2 p(at_t->x, at_t->y);
    const double d = (Vec2(est.pose.x, est.pose.y) - p).norm();
    const double h = wrapPi(est.pose.phi - at_t->phi) * 180.0 / M_PI;
    sum_d2 += d * d;
    sum_h2 += h * h;
    at.emplace_back(est.pose.x, est.pose.y);
    true_at.push_back(p);
    e.max_position_m = std::max(e.max_position_m, d);
    ++e.poses;
  }
  if (e.poses) {
    e.rms_position_m = std::sqrt(sum_d2 / e.poses);
    e.rms_heading_deg = std::sqrt(sum_h2 / e.poses);
    // The rigid fit in closed form: the turn from the centred positions' cross and dot sums.
    Vec2 mean_at = Vec2::Zero(), mean_true = Vec2::Zero();
    for (size_t q = 0; q < at.size(); ++q) {
      mean_at += at[q];
      mean_true += true_at[q];
    }
    mean_at /= static_cast<double>(at.size());
    mean_true /= static_cast<double>(at.size());
    double cross = 0.0, dot = 0.0;
    for (size_t q = 0; q < at.size(); ++q) {
      const Vec2 a = at[q] - mean_at, b = true_at[q] - mean_true;
      cross += a.x() * b.y() - a.y() * b.x();
      dot += a.dot(b);
    }
    const double turn = std::atan2(cross, dot), c = std::cos(turn), s = std::sin(turn);
    double sum_aligned = 0.0;
    for (size_t q = 0; q < at.size(); ++q) {
      const Vec2 a = at[q] - mean_at;
      sum_aligned += (Vec2(c * a.x() - s * a.y(), s * a.x() + c * a.y()) + mean_true - true_at[q]).squaredNorm();
    }
    e.rms_position_aligned_m = std::sqrt(sum_aligned / e.poses);
    e.alignment_turn_deg = turn * 180.0 / M_PI;
  }
  return e;
}

bool doorwayPassable(const Raster<double>& p_occ, const Doorway& doorway, double radius_m, double free_threshold) {
  const double res = p_occ.resolution_m, width = doorway.width();
  if (!(width > 0.0) || !(res > 0.0)) return false;
  const Vec2 along = (doorway.b - doorway.a) / width, across(-along.y(), along.x());
  const double depth = radius_m + 2.0 * res;
  // The map's cells whose centres lie within the footprint of a centre at the origin.
  const int reach = static_cast<int>(std::ceil(radius_m / res)) + 1;
  std::vector<std::pair<int, int>> footprint;
  for (int dy = -reach; dy <= reach; ++dy)
    for (int dx = -reach; dx <= reach; ++dx)
      if (std::hypot(dx * res, dy * res) <= radius_m) footprint.emplace_back(dx, dy);
  auto free_cell = [&](int ix, int iy) { return p_occ.contains(ix, iy) && p_occ.at(ix, iy) <= free_threshold; };
  // Candidate centres: the map's cell centres in the rectangle along x across, |across| <= depth.
  const Vec2 corners[4] = {doorway.a - across * depth, doorway.a + across * depth, doorway.b - across * depth, doorway.b + across * depth};
  int ix0 = p_occ.width, ix1 = -1, iy0 = p_occ.height, iy1 = -1;
  for (const Vec2& c : corners) {
    ix0 = std::min(ix0, p_occ.xToIndex(c.x()) - 1);
    ix1 = std::max(ix1, p_occ.xToIndex(c.x()) + 1);
    iy0 = std::min(iy0, p_occ.yToIndex(c.y()) - 1);
    iy1 = std::max(iy1, p_occ.yToIndex(c.y()) + 1);
  }
  const int w = ix1 - ix0 + 1, h = iy1 - iy0 + 1;
  if (w <= 0 || h <= 0) return false;
  // 0: not a usable centre; 1: usable; 2: reached.
  std::vector<unsigned char> state(static_cast<size_t>(w) * h, 0);
  std::vector<int> queue;
  std::vector<double> side(static_cast<size_t>(w) * h, 0.0);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Vec2 c = p_occ.cellCentre(ix0 + u, iy0 + v) - doorway.a;
      const double s_along = c.dot(along), t_across = c.dot(across);
      if (s_along < 0.0 || s_along > width || std::abs(t_across) > depth) continue;
      bool clear = true;
      for (const auto& [dx, dy] : footprint) {
        if (!free_cell(ix0 + u + dx, iy0 + v + dy)) {
          clear = false;
          break;
        }
      }
      if (!clear) continue;
      const int k = v * w + u;
      state[k] = 1;
      side[k] = t_across;
      if (t_across <= -depth + res) {
        state[k] = 2;
        queue.push_back(k);
      }
    }
  }
  // Breadth-first over usable centres (8-neighbours) from the near side to the far side.
  for (size_t q = 0; q < queue.size(); ++q) {
    const int k = queue[q], u = k % w, v = k / w;
    if (side[k] >= depth - res) return true;
    for (int dv = -1; dv <= 1; ++dv) {
      for (int du = -1; du <= 1; ++du) {
        const int uu = u + du, vv = v + dv;
        if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
        const int kk = vv * w + uu;
        if (state[kk] != 1) continue;
        state[kk] = 2;
        queue.push_back(kk);
      }
    }
  }
  return false;
}

std::vector<DoorwayScore> scoreDoorways(const Raster<double>& p_occ, const Plant& plant, double radius_m, double free_threshold) {
  std::vector<DoorwayScore> out;
  for (const Doorway& d : plant.doorways) {
    if (d.width() <= 2.0 * radius_m) continue;
    out.push_back(DoorwayScore{d.name, d.width(), doorwayPassable(p_occ, d, radius_m, free_threshold), d.a, d.b});
  }
  return out;
}

double passableShare(const std::vector<DoorwayScore>& doorways) {
  if (doorways.empty()) return std::numeric_limits<double>::quiet_NaN();
  size_t passable = 0;
  for (const auto& d : doorways) passable += d.passable;
  return static_cast<double>(passable) / doorways.size();
}

}  // namespace sonar_nn
