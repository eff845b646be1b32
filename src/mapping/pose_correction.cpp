#include "sonar_nn_mapping/mapping/pose_correction.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sonar_nn_mapping/mapping/resample.h"
#include "sonar_nn_mapping/mapping/sonar_grid_map.h"

namespace sonar_nn {

PoseCorrector::PoseCorrector(std::shared_ptr<const InverseSensorModel> model, PoseCorrectionOptions options)
    : match_kernel_(kernels::bestKernels().match),
      model_(std::move(model)),
      options_(options),
      local_(model_ ? model_->geometry() : LocalMapGeometry{}) {
  if (!model_) throw std::invalid_argument("PoseCorrector: no sensor model");
  if (options_.search_steps < 1) throw std::invalid_argument("PoseCorrector: search_steps must be >= 1");
  if (!(options_.max_search_xy_m > 0.0) || !(options_.max_search_phi_rad > 0.0)) {
    throw std::invalid_argument("PoseCorrector: the search limits must be > 0");
  }
}

std::unique_ptr<PoseCorrector> PoseCorrector::clone() const {
  std::shared_ptr<const InverseSensorModel> model = model_->forAnotherThread();
  auto copy = std::make_unique<PoseCorrector>(model ? model : model_, options_);
  copy->last_ = last_;
  copy->rings_ = rings_;
  copy->window_rings_ = window_rings_;
  copy->lagged_ = lagged_;
  copy->pending_ = pending_;
  return copy;
}

Pose2 PoseCorrector::mapToOdom() const {
  if (rings_ == 0) return Pose2{};
  return compose(last_.corrected, inverse(last_.odometry));
}

void PoseCorrector::gatherPoints(std::vector<Point>& points) {
  points.clear();
  forEachInformativeCell(local_, options_.min_abs_log_odds, options_.max_abs_log_odds,
                         [&](const Vec2& at, double l) { points.push_back(Point{at, static_cast<float>(l)}); });
}

PoseCorrector::MapView PoseCorrector::viewOf(const SonarGridMap& grid) {
  MapView v;
  v.nx = static_cast<int>(grid.getSizeX());
  v.ny = static_cast<int>(grid.getSizeY());
  v.x_min = grid.getXMin();
  v.y_min = grid.getYMin();
  v.res = grid.getResolution();
  const std::vector<float>& layer = grid.exactLayerValues();
  if (layer.size() == static_cast<size_t>(v.nx) * v.ny) {
    v.log_odds = layer.data();
  } else {
    v.grid = &grid;
  }
  return v;
}

void PoseCorrector::takeSnapshot(const SonarGridMap& grid, Snapshot& into) {
  const MapView v = viewOf(grid);
  const size_t cells = static_cast<size_t>(v.nx) * v.ny;
  if (v.log_odds) {
    into.log_odds.assign(v.log_odds, v.log_odds + cells);
  } else {  // MRPT's cells only: their probability as log-odds
    into.log_odds.resize(cells);
    for (int iy = 0; iy < v.ny; ++iy) {
      for (int ix = 0; ix < v.nx; ++ix) into.log_odds[static_cast<size_t>(iy) * v.nx + ix] = static_cast<float>(logOdds(grid.getCell(ix, iy)));
    }
  }
  into.where = v;
  into.where.log_odds = nullptr;  // the copy's own buffer stands in (view())
  into.where.grid = nullptr;
}

void PoseCorrector::loadWindow(const MapView& map, const Pose2& centre, double reach_m) {
  inv_res_ = 1.0 / map.res;
  const int nx = map.nx, ny = map.ny;
  const int ix0 = static_cast<int>(std::floor((centre.x - reach_m - map.x_min) * inv_res_));
  const int iy0 = static_cast<int>(std::floor((centre.y - reach_m - map.y_min) * inv_res_));
  wx_ = static_cast<int>(std::ceil(2.0 * reach_m * inv_res_)) + 2;
  wy_ = wx_;
  wx0_ = map.x_min + (ix0 + 0.5) * map.res;  // the window may reach past the grid: zeros there
  wy0_ = map.y_min + (iy0 + 0.5) * map.res;
  window_.assign(static_cast<size_t>(wx_) * wy_, 0.0f);
  const int u0 = std::max(0, -ix0), u1 = std::min(wx_, nx - ix0);  // the window's columns inside the grid
  for (int v = 0; v < wy_; ++v) {
    const int iy = iy0 + v;
    if (iy < 0 || iy >= ny || u0 >= u1) continue;
    float* row = &window_[static_cast<size_t>(v) * wx_];
    if (map.log_odds) {
      // 2 P - 1 = tanh(l / 2): +1 occupied, -1 free, 0 unknown (vectorised over the row).
      const float* l = map.log_odds + static_cast<size_t>(iy) * nx + ix0;
      Eigen::Map<Eigen::ArrayXf>(row + u0, u1 - u0) = (0.5f * Eigen::Map<const Eigen::ArrayXf>(l + u0, u1 - u0)).tanh();
    } else {
      for (int u = u0; u < u1; ++u) row[u] = 2.0f * map.grid->getCell(ix0 + u, iy) - 1.0f;
    }
  }
}

const PoseCorrection& PoseCorrector::correct(const SonarRing& ring, const SonarGridMap& grid) {
  const PoseCorrectionOptions& o = options_;
  Pose2 predicted = ring.pose;  // the map frame starts where odometry does
  double sigma_t = o.min_sigma_xy_m, sigma_r = o.min_sigma_phi_rad;
  if (rings_ > 0) {
    const Pose2 motion = between(last_.odometry, ring.pose);
    predicted = compose(last_.corrected, motion);
    const double d2 = motion.x * motion.x + motion.y * motion.y, r2 = motion.phi * motion.phi;
    sigma_t += std::sqrt(o.odometry_noise[2] * d2 + o.odometry_noise[3] * r2);
    sigma_r += std::sqrt(o.odometry_noise[0] * r2 + o.odometry_noise[1] * d2);
    sigma_t = std::min(sigma_t, o.max_search_xy_m / o.search_steps);
    sigma_r = std::min(sigma_r, o.max_search_phi_rad / o.search_steps);
  }
  addToWindow(ring);
  if (o.lag_rings <= 0) {
    last_ = match(ring, predicted, sigma_t, sigma_r, grid);
  } else {
    if (rings_ % static_cast<size_t>(o.lag_rings) == 0) {  // the older copy is now lag_rings old
      std::swap(lagged_, pending_);
      takeSnapshot(grid, pending_);
    }
    last_ = matchView(ring, predicted, sigma_t, sigma_r, lagged_.view());
  }
  ++rings_;
  return last_;
}

void PoseCorrector::addToWindow(const SonarRing& ring) {
  model_->fillLocalMap(ring, local_);  // robot frame: the ring's pose plays no part
  const size_t cap = static_cast<size_t>(std::max(1, options_.window_rings));
  WindowRing entry;
  if (window_rings_.size() >= cap) {  // reuse the oldest entry's buffer
    entry = std::move(window_rings_.front());
    window_rings_.erase(window_rings_.begin());
  }
  entry.odometry = ring.pose;
  gatherPoints(entry.points);
  window_rings_.push_back(std::move(entry));
}

// The window's rings in the frame of the ring at `odometry`, fused cell by cell: each local-map
// cell of the newest ring's size gets the sum of the log-odds that fall into it (Bayes' rule),
// placed at their mean position, so the match costs about what one ring's does.
void PoseCorrector::windowPoints(const Pose2& odometry) {
  points_.clear();
  if (window_rings_.size() == 1) {
    points_ = window_rings_.front().points;
    return;
  }
  const double cell = local_.geometry.cell_m;
  const double reach = local_.geometry.halfWidth() + 1.0;  // the window's rings lie within a metre or so
  const int n = 2 * static_cast<int>(std::ceil(reach / cell));
  fused_.assign(static_cast<size_t>(n) * n, Fused{});
  for (const WindowRing& w : window_rings_) {
    const Pose2 rel = between(odometry, w.odometry);
    const double c = std::cos(rel.phi), s = std::sin(rel.phi);
    for (const Point& pt : w.points) {
      const Vec2 p(rel.x + c * pt.p.x() - s * pt.p.y(), rel.y + s * pt.p.x() + c * pt.p.y());
      const int i = static_cast<int>(std::floor(p.x() / cell)) + n / 2, j = static_cast<int>(std::floor(p.y() / cell)) + n / 2;
      if (i < 0 || j < 0 || i >= n || j >= n) continue;
      Fused& f = fused_[static_cast<size_t>(j) * n + i];
      f.sum += pt.w;
      f.at += p;
      ++f.count;
    }
  }
  for (const Fused& f : fused_) {
    if (f.count == 0 || std::abs(f.sum) < options_.min_abs_log_odds) continue;
    points_.push_back(Point{f.at / f.count, static_cast<float>(std::clamp(static_cast<double>(f.sum), -options_.max_abs_log_odds,
                                                                          options_.max_abs_log_odds))});
  }
}

PoseCorrection PoseCorrector::match(const SonarRing& ring, const Pose2& predicted, double sigma_t, double sigma_r,
                                    const SonarGridMap& grid) {
  return matchView(ring, predicted, sigma_t, sigma_r, viewOf(grid));
}

PoseCorrection PoseCorrector::matchView(const SonarRing& ring, const Pose2& predicted, double sigma_t, double sigma_r,
                                        const MapView& map) {
  const PoseCorrectionOptions& o = options_;
  PoseCorrection out;
  out.odometry = ring.pose;
  out.predicted = predicted;
  out.corrected = predicted;
  out.covariance.diagonal() << sigma_t * sigma_t, sigma_t * sigma_t, sigma_r * sigma_r;
  windowPoints(ring.pose);
  out.cells = static_cast<int>(points_.size());
  if (out.cells < o.min_cells || map.empty()) return out;  // nothing to match, or no map yet

  // The search grid: K steps of one prior sigma each side, per axis; each candidate's log
  // posterior is the match's log-likelihood plus the odometry prior's.
  const int K = o.search_steps;
  double half = 0.0;
  for (const Point& pt : points_) half = std::max(half, pt.p.norm());
  loadWindow(map, predicted, half + K * sigma_t + 2.0 * map.res);
  const int n = 2 * K + 1;
  std::vector<double> log_post(static_cast<size_t>(n) * n * n);
  double best = -1e300;
  // Per heading the points are placed once, in window cells; the kernel then scores every
  // translation of the grid (b, e) as an offset of them.
  const size_t count = points_.size();
  xs_.resize(count);
  ys_.resize(count);
  ws_.resize(count);
  for (size_t i = 0; i < count; ++i) ws_[i] = points_[i].w;
  offset_x_.clear();
  offset_y_.clear();
  for (int b = -K; b <= K; ++b) {
    for (int e = -K; e <= K; ++e) {
      offset_x_.push_back(static_cast<float>(b * sigma_t * inv_res_));
      offset_y_.push_back(static_cast<float>(e * sigma_t * inv_res_));
    }
  }
  scores_.resize(offset_x_.size());
  for (int a = -K; a <= K; ++a) {
    const double phi = predicted.phi + a * sigma_r;
    const double c = std::cos(phi), s = std::sin(phi);
    for (size_t i = 0; i < count; ++i) {
      const Vec2& p = points_[i].p;
      xs_[i] = static_cast<float>((c * p.x() - s * p.y() + predicted.x - wx0_) * inv_res_);
      ys_[i] = static_cast<float>((s * p.x() + c * p.y() + predicted.y - wy0_) * inv_res_);
    }
    const kernels::MatchInput in{xs_.data(), ys_.data(), ws_.data(), static_cast<int>(count), window_.data(), wx_, wy_,
                                 offset_x_.data(), offset_y_.data(), static_cast<int>(offset_x_.size())};
    match_kernel_(in, scores_.data());
    for (int b = -K; b <= K; ++b) {
      for (int e = -K; e <= K; ++e) {
        const double lp = o.score_weight * scores_[static_cast<size_t>(b + K) * n + (e + K)] - 0.5 * (a * a + b * b + e * e);
        const size_t k = (static_cast<size_t>(a + K) * n + (b + K)) * n + (e + K);
        log_post[k] = lp;
        best = std::max(best, lp);
      }
    }
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  double total = 0.0;
  for (int a = -K; a <= K; ++a) {
    for (int b = -K; b <= K; ++b) {
      for (int e = -K; e <= K; ++e) {
        const size_t k = (static_cast<size_t>(a + K) * n + (b + K)) * n + (e + K);
        const double w = std::exp(log_post[k] - best);
        const Eigen::Vector3d d(b * sigma_t, e * sigma_t, a * sigma_r);
        mean += w * d;
        second += w * d * d.transpose();
        total += w;
      }
    }
  }
  mean /= total;
  out.covariance = second / total - mean * mean.transpose();
  out.corrected = Pose2{predicted.x + mean.x(), predicted.y + mean.y(), wrapPi(predicted.phi + mean.z())};
  out.matched = true;
  return out;
}

}  // namespace sonar_nn
