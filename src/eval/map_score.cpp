#include "sonar_nn_mapping/eval/map_score.h"

#include <cmath>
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

TrajectoryError trajectoryError(const std::vector<TimedPose>& estimated, const std::vector<TimedPose>& truth) {
  TrajectoryError e;
  double sum_d2 = 0.0, sum_h2 = 0.0;
  size_t k = 0;
  for (const TimedPose& est : estimated) {
    if (truth.empty() || est.t < truth.front().t || est.t > truth.back().t) continue;
    while (k + 1 < truth.size() && truth[k + 1].t < est.t) ++k;
    const TimedPose& a = truth[k];
    const TimedPose& b = truth[std::min(k + 1, truth.size() - 1)];
    const double f = b.t > a.t ? (est.t - a.t) / (b.t - a.t) : 0.0;
    const Vec2 p(a.pose.x + f * (b.pose.x - a.pose.x), a.pose.y + f * (b.pose.y - a.pose.y));
    const double phi = a.pose.phi + f * wrapPi(b.pose.phi - a.pose.phi);
    const double d = (Vec2(est.pose.x, est.pose.y) - p).norm();
    const double h = wrapPi(est.pose.phi - phi) * 180.0 / M_PI;
    sum_d2 += d * d;
    sum_h2 += h * h;
    e.max_position_m = std::max(e.max_position_m, d);
    ++e.poses;
  }
  if (e.poses) {
    e.rms_position_m = std::sqrt(sum_d2 / e.poses);
    e.rms_heading_deg = std::sqrt(sum_h2 / e.poses);
  }
  return e;
}

}  // namespace sonar_nn
