#include "sonar_nn_mapping/mapping/pose_graph.h"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "sonar_nn_mapping/mapping/kernels.h"
#include "sonar_nn_mapping/mapping/sonar_grid_map.h"

namespace sonar_nn {

namespace {

// Covariance of a ⊕ b given those of a and b (first order).
Eigen::Matrix3d composeCovariance(const Pose2& a, const Eigen::Matrix3d& cov_a, const Pose2& b, const Eigen::Matrix3d& cov_b) {
  const double c = std::cos(a.phi), s = std::sin(a.phi);
  Eigen::Matrix3d ja = Eigen::Matrix3d::Identity(), jb = Eigen::Matrix3d::Identity();
  ja(0, 2) = -s * b.x - c * b.y;
  ja(1, 2) = c * b.x - s * b.y;
  jb.topLeftCorner<2, 2>() << c, -s, s, c;
  return ja * cov_a * ja.transpose() + jb * cov_b * jb.transpose();
}

// The heading variance the motion model gives one ring-to-ring motion `m` under `noise`.
double motionHeadingVariance(const Pose2& m, const std::array<double, 4>& noise) {
  return noise[0] * m.phi * m.phi + noise[1] * (m.x * m.x + m.y * m.y);
}

// The motion model's covariance of one ring-to-ring motion `m`.
Eigen::Matrix3d motionCovariance(const Pose2& m, const PoseGraphOptions& o) {
  constexpr double kFloorXy = 0.001, kFloorPhi = 0.05 * M_PI / 180.0;  // per ring: a robot standing still
  const double d2 = m.x * m.x + m.y * m.y, r2 = m.phi * m.phi;
  const double st2 = o.odometry_noise[2] * d2 + o.odometry_noise[3] * r2 + kFloorXy * kFloorXy;
  const double sr2 = motionHeadingVariance(m, o.odometry_noise) + kFloorPhi * kFloorPhi;
  return Eigen::Vector3d(st2, st2, sr2).asDiagonal();
}

}  // namespace

void odometryBetween(const std::vector<SonarRing>& rings, int from, int to, const PoseGraphOptions& o, Pose2& rel,
                     Eigen::Matrix3d& cov) {
  rel = Pose2{};
  cov = Eigen::Matrix3d::Zero();
  for (int r = from; r < to; ++r) {
    const Pose2 m = between(rings[r].pose, rings[r + 1].pose);
    cov = composeCovariance(rel, cov, m, motionCovariance(m, o));
    rel = compose(rel, m);
  }
}

namespace {

// Fuses a sub-map's informative cells into square cells of side `cell`: the sum of their weights,
// at their mean position.
void coarsen(const Submap& s, double cell, std::vector<float>& cx, std::vector<float>& cy, std::vector<float>& cw) {
  struct Acc {
    double x = 0, y = 0, w = 0;
    int n = 0;
  };
  double x_min = 1e300, y_min = 1e300, x_max = -1e300, y_max = -1e300;
  for (size_t k = 0; k < s.px.size(); ++k) {
    x_min = std::min<double>(x_min, s.px[k]);
    y_min = std::min<double>(y_min, s.py[k]);
    x_max = std::max<double>(x_max, s.px[k]);
    y_max = std::max<double>(y_max, s.py[k]);
  }
  cx.clear();
  cy.clear();
  cw.clear();
  if (s.px.empty()) return;
  const int nx = static_cast<int>((x_max - x_min) / cell) + 1, ny = static_cast<int>((y_max - y_min) / cell) + 1;
  std::vector<Acc> acc(static_cast<size_t>(nx) * ny);
  for (size_t k = 0; k < s.px.size(); ++k) {
    const int i = static_cast<int>((s.px[k] - x_min) / cell), j = static_cast<int>((s.py[k] - y_min) / cell);
    Acc& a = acc[static_cast<size_t>(j) * nx + i];
    a.x += s.px[k];
    a.y += s.py[k];
    a.w += s.pw[k];
    ++a.n;
  }
  for (const Acc& a : acc) {
    if (a.n == 0 || a.w == 0.0) continue;
    cx.push_back(static_cast<float>(a.x / a.n));
    cy.push_back(static_cast<float>(a.y / a.n));
    cw.push_back(static_cast<float>(a.w));
  }
}

// The target's field where the point lands, bilinear; false outside.
bool fieldAt(const Submap& t, double x, double y, float& out) {
  const double fx = (x - t.x0) / t.res, fy = (y - t.y0) / t.res;
  const double fi = std::floor(fx), fj = std::floor(fy);
  if (!(fi >= 0 && fj >= 0 && fi <= t.nx - 2 && fj <= t.ny - 2)) return false;
  const int i = static_cast<int>(fi), j = static_cast<int>(fj);
  const double u = fx - fi, v = fy - fj;
  const float* r0 = &t.field[static_cast<size_t>(j) * t.nx + i];
  const float* r1 = r0 + t.nx;
  out = static_cast<float>((1 - v) * ((1 - u) * r0[0] + u * r0[1]) + v * ((1 - u) * r1[0] + u * r1[1]));
  return true;
}

// A candidate of searchGrid()'s grid: heading step a, translation steps b (x) and e (y).
struct GridCell {
  int a, b, e;
};
GridCell gridCell(size_t k, int ka, int kt) {
  const int nt = 2 * kt + 1;
  return GridCell{static_cast<int>(k / (nt * nt)) - ka, static_cast<int>((k / nt) % nt) - kt, static_cast<int>(k % nt) - kt};
}

// A correlative search: headings guess.phi + a * step_phi (|a| <= ka) and translations
// guess + (b, e) * step_xy (|b|, |e| <= kt); returns the log-likelihood of each candidate,
// index (a, b, e) row-major.
std::vector<double> searchGrid(const Submap& target, const std::vector<float>& px, const std::vector<float>& py,
                               const std::vector<float>& pw, const Pose2& guess, int ka, double step_phi, int kt,
                               double step_xy, double weight) {
  static const kernels::Match match = kernels::bestKernels().match;
  const int n = static_cast<int>(px.size()), nt = 2 * kt + 1;
  std::vector<float> xs(n), ys(n), dx, dy;
  for (int b = -kt; b <= kt; ++b) {
    for (int e = -kt; e <= kt; ++e) {
      dx.push_back(static_cast<float>(b * step_xy / target.res));
      dy.push_back(static_cast<float>(e * step_xy / target.res));
    }
  }
  std::vector<double> scores(dx.size()), out;
  out.reserve(static_cast<size_t>(2 * ka + 1) * nt * nt);
  for (int a = -ka; a <= ka; ++a) {
    const double phi = guess.phi + a * step_phi, c = std::cos(phi), s = std::sin(phi);
    for (int k = 0; k < n; ++k) {
      xs[k] = static_cast<float>((c * px[k] - s * py[k] + guess.x - target.x0) / target.res);
      ys[k] = static_cast<float>((s * px[k] + c * py[k] + guess.y - target.y0) / target.res);
    }
    const kernels::MatchInput in{xs.data(), ys.data(), pw.data(), n, target.field.data(), target.nx, target.ny,
                                 dx.data(), dy.data(), static_cast<int>(dx.size())};
    match(in, scores.data());
    for (double sc : scores) out.push_back(weight * sc);
  }
  return out;
}

}  // namespace

Eigen::Vector3d edgeResidual(const GraphEdge& e, const Pose2& from, const Pose2& to) {
  const Pose2 r = between(e.mean, between(from, to));
  return Eigen::Vector3d(r.x, r.y, r.phi);
}

// Gauss-Newton on the poses (the first held fixed): each edge's residual linearised about the
// current poses, the normal equations weighed by each edge's information, solved sparse.
// (MRPT's sparse pose adjustment weighs its steps' Jacobians by the information but accepts a
// step by the unweighted error, which lets a few weak constraints outvote stiff ones.)
void optimisePoseGraph(const std::vector<GraphEdge>& edges, std::vector<Pose2>& poses, int max_iterations) {
  const int n = static_cast<int>(poses.size());
  if (n < 2) return;
  std::vector<const GraphEdge*> used;
  used.reserve(edges.size());
  for (const GraphEdge& e : edges) {
    if (e.from >= 0 && e.to >= 0 && e.from < n && e.to < n && e.from != e.to) used.push_back(&e);
  }
  // An edge that constrains the heading alone (the walls' directions) adds to the headings'
  // entries alone: the frames' nodes then have no position coupled to anything, and the factor
  // fills in over the headings only.
  std::vector<char> heading_only(used.size());
  for (size_t k = 0; k < used.size(); ++k) {
    const Eigen::Matrix3d& w = used[k]->information;
    heading_only[k] = w.topRows<2>().isZero(0.0) && w.leftCols<2>().isZero(0.0);
  }
  // The normal equations' pattern, the same every iteration: a 3 x 3 block on the diagonal and
  // for each pair of poses an edge joins (their headings' entry for a heading-only edge). Built
  // and ordered once; each iteration then adds the edges' blocks into its values in place.
  Eigen::SparseMatrix<double> h(3 * n, 3 * n);
  {
    std::vector<Eigen::Triplet<double>> pattern;
    pattern.reserve(9 * (static_cast<size_t>(n) + 2 * used.size()));
    auto block = [&](int p, int q, bool heading) {
      for (int u = heading ? 2 : 0; u < 3; ++u)
        for (int v = heading ? 2 : 0; v < 3; ++v) pattern.emplace_back(3 * p + u, 3 * q + v, 0.0);
    };
    for (int k = 0; k < n; ++k) block(k, k, false);
    for (size_t k = 0; k < used.size(); ++k) {
      block(used[k]->from, used[k]->to, heading_only[k]);
      block(used[k]->to, used[k]->from, heading_only[k]);
    }
    h.setFromTriplets(pattern.begin(), pattern.end());
    h.makeCompressed();
  }
  // Where entry (row, col) is among the values; a block's rows follow each other in a column.
  auto entry = [&](int row, int col) {
    const int* first = h.innerIndexPtr() + h.outerIndexPtr()[col];
    const int* last = h.innerIndexPtr() + h.outerIndexPtr()[col + 1];
    return static_cast<int>(std::lower_bound(first, last, row) - h.innerIndexPtr());
  };
  // Per block (p, q): where column 3q + v's rows 3p .. 3p + 2 start (heading-only: [2], row 3p + 2).
  auto blockAt = [&](int p, int q, bool heading) {
    std::array<int, 3> at{-1, -1, -1};
    if (heading) {
      at[2] = entry(3 * p + 2, 3 * q + 2);
    } else {
      for (int v = 0; v < 3; ++v) at[v] = entry(3 * p, 3 * q + v);
    }
    return at;
  };
  std::vector<std::array<int, 3>> diagonal(n);
  for (int k = 0; k < n; ++k) diagonal[k] = blockAt(k, k, false);
  std::vector<std::array<std::array<int, 3>, 2>> where(used.size());  // per edge: blocks (i, j) and (j, i)
  for (size_t k = 0; k < used.size(); ++k) {
    const int i = used[k]->from, j = used[k]->to;
    where[k] = {blockAt(i, j, heading_only[k]), blockAt(j, i, heading_only[k])};
  }
  double* values = h.valuePtr();
  auto add = [&](const std::array<int, 3>& at, const Eigen::Matrix3d& m, bool heading) {
    if (heading) {  // the headings' entry alone (the rest of m is zero)
      values[at[2]] += m(2, 2);
      return;
    }
    for (int v = 0; v < 3; ++v)
      for (int u = 0; u < 3; ++u) values[at[v] + u] += m(u, v);
  };
  // The diagonal blocks are full: a heading-only edge's entry there is row 3p + 2 of column 3p + 2.
  auto addDiagonal = [&](int p, const Eigen::Matrix3d& m, bool heading) {
    if (heading) {
      values[diagonal[p][2] + 2] += m(2, 2);
    } else {
      add(diagonal[p], m, false);
    }
  };
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  solver.analyzePattern(h);
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    std::fill(values, values + h.nonZeros(), 0.0);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(3 * n);
    for (size_t k = 0; k < used.size(); ++k) {
      const GraphEdge& e = *used[k];
      const Pose2& xi = poses[e.from];
      const Pose2& xj = poses[e.to];
      const Eigen::Vector3d r = edgeResidual(e, xi, xj);
      // r = [Rz^T (Ri^T (tj - ti) - tz); phij - phii - phiz]
      const double ci = std::cos(xi.phi), si = std::sin(xi.phi), cz = std::cos(e.mean.phi), sz = std::sin(e.mean.phi);
      Eigen::Matrix2d rz_t, ri_t, dri_t;
      rz_t << cz, sz, -sz, cz;
      ri_t << ci, si, -si, ci;
      dri_t << -si, ci, -ci, -si;
      const Eigen::Vector2d dt(xj.x - xi.x, xj.y - xi.y);
      Eigen::Matrix3d a = Eigen::Matrix3d::Zero(), bj = Eigen::Matrix3d::Zero();
      a.topLeftCorner<2, 2>() = -rz_t * ri_t;
      a.block<2, 1>(0, 2) = rz_t * dri_t * dt;
      a(2, 2) = -1.0;
      bj.topLeftCorner<2, 2>() = rz_t * ri_t;
      bj(2, 2) = 1.0;
      const Eigen::Matrix3d& w = e.information;
      const Eigen::Matrix3d wa = w * a, wb = w * bj;
      b.segment<3>(3 * e.from) += wa.transpose() * r;
      b.segment<3>(3 * e.to) += wb.transpose() * r;
      addDiagonal(e.from, a.transpose() * wa, heading_only[k]);
      add(where[k][0], a.transpose() * wb, heading_only[k]);
      add(where[k][1], bj.transpose() * wa, heading_only[k]);
      addDiagonal(e.to, bj.transpose() * wb, heading_only[k]);
    }
    for (int k = 0; k < n; ++k) {
      // A pose no edge reaches stays, and so does the first.
      addDiagonal(k, Eigen::Matrix3d::Identity() * (k == 0 ? 1e12 + 1e-9 : 1e-9), false);
    }
    solver.factorize(h);
    if (solver.info() != Eigen::Success) return;
    const Eigen::VectorXd step = solver.solve(-b);
    if (solver.info() != Eigen::Success || !step.allFinite()) return;
    for (int k = 0; k < n; ++k) {
      poses[k] = Pose2{poses[k].x + step(3 * k), poses[k].y + step(3 * k + 1), wrapPi(poses[k].phi + step(3 * k + 2))};
    }
    // Converged: the step is far below what a sub-map's pose is known to (10 um, 0.0006 deg).
    if (step.lpNorm<Eigen::Infinity>() < 1e-5) break;
  }
}

std::optional<std::array<double, 4>> estimateOdometryNoise(const std::vector<SonarRing>& rings, const std::vector<Submap>& submaps,
                                                           const std::vector<HeadingObservation>& observations, const PoseGraphOptions& o) {
  // Per observation: its residual against odometry's relative heading, its own variance, and
  // odometry's heading variance for a noise of 1 (the model's covariance is linear in a common
  // noise level, apart from its floors). Heading only: what odometry loses most, and what a
  // match fixes best.
  struct Sample {
    double r, own, unit, floor;
  };
  std::vector<Sample> samples;
  PoseGraphOptions unit = o, none = o;
  unit.odometry_noise = {1.0, 1.0, 1.0, 1.0};
  none.odometry_noise = {0.0, 0.0, 0.0, 0.0};
  const int n = static_cast<int>(submaps.size());
  for (const HeadingObservation& h : observations) {
    if (h.from < 0 || h.to >= n || h.from >= h.to) continue;
    Pose2 rel;
    Eigen::Matrix3d floor, unit_cov;
    odometryBetween(rings, submaps[h.from].anchor_ring, submaps[h.to].anchor_ring, none, rel, floor);
    odometryBetween(rings, submaps[h.from].anchor_ring, submaps[h.to].anchor_ring, unit, rel, unit_cov);
    samples.push_back(Sample{wrapPi(h.phi - rel.phi), h.sigma_rad * h.sigma_rad, unit_cov(2, 2) - floor(2, 2), floor(2, 2)});
  }
  if (samples.size() < static_cast<size_t>(o.min_noise_samples)) return std::nullopt;
  // The noise level of most likelihood, on a logarithmic grid; each observation an outlier
  // (uniform over the window it was searched in) with probability noise_outlier_fraction.
  const double outlier = std::clamp(o.noise_outlier_fraction, 0.0, 0.5), window = 2.0 * std::max(o.direction_window_rad, 1e-3);
  double best_noise = o.odometry_noise[0], best = -1e300;
  for (double log_a = std::log(o.min_estimated_noise); log_a <= std::log(o.max_estimated_noise) + 1e-9; log_a += 0.1) {
    const double a = std::exp(log_a);
    double ll = 0.0;
    for (const Sample& s : samples) {
      const double c = s.own + s.floor + a * s.unit;
      // The mixture's logarithm from its parts' (no log of zero for a residual far beyond c, or
      // with no outliers allowed).
      const double inlier = std::log(1.0 - outlier) - 0.5 * (s.r * s.r / c + std::log(2.0 * M_PI * c));
      if (outlier > 0.0) {
        const double uniform = std::log(outlier / window), top = std::max(inlier, uniform);
        ll += top + std::log1p(std::exp(std::min(inlier, uniform) - top));
      } else {
        ll += inlier;
      }
    }
    if (ll > best) {
      best = ll;
      best_noise = a;
    }
  }
  return std::array<double, 4>{best_noise, best_noise, best_noise, best_noise};
}

namespace {
constexpr int kDirectionBins = 360;  // half a degree each, over [0, 180) degrees

// The directions of a sub-map's walls: a histogram, over the direction of the field's gradient
// modulo 180 degrees, of the gradient's magnitude on cells the map holds occupied (a wall's
// normal; the edge between free and unknown space, the sonar's cone and not a wall, is left
// out), smoothed circularly.
std::vector<float> wallDirections(const Submap& s, double smoothing_rad) {
  std::vector<double> h(kDirectionBins, 0.0);
  // The field smoothed twice by a 3 x 3 binomial kernel first: the learned map's walls are
  // blobs of its 12 cm cells, and their gradient's direction is noisy at the sub-map's 5 cm.
  std::vector<float> fld = s.field;
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<float> t = fld;
    for (int j = 1; j + 1 < s.ny; ++j)
      for (int i = 1; i + 1 < s.nx; ++i) {
        double v = 0;
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) v += (2 - std::abs(di)) * (2 - std::abs(dj)) * fld[static_cast<size_t>(j + dj) * s.nx + i + di];
        t[static_cast<size_t>(j) * s.nx + i] = static_cast<float>(v / 16.0);
      }
    fld = t;
  }
  auto f = [&](int i, int j) { return static_cast<double>(fld[static_cast<size_t>(j) * s.nx + i]); };
  auto occupied = [&](int i, int j) { return s.field[static_cast<size_t>(j) * s.nx + i] > 0.2f; };
  for (int j = 1; j + 1 < s.ny; ++j) {
    for (int i = 1; i + 1 < s.nx; ++i) {
      if (!occupied(i, j)) continue;
      const double gx = (f(i + 1, j - 1) + 2 * f(i + 1, j) + f(i + 1, j + 1)) - (f(i - 1, j - 1) + 2 * f(i - 1, j) + f(i - 1, j + 1));
      const double gy = (f(i - 1, j + 1) + 2 * f(i, j + 1) + f(i + 1, j + 1)) - (f(i - 1, j - 1) + 2 * f(i, j - 1) + f(i + 1, j - 1));
      const double m = std::hypot(gx, gy);
      if (m < 1e-3) continue;
      double a = std::atan2(gy, gx);
      if (a < 0) a += M_PI;
      const double u = a / M_PI * kDirectionBins;
      const int b0 = static_cast<int>(std::floor(u)) % kDirectionBins;
      const double t = u - std::floor(u);
      h[b0] += (1 - t) * m;
      h[(b0 + 1) % kDirectionBins] += t * m;
    }
  }
  const double bin = M_PI / kDirectionBins, sigma = std::max(smoothing_rad / bin, 0.5);
  const int reach = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> kernel(2 * reach + 1);
  for (int d = -reach; d <= reach; ++d) kernel[d + reach] = std::exp(-0.5 * d * d / (sigma * sigma));
  std::vector<float> out(kDirectionBins, 0.0f);
  for (int b = 0; b < kDirectionBins; ++b) {
    double v = 0.0;
    for (int d = -reach; d <= reach; ++d) v += kernel[d + reach] * h[((b + d) % kDirectionBins + kDirectionBins) % kDirectionBins];
    out[b] = static_cast<float>(v);
  }
  return out;
}

// Odometry's heading variance of each ring relative to ring `anchor` under `noise` (the motion
// model's heading part, as odometryBetween() accumulates it).
std::vector<double> headingVariances(const std::vector<SonarRing>& rings, int anchor, const std::array<double, 4>& noise) {
  std::vector<double> v(rings.size(), 0.0);
  auto step = [&](const Pose2& a, const Pose2& b) { return motionHeadingVariance(between(a, b), noise); };
  for (int r = anchor + 1; r < static_cast<int>(rings.size()); ++r) v[r] = v[r - 1] + step(rings[r - 1].pose, rings[r].pose);
  for (int r = anchor - 1; r >= 0; --r) v[r] = v[r + 1] + step(rings[r].pose, rings[r + 1].pose);
  return v;
}

// One sonar's run of consecutive readings and its plane: r_k = rho - n . s_k, n = (cos a, sin a)
// the wall's normal, a within the beam of every reading's axis. For a given a the best rho is
// the mean of r_k + n . s_k, so the fit's residual is a quadratic form of (cos a, sin a) in the
// run's centred sums, searched over a.
class PlaneRun {
 public:
  struct Fit {
    double normal = 0.0;      // a, radians
    double residual = 1e300;  // sum of squared residuals
    double along = 0.0;       // sum of the squared positions along the wall, about their mean
    bool interior = false;    // the best a lies inside the window (else on its edge: no plane in the beam)
  };
  explicit PlaneRun(double half_beam) : half_(half_beam) {}
  int size() const { return n_; }
  double meanRange() const { return n_ ? sr_ / n_ : 0.0; }
  double meanX() const { return n_ ? sx_ / n_ : 0.0; }
  double meanY() const { return n_ ? sy_ / n_ : 0.0; }
  // The sonar's turn since the run began.
  double turn() const { return n_ ? axis_max_ - axis_min_ : 0.0; }
  void add(double x, double y, double r, double axis) {
    if (n_ == 0) ref_ = axis;
    const double b = wrapPi(axis - ref_);
    axis_min_ = std::min(axis_min_, b);
    axis_max_ = std::max(axis_max_, b);
    ++n_;
    sx_ += x; sy_ += y; sr_ += r;
    sxx_ += x * x; syy_ += y * y; sxy_ += x * y; sxr_ += x * r; syr_ += y * r; srr_ += r * r;
  }
  Fit fit() const {
    Fit f;
    const double lo = axis_max_ - half_, hi = axis_min_ + half_;  // the normal within every reading's beam
    if (n_ < 2 || lo > hi) return f;
    const double cxx = sxx_ - sx_ * sx_ / n_, cyy = syy_ - sy_ * sy_ / n_, cxy = sxy_ - sx_ * sy_ / n_;
    const double cxr = sxr_ - sx_ * sr_ / n_, cyr = syr_ - sy_ * sr_ / n_, crr = srr_ - sr_ * sr_ / n_;
    auto residual = [&](double a) {
      const double c = std::cos(a + ref_), s = std::sin(a + ref_);
      return crr + c * c * cxx + s * s * cyy + 2 * c * cxr + 2 * s * cyr + 2 * c * s * cxy;
    };
    const int steps = std::max(2, static_cast<int>(std::ceil((hi - lo) / kStepRad)));
    const double h = (hi - lo) / steps;
    std::vector<double> v(steps + 1);
    int best = 0;
    for (int q = 0; q <= steps; ++q) {
      v[q] = residual(lo + q * h);
      if (v[q] < v[best]) best = q;
    }
    double a = lo + best * h;
    f.interior = best > 0 && best < steps;
    if (f.interior) {
      const double den = v[best - 1] - 2 * v[best] + v[best + 1];
      if (den > 0) a += h * std::clamp(0.5 * (v[best - 1] - v[best + 1]) / den, -0.5, 0.5);
    }
    f.residual = std::max(0.0, residual(a));
    f.normal = wrapPi(a + ref_);
    const double c = std::cos(f.normal), s = std::sin(f.normal);
    f.along = s * s * cxx + c * c * cyy - 2 * c * s * cxy;
    return f;
  }

 private:
  static constexpr double kStepRad = 0.2 * M_PI / 180.0;
  double half_;
  int n_ = 0;
  double ref_ = 0.0, axis_min_ = 1e9, axis_max_ = -1e9;
  double sx_ = 0, sy_ = 0, sr_ = 0, sxx_ = 0, syy_ = 0, sxy_ = 0, sxr_ = 0, syr_ = 0, srr_ = 0;
};
}  // namespace

DirectionMatch matchWallDirections(const Submap& target, const Submap& source, double guess_phi, double window_rad,
                                   double edge_margin_rad) {
  DirectionMatch m;
  m.phi = guess_phi;
  if (target.directions.size() != kDirectionBins || source.directions.size() != kDirectionBins) return m;
  const double bin = M_PI / kDirectionBins;
  double nt = 0, ns = 0;
  for (int b = 0; b < kDirectionBins; ++b) {
    nt += double(target.directions[b]) * target.directions[b];
    ns += double(source.directions[b]) * source.directions[b];
  }
  if (!(nt > 0 && ns > 0)) return m;
  // A source direction a lies at a + phi in the target's frame.
  const int g = static_cast<int>(std::lround(guess_phi / bin)), w = std::max(2, static_cast<int>(std::lround(window_rad / bin)));
  std::vector<double> c(2 * w + 1);
  for (int d = -w; d <= w; ++d) {
    double v = 0.0;
    const int shift = g + d;
    for (int b = 0; b < kDirectionBins; ++b)
      v += double(source.directions[b]) * target.directions[((b + shift) % kDirectionBins + kDirectionBins) % kDirectionBins];
    c[d + w] = v / std::sqrt(nt * ns);
  }
  const int best = static_cast<int>(std::max_element(c.begin(), c.end()) - c.begin());
  m.similarity = c[best];
  const int margin = std::clamp(static_cast<int>(std::lround(edge_margin_rad / bin)), 0, w - 1);
  if (best <= margin || best >= 2 * w - margin) return m;  // on (or too near) the window's edge
  const double y0 = c[best - 1], y1 = c[best], y2 = c[best + 1], den = y0 - 2 * y1 + y2;
  const double off = den < 0 ? std::clamp(0.5 * (y0 - y2) / den, -0.5, 0.5) : 0.0;
  m.phi = wrapPi((g + best - w + off) * bin);
  m.accepted = true;
  return m;
}

namespace {
// Odometry's position variance (m^2, the mean of x's and y's) of each ring relative to ring
// `anchor` under `noise`, as odometryBetween() accumulates it.
std::vector<double> positionVariances(const std::vector<SonarRing>& rings, int anchor, const PoseGraphOptions& o) {
  const int n = static_cast<int>(rings.size());
  std::vector<double> v(rings.size(), 0.0);
  // After the anchor: odometryBetween(anchor, r), one motion more each ring.
  Pose2 rel;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int r = anchor + 1; r < n; ++r) {
    const Pose2 m = between(rings[r - 1].pose, rings[r].pose);
    cov = composeCovariance(rel, cov, m, motionCovariance(m, o));
    rel = compose(rel, m);
    v[r] = 0.5 * (cov(0, 0) + cov(1, 1));
  }
  // Before it: odometryBetween(r, anchor), one motion more in front each ring.
  rel = Pose2{};
  cov.setZero();
  for (int r = anchor - 1; r >= 0; --r) {
    const Pose2 m = between(rings[r].pose, rings[r + 1].pose);
    cov = composeCovariance(m, motionCovariance(m, o), rel, cov);
    rel = compose(m, rel);
    v[r] = 0.5 * (cov(0, 0) + cov(1, 1));
  }
  return v;
}

// echoWallDirections() with each ring's odometry heading variance relative to the anchor given;
// with `position_variance` (the rings' odometry position variance relative to the anchor), the
// runs' planes also go to `planes`.
std::vector<float> echoDirections(const std::vector<SonarRing>& rings, const std::vector<double>& odometry_variance,
                                  const RobotConfig& robot, const PoseGraphOptions& o,
                                  const std::vector<double>* position_variance = nullptr, std::vector<EchoPlane>* planes = nullptr) {
  // A run's direction is never taken as surer than this: no wall is a perfect plane.
  constexpr double kFloorRad = 0.3 * M_PI / 180.0;
  std::vector<double> h(kDirectionBins, 0.0);
  const double half = robot.beam.plane_visibility_rad, bin = M_PI / kDirectionBins;
  auto rangeSigma = [&](double r) { return robot.range.noise_sd_m + robot.range.noise_fraction * r; };
  auto emit = [&](const PlaneRun& run, double run_odometry_variance, double run_position_variance) {
    if (run.size() < o.echo_min_readings) return;
    const PlaneRun::Fit f = run.fit();
    if (!f.interior || !(f.along > 0.0)) return;
    const double sr = rangeSigma(run.meanRange()), fit_variance = sr * sr / f.along;
    if (fit_variance > o.echo_max_sigma_rad * o.echo_max_sigma_rad) return;
    const double sd = std::sqrt(fit_variance + kFloorRad * kFloorRad + run_odometry_variance / run.size());
    if (planes) {
      // The foot of the mean transducer position: the line's offset there is the mean range's
      // (r = rho - n . s), uncorrelated with the normal's error.
      const double c = std::cos(f.normal), si = std::sin(f.normal), r = run.meanRange();
      planes->push_back(EchoPlane{f.normal, run.meanX() + r * c, run.meanY() + r * si, std::sqrt(3.0 * f.along / run.size()),
                                  sr * sr / run.size() + run_position_variance / run.size(), sd * sd});
    }
    double a = std::fmod(f.normal, M_PI);
    if (a < 0) a += M_PI;
    const double u = a / bin, s = std::max(sd / bin, 0.5), w = 1.0 / (sd * sd);
    const int reach = static_cast<int>(std::ceil(3 * s)), c = static_cast<int>(std::lround(u));
    for (int d = -reach; d <= reach; ++d) {
      const double x = (c + d - u) / s;
      h[((c + d) % kDirectionBins + kDirectionBins) % kDirectionBins] += w * std::exp(-0.5 * x * x) / s;
    }
  };
  for (size_t j = 0; j < robot.sonars.size(); ++j) {
    PlaneRun run(half);
    double run_variance = 0.0, run_position = 0.0;  // the sums of its rings' odometry heading and position variances
    auto positionVariance = [&](size_t k) { return position_variance ? (*position_variance)[k] : 0.0; };
    for (size_t k = 0; k < rings.size(); ++k) {
      const double r = j < rings[k].range_m.size() ? rings[k].range_m[j] : 0.0;
      if (!(r > robot.range.min_m && r < robot.range.max_m - 1e-6)) {  // no echo (or none to trust): the run ends
        emit(run, run_variance, run_position);
        run = PlaneRun(half);
        run_variance = run_position = 0.0;
        continue;
      }
      const Pose2 sp = sonarWorldPose(rings[k].pose, robot.sonars[j]);
      PlaneRun grown = run;
      grown.add(sp.x, sp.y, r, sp.phi);
      bool fits = grown.turn() <= o.echo_max_turn_rad;
      if (fits && grown.size() >= 3) {
        const double bound = o.echo_max_residual_sigmas * rangeSigma(grown.meanRange());
        fits = grown.fit().residual <= bound * bound * (grown.size() - 2);
      }
      if (fits) {
        run = grown;
        run_variance += odometry_variance[k];
        run_position += positionVariance(k);
      } else {
        emit(run, run_variance, run_position);
        run = PlaneRun(half);
        run.add(sp.x, sp.y, r, sp.phi);
        run_variance = odometry_variance[k];
        run_position = positionVariance(k);
      }
    }
    emit(run, run_variance, run_position);
  }
  std::vector<float> out(kDirectionBins);
  for (int b = 0; b < kDirectionBins; ++b) out[b] = static_cast<float>(h[b]);
  return out;
}
}  // namespace

std::vector<float> echoWallDirections(const std::vector<SonarRing>& rings, int anchor, const RobotConfig& robot,
                                      const PoseGraphOptions& o) {
  if (rings.empty()) return std::vector<float>(kDirectionBins, 0.0f);
  const int from = std::clamp(anchor, 0, static_cast<int>(rings.size()) - 1);
  return echoDirections(rings, headingVariances(rings, from, o.odometry_noise), robot, o);
}

std::vector<EchoPlane> echoPlanes(const std::vector<SonarRing>& rings, int anchor, const RobotConfig& robot,
                                  const PoseGraphOptions& o) {
  std::vector<EchoPlane> planes;
  if (rings.empty()) return planes;
  const int from = std::clamp(anchor, 0, static_cast<int>(rings.size()) - 1);
  const std::vector<double> position = positionVariances(rings, from, o);
  echoDirections(rings, headingVariances(rings, from, o.odometry_noise), robot, o, &position, &planes);
  return planes;
}

std::vector<PlaneMatch> matchPlanes(const Submap& target, const Submap& source, const Pose2& pose, const PoseGraphOptions& o) {
  std::vector<PlaneMatch> out;
  const double c = std::cos(pose.phi), s = std::sin(pose.phi);
  for (size_t q = 0; q < source.planes.size(); ++q) {
    const EchoPlane& b = source.planes[q];
    const double bx = c * b.x - s * b.y + pose.x, by = s * b.x + c * b.y + pose.y, bn = b.normal + pose.phi;
    PlaneMatch best;
    double best_score = 1e300;
    for (size_t p = 0; p < target.planes.size(); ++p) {
      const EchoPlane& a = target.planes[p];
      if (std::abs(wrapPi(bn - a.normal)) > o.plane_max_angle_rad) continue;
      const double nx = std::cos(a.normal), ny = std::sin(a.normal);
      const double offset = nx * (bx - a.x) + ny * (by - a.y), along = -ny * (bx - a.x) + nx * (by - a.y);
      if (std::abs(offset) > o.plane_max_offset_m) continue;
      if (std::abs(along) > a.half_length + b.half_length + o.plane_max_gap_m) continue;
      // Each normal's error, over the distance between the feet, moves the other's foot off its line.
      const double variance = a.offset_variance + b.offset_variance + along * along * (a.normal_variance + b.normal_variance) +
                              o.plane_sigma_m * o.plane_sigma_m;
      const double score = offset * offset / variance;
      if (score < best_score) {
        best_score = score;
        best = PlaneMatch{static_cast<int>(p), static_cast<int>(q), offset, variance};
      }
    }
    if (best_score < 1e300) out.push_back(best);
  }
  // Several runs of the source on one wall of the target's (other sonars, or one sonar's run cut
  // in two) say the same: the surest stands for them.
  std::sort(out.begin(), out.end(), [](const PlaneMatch& l, const PlaneMatch& r) {
    return l.target != r.target ? l.target < r.target : l.variance < r.variance;
  });
  out.erase(std::unique(out.begin(), out.end(), [](const PlaneMatch& l, const PlaneMatch& r) { return l.target == r.target; }),
            out.end());
  return out;
}

Submap buildSubmap(const std::vector<SonarRing>& rings, int first, int end, const RingInserter& inserter,
                   const RobotConfig& robot, const PoseGraphOptions& o) {
  if (first < 0 || end > static_cast<int>(rings.size()) || first >= end) throw std::invalid_argument("buildSubmap: bad ring range");
  Submap s;
  s.anchor_ring = (first + end - 1) / 2;
  s.anchor_odometry = rings[s.anchor_ring].pose;
  const auto* local_inserter = dynamic_cast<const LocalMapInserter*>(&inserter);
  const double half = local_inserter ? local_inserter->model()->geometry().halfWidth() : robot.range.max_m;
  const double reach = half + 2.0 * o.resolution_m;
  double x_min = 1e300, y_min = 1e300, x_max = -1e300, y_max = -1e300;
  std::vector<SonarRing> local(rings.begin() + first, rings.begin() + end);
  for (SonarRing& r : local) {
    r.pose = between(s.anchor_odometry, r.pose);
    x_min = std::min(x_min, r.pose.x - reach);
    y_min = std::min(y_min, r.pose.y - reach);
    x_max = std::max(x_max, r.pose.x + reach);
    y_max = std::max(y_max, r.pose.y + reach);
  }
  SonarGridMap grid(static_cast<float>(x_min), static_cast<float>(x_max), static_cast<float>(y_min), static_cast<float>(y_max),
                    static_cast<float>(o.resolution_m));
  grid.configure(robot, inserter.clone());
  for (const SonarRing& r : local) grid.insertRing(r);
  grid.finishInsertions();
  s.nx = static_cast<int>(grid.getSizeX());
  s.ny = static_cast<int>(grid.getSizeY());
  s.res = grid.getResolution();
  s.x0 = grid.getXMin() + 0.5 * s.res;
  s.y0 = grid.getYMin() + 0.5 * s.res;
  const std::vector<float>& l = grid.exactLayerValues();
  s.field.resize(static_cast<size_t>(s.nx) * s.ny);
  for (int j = 0; j < s.ny; ++j) {
    for (int i = 0; i < s.nx; ++i) {
      const size_t k = static_cast<size_t>(j) * s.nx + i;
      const float v = k < l.size() ? l[k] : 0.0f;
      s.field[k] = std::tanh(0.5f * v);
      const double w = std::clamp<double>(v, -o.max_abs_log_odds, o.max_abs_log_odds) * (v < 0.0 ? o.free_weight : 1.0);
      if (std::abs(v) >= o.min_abs_log_odds && w != 0.0) {
        s.px.push_back(static_cast<float>(s.x0 + i * s.res));
        s.py.push_back(static_cast<float>(s.y0 + j * s.res));
        s.pw.push_back(static_cast<float>(w));
      }
    }
  }
  coarsen(s, 4.0 * s.res, s.cx, s.cy, s.cw);
  const std::vector<double> variance = headingVariances(local, s.anchor_ring - first, o.odometry_noise);
  for (double v : variance) s.heading_variance += v / static_cast<double>(variance.size());
  s.directions = wallDirections(s, 2.0 * M_PI / 180.0);
  if (o.echo_directions) {
    // The learned map's walls and the echoes' planes, each histogram normalised: the echoes'
    // peaks are the sharper, the learned map's cover walls no run fitted.
    std::vector<double> position;
    if (o.echo_planes) position = positionVariances(local, s.anchor_ring - first, o);
    const std::vector<float> echoes =
        echoDirections(local, variance, robot, o, o.echo_planes ? &position : nullptr, o.echo_planes ? &s.planes : nullptr);
    double n_map = 0.0, n_echo = 0.0;
    for (size_t b = 0; b < echoes.size(); ++b) {
      n_map += double(s.directions[b]) * s.directions[b];
      n_echo += double(echoes[b]) * echoes[b];
    }
    n_map = n_map > 0.0 ? 1.0 / std::sqrt(n_map) : 0.0;
    n_echo = n_echo > 0.0 ? 1.0 / std::sqrt(n_echo) : 0.0;
    for (size_t b = 0; b < echoes.size(); ++b) s.directions[b] = static_cast<float>(s.directions[b] * n_map + echoes[b] * n_echo);
  }
  return s;
}

namespace {
// How the source's informative cells, placed at `pose` in the target's frame, fit the target:
// the sum of weight x (2 P - 1), of its absolute value, and the weight in all and on cells the
// target knows (|2 P - 1| > 0.2).
struct Fit {
  double score = 0.0, abs_score = 0.0, known = 0.0, all = 0.0;
};
Fit fitAt(const Submap& target, const Submap& source, const Pose2& pose) {
  const double c = std::cos(pose.phi), s = std::sin(pose.phi);
  Fit fit;
  for (size_t k = 0; k < source.px.size(); ++k) {
    const double w = source.pw[k];
    fit.all += std::abs(w);
    float f = 0.0f;
    if (!fieldAt(target, c * source.px[k] - s * source.py[k] + pose.x, s * source.px[k] + c * source.py[k] + pose.y, f)) continue;
    fit.score += w * f;
    fit.abs_score += std::abs(w * f);
    if (std::abs(f) > 0.2f) fit.known += std::abs(w);
  }
  return fit;
}

// Whether window_sigmas standard deviations of `cov` reach beyond the narrow search window.
bool exceedsWindow(const Eigen::Matrix3d& cov, const PoseGraphOptions& o) {
  const double k2 = o.window_sigmas * o.window_sigmas;
  return k2 * std::max(cov(0, 0), cov(1, 1)) > o.search_xy_m * o.search_xy_m || k2 * cov(2, 2) > o.search_phi_rad * o.search_phi_rad;
}
}  // namespace

SubmapMatch matchSubmaps(const Submap& target, const Submap& source, const Pose2& guess, const PoseGraphOptions& o,
                         const Eigen::Matrix3d* guess_covariance) {
  SubmapMatch m;
  m.pose = guess;
  if (source.px.empty() || target.field.empty()) return m;
  double window_xy = o.search_xy_m, window_phi = o.search_phi_rad;
  if (guess_covariance) {
    const Eigen::Matrix3d& c = *guess_covariance;
    const double sigma_xy = std::sqrt(std::max({c(0, 0), c(1, 1), 0.0})), sigma_phi = std::sqrt(std::max(c(2, 2), 0.0));
    window_xy = std::clamp(o.window_sigmas * sigma_xy, o.search_xy_m, std::max(o.search_xy_m, o.max_search_xy_m));
    window_phi = std::clamp(o.window_sigmas * sigma_phi, o.search_phi_rad, std::max(o.search_phi_rad, o.max_search_phi_rad));
  }
  // Coarse: the whole window with the source's coarse cells; its posterior gives the covariance.
  const int ka = std::max(1, static_cast<int>(std::lround(window_phi / o.coarse_step_phi_rad)));
  const int kt = std::max(1, static_cast<int>(std::lround(window_xy / o.coarse_step_xy_m)));
  const std::vector<double> coarse = searchGrid(target, source.cx, source.cy, source.cw, guess, ka, o.coarse_step_phi_rad, kt,
                                                o.coarse_step_xy_m, o.score_weight);
  const size_t best = static_cast<size_t>(std::max_element(coarse.begin(), coarse.end()) - coarse.begin());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  double total = 0.0;
  for (size_t k = 0; k < coarse.size(); ++k) {
    const double w = std::exp(coarse[k] - coarse[best]);
    const GridCell g = gridCell(k, ka, kt);
    const Eigen::Vector3d d(g.b * o.coarse_step_xy_m, g.e * o.coarse_step_xy_m, g.a * o.coarse_step_phi_rad);
    mean += w * d;
    second += w * d * d.transpose();
    total += w;
  }
  mean /= total;
  m.covariance = second / total - mean * mean.transpose();

  // Fine: four times finer around the coarse posterior's mean (its mode where the geometry fixes
  // the pose; the guess along a direction it leaves open, such as a corridor's axis), with every
  // informative cell.
  const Pose2 centre{guess.x + mean.x(), guess.y + mean.y(), wrapPi(guess.phi + mean.z())};
  const double fine_xy = o.coarse_step_xy_m / 4.0, fine_phi = o.coarse_step_phi_rad / 4.0;
  constexpr int kFine = 4;  // steps each side: one coarse step
  const std::vector<double> fine =
      searchGrid(target, source.px, source.py, source.pw, centre, kFine, fine_phi, kFine, fine_xy, 1.0);
  const GridCell f = gridCell(static_cast<size_t>(std::max_element(fine.begin(), fine.end()) - fine.begin()), kFine, kFine);
  m.pose = Pose2{centre.x + f.b * fine_xy, centre.y + f.e * fine_xy, wrapPi(centre.phi + f.a * fine_phi)};

  // Quality at the optimum.
  const Fit fit = fitAt(target, source, m.pose);
  m.overlap = fit.all > 0.0 ? fit.known / fit.all : 0.0;
  m.agreement = fit.abs_score > 0.0 ? fit.score / fit.abs_score : 0.0;
  // A posterior mean within a coarse step of the window's edge: the true pose may lie beyond it.
  const double edge_xy = kt * o.coarse_step_xy_m - o.coarse_step_xy_m, edge_phi = ka * o.coarse_step_phi_rad - o.coarse_step_phi_rad;
  const bool on_edge = std::abs(mean.x()) > edge_xy || std::abs(mean.y()) > edge_xy || std::abs(mean.z()) > edge_phi;
  m.accepted = !on_edge && m.overlap >= o.min_overlap && m.agreement >= o.min_agreement;
  // Floors: a match's measured error, however sure the search's posterior is.
  m.covariance(0, 0) += o.min_sigma_xy_m * o.min_sigma_xy_m;
  m.covariance(1, 1) += o.min_sigma_xy_m * o.min_sigma_xy_m;
  m.covariance(2, 2) += o.min_sigma_phi_rad * o.min_sigma_phi_rad;
  return m;
}

double halvesConsistency(const std::vector<SonarRing>& rings, const std::vector<Pose2>& poses, const RingInserter& inserter,
                         const RobotConfig& robot, const PoseGraphOptions& o) {
  if (poses.size() != rings.size()) throw std::invalid_argument("halvesConsistency: one pose per ring");
  const int n = static_cast<int>(rings.size());
  if (n < 2) return 0.0;
  std::vector<SonarRing> at = rings;
  for (int k = 0; k < n; ++k) at[k].pose = poses[k];
  PoseGraphOptions halves = o;
  halves.echo_planes = false;  // only their fields are compared
  const Submap a = buildSubmap(at, 0, n / 2, inserter, robot, halves), b = buildSubmap(at, n / 2, n, inserter, robot, halves);
  return fitAt(a, b, between(a.anchor_odometry, b.anchor_odometry)).score + fitAt(b, a, between(b.anchor_odometry, a.anchor_odometry)).score;
}

ConsistencyVerdict checkConsistency(const std::vector<SonarRing>& rings, const std::vector<Pose2>& corrected,
                                    const RingInserter& inserter, const RobotConfig& robot, const PoseGraphOptions& o) {
  std::vector<Pose2> odometry(rings.size());
  for (size_t r = 0; r < rings.size(); ++r) odometry[r] = rings[r].pose;
  ConsistencyVerdict v;
  v.checked = true;
  v.odometry = halvesConsistency(rings, odometry, inserter, robot, o);
  v.corrected = halvesConsistency(rings, corrected, inserter, robot, o);
  v.kept_odometry = !(v.corrected > v.odometry);
  return v;
}

int submapLength(const std::vector<SonarRing>& rings, const std::array<double, 4>& noise, const PoseGraphOptions& o) {
  if (o.min_submap_rings <= 0 || rings.size() < 2) return o.submap_rings;
  // Odometry's heading variance per ring under `noise`, on average over the run.
  double per_ring = 0.0;
  for (size_t r = 1; r < rings.size(); ++r) {
    per_ring += motionHeadingVariance(between(rings[r - 1].pose, rings[r].pose), noise);
  }
  per_ring /= static_cast<double>(rings.size() - 1);
  if (!(per_ring > 0.0)) return o.submap_rings;
  // Half a sub-map on each side of its anchor: odometry's heading error there within a match's.
  const double length = 2.0 * o.match_sigma_phi_rad * o.match_sigma_phi_rad / per_ring;
  return std::clamp(static_cast<int>(std::lround(std::min(length, 1e6))), std::min(o.min_submap_rings, o.submap_rings), o.submap_rings);
}

namespace {
// One graph from the rings' odometry (optimiseTrajectory() without the bias's rounds).
PoseGraphResult optimiseOnce(const std::vector<SonarRing>& rings, const RingInserter& inserter, const RobotConfig& robot,
                             const PoseGraphOptions& options) {
  const PoseGraphOptions& o = options;
  if (o.submap_rings < 2) throw std::invalid_argument("optimiseTrajectory: submap_rings must be >= 2");
  PoseGraphResult result;
  const int n_rings = static_cast<int>(rings.size());
  result.poses.reserve(rings.size());
  if (n_rings == 0) return result;

  std::vector<Submap> submaps;
  std::vector<Pose2> estimate;  // per sub-map, its anchor's pose in the map frame
  std::vector<GraphEdge> edges;  // odometry's and the matches'
  struct MatchEdge {
    size_t edge;                  // in `edges`
    Eigen::Matrix3d information;  // the match's own
    bool loop;
    bool dropped = false;
    bool direction = false;  // heading only, from the walls' directions
    bool plane = false;      // an offset along a wall's normal, from the echoes' planes
  };
  std::vector<MatchEdge> match_edges;
  auto addEdge = [&](int from, int to, const Pose2& mean, const Eigen::Matrix3d& cov) {
    edges.push_back(GraphEdge{from, to, mean, cov.inverse()});
    return edges.size() - 1;
  };
  auto residualChi2 = [&](const MatchEdge& m) {
    const GraphEdge& e = edges[m.edge];
    const Eigen::Vector3d v = edgeResidual(e, estimate[e.from], estimate[e.to]);
    return v.dot(m.information * v);
  };
  // Gauss-Newton with a Cauchy kernel on the matches, by iterated reweighting: a match the
  // others contradict (a biased or false one) is weighed down instead of bending the path.
  auto optimise = [&](int rounds) {
    for (int round = 0; round < rounds; ++round) {
      optimisePoseGraph(edges, estimate);
      for (MatchEdge& m : match_edges) {
        if (m.dropped) continue;
        edges[m.edge].information = m.information / (1.0 + residualChi2(m) / (o.robust_scale * o.robust_scale));
      }
    }
  };

  // Sub-maps of `length` rings, and each matched against the one before it, from odometry's
  // relative pose.
  std::vector<SubmapMatch> previous;
  auto makeSubmaps = [&](int length, const PoseGraphOptions& with) {
    submaps.clear();
    for (int first = 0; first < n_rings; first += length) {
      int end = std::min(n_rings, first + length);
      if (n_rings - end < length / 2) end = n_rings;  // no short last sub-map
      submaps.push_back(buildSubmap(rings, first, end, inserter, robot, with));
      if (end == n_rings) break;
    }
    previous.assign(submaps.size(), SubmapMatch{});
    for (size_t k = 1; k < submaps.size(); ++k) {
      const Pose2 rel = between(submaps[k - 1].anchor_odometry, submaps[k].anchor_odometry);
      previous[k] = matchSubmaps(submaps[k - 1], submaps[k], rel, o);
    }
  };
  // The walls' directions of each sub-map against those 1, 2, 4, 8, ... before it, searched
  // around guess(i, k) (sub-map k's heading in i's frame): use(i, k, match, usable).
  auto matchDirectionPairs = [&](const auto& guess, const auto& use) {
    for (int k = 1; k < static_cast<int>(submaps.size()); ++k) {
      for (int gap = 1; k - gap >= 0; gap *= 2) {
        const int i = k - gap;
        const DirectionMatch d =
            matchWallDirections(submaps[i], submaps[k], guess(i, k), o.direction_window_rad, o.direction_edge_margin_rad);
        use(i, k, d, d.accepted && d.similarity >= o.min_direction_similarity);
      }
    }
  };
  // Appends to `out` up to max_loop_candidates sub-maps before k, among those `eligible` admits,
  // whose anchors lie within loop_radius_m of k's at the estimate, nearest first.
  auto appendNearestBefore = [&](int k, const auto& eligible, std::vector<int>& out) {
    std::vector<std::pair<double, int>> near;
    for (int i = 0; i < k; ++i) {
      const double d = std::hypot(estimate[i].x - estimate[k].x, estimate[i].y - estimate[k].y);
      if (d < o.loop_radius_m && eligible(i)) near.emplace_back(d, i);
    }
    std::sort(near.begin(), near.end());
    for (size_t q = 0; q < near.size() && static_cast<int>(q) < o.max_loop_candidates; ++q) out.push_back(near[q].second);
  };
  makeSubmaps(o.submap_rings, o);
  result.submap_rings = o.submap_rings;
  bool noise_from_echo_directions = false;  // estimated from walls' directions that include the echoes' planes
  result.odometry_noise = o.odometry_noise;
  if (o.estimate_odometry_noise) {
    // The headings the noise is estimated from: the walls' directions between sub-maps 1, 2, 4,
    // ... apart, searched around odometry's relative heading (no bias, and the longer spans show
    // drift best); with too few of them, the matches of each sub-map against the one before
    // (biased a little on smooth walls, which reads as drift).
    std::vector<HeadingObservation> from_matches, from_directions;
    const double pair_sigma = std::sqrt(2.0 * o.direction_bias_sigma_rad * o.direction_bias_sigma_rad +
                                        o.direction_sigma_rad * o.direction_sigma_rad);
    for (int k = 1; k < static_cast<int>(submaps.size()); ++k) {
      if (previous[k].accepted) from_matches.push_back(HeadingObservation{k - 1, k, previous[k].pose.phi, o.match_sigma_phi_rad});
    }
    if (o.direction_sigma_rad > 0.0) {
      matchDirectionPairs(
          [&](int i, int k) { return wrapPi(submaps[k].anchor_odometry.phi - submaps[i].anchor_odometry.phi); },
          [&](int i, int k, const DirectionMatch& d, bool usable) {
            if (usable) from_directions.push_back(HeadingObservation{i, k, d.phi, pair_sigma});
          });
    }
    const bool enough = from_directions.size() >= static_cast<size_t>(o.min_noise_samples);
    if (const auto estimated = estimateOdometryNoise(rings, submaps, enough ? from_directions : from_matches, o)) {
      result.odometry_noise = *estimated;
      result.noise_estimated = true;
      noise_from_echo_directions = enough && o.echo_directions;
    }
  }
  // Where odometry drifts, shorter sub-maps (its error within one is what a match cannot undo).
  int length = o.submap_rings;
  if (o.min_submap_rings > 0 && (result.noise_estimated || !o.estimate_odometry_noise))
    length = submapLength(rings, result.odometry_noise, o);
  PoseGraphOptions with_noise = o;
  with_noise.odometry_noise = result.odometry_noise;
  // The sub-maps again where they get shorter or the noise was estimated: how far odometry may
  // have turned a sub-map's rings (Submap::heading_variance, and the weight of each echo run's
  // direction) follows the noise.
  if (length < o.submap_rings || result.noise_estimated) {
    makeSubmaps(length, with_noise);
    result.submap_rings = length;
  }
  const int n_submaps = static_cast<int>(submaps.size());

  estimate.push_back(submaps[0].anchor_odometry);
  for (int k = 1; k < n_submaps; ++k) {
    const Submap& cur = submaps[k];
    Pose2 rel;
    Eigen::Matrix3d cov;
    odometryBetween(rings, submaps[k - 1].anchor_ring, cur.anchor_ring, with_noise, rel, cov);
    estimate.push_back(compose(estimate[k - 1], rel));
    addEdge(k - 1, k, rel, cov);
    bool loop_added = false;
    // The sub-maps just before (their matches carry the heading odometry loses) and older ones nearby.
    std::vector<int> candidates;
    for (int i = k - 1; i >= std::max(0, k - o.sequential_matches); --i) candidates.push_back(i);
    appendNearestBefore(k, [&](int i) { return i + std::max(2, o.sequential_matches) < k; }, candidates);
    for (int i : candidates) {
      // Between sub-maps adjacent in time, odometry's covariance over the few rings between them
      // bounds how far off the guess may be, and the window widens to it. Over a loop it would
      // not: the matches in between have corrected the guess, and a window as wide as odometry's
      // drift over the whole loop lets a self-similar place match falsely.
      Pose2 span;
      Eigen::Matrix3d span_cov = cov;
      const bool adjacent = k - i <= std::max(2, o.sequential_matches);
      if (adjacent && i != k - 1) odometryBetween(rings, submaps[i].anchor_ring, cur.anchor_ring, with_noise, span, span_cov);
      const bool wide = adjacent && exceedsWindow(span_cov, o);
      result.widened_matches += wide ? 1 : 0;
      // The one before was matched from odometry's relative pose (the guess here too) in the
      // narrow window.
      const SubmapMatch m = i == k - 1 && !wide
                                ? previous[k]
                                : matchSubmaps(submaps[i], cur, between(estimate[i], estimate[k]), o, wide ? &span_cov : nullptr);
      if (!m.accepted) {
        ++result.rejected_matches;
        continue;
      }
      const bool loop = k - i > std::max(2, o.sequential_matches);
      match_edges.push_back(MatchEdge{addEdge(i, k, m.pose, m.covariance), m.covariance.inverse(), loop});
      if (i == k - 1) estimate[k] = compose(estimate[i], m.pose);
      loop_added |= loop;
    }
    if (loop_added || k % 10 == 0) optimise(1);
  }
  result.submaps = static_cast<int>(submaps.size());
  result.first_anchor_ring = submaps[0].anchor_ring;
  // Heading from the walls' directions: each sub-map against those 1, 2, 4, 8, ... before it,
  // from the graph's estimate so far (odometry's heading drifts without bound over a long run;
  // the walls of one building keep their directions, seen together or not). A sub-map's
  // histogram is a little off by itself (its walls seen from its few viewpoints, its rings
  // turned by odometry's error), the same in every pair it is in: so each sub-map has a node of
  // its own for the frame its walls give, tied to its pose's heading by that error
  // (direction_bias_sigma_rad and the sub-map's heading_variance), and the pairs
  // constrain those nodes. One sub-map's error then cannot turn all the others; the first
  // sub-map's least of all, which would turn the whole map.
  if (o.direction_sigma_rad > 0.0 && submaps.size() > 1) {
    if (!match_edges.empty()) optimise(1);
    Eigen::Matrix3d pair = Eigen::Matrix3d::Zero();
    pair(2, 2) = 1.0 / (o.direction_sigma_rad * o.direction_sigma_rad);
    std::vector<int> frame(n_submaps, -1);  // per sub-map, its frame's node (-1: none yet)
    auto frameOf = [&](int k) {
      if (frame[k] < 0) {
        frame[k] = static_cast<int>(estimate.size());
        estimate.push_back(Pose2{0.0, 0.0, estimate[k].phi});
        // The sub-map's own error, and how far odometry may have turned its rings.
        Eigen::Matrix3d bias = Eigen::Matrix3d::Zero();
        bias(2, 2) = 1.0 / (o.direction_bias_sigma_rad * o.direction_bias_sigma_rad + submaps[k].heading_variance);
        edges.push_back(GraphEdge{k, frame[k], Pose2{0.0, 0.0, 0.0}, bias});
      }
      return frame[k];
    };
    matchDirectionPairs([&](int i, int k) { return wrapPi(estimate[k].phi - estimate[i].phi); },
                        [&](int i, int k, const DirectionMatch& d, bool usable) {
                          if (!usable) {
                            ++result.rejected_directions;
                            return;
                          }
                          edges.push_back(GraphEdge{frameOf(i), frameOf(k), Pose2{0.0, 0.0, d.phi}, pair});
                          match_edges.push_back(MatchEdge{edges.size() - 1, pair, false, false, true});
                        });
  }
  // Offsets along the walls' normals from the echoes' planes two sub-maps share: the pairs the
  // walls' directions use and those near each other, paired at the graph's estimate; each
  // offset linearised there (a rank-one information on the edge). Paired once the matches and
  // directions have placed the sub-maps, and again (and linearised anew) once the planes have.
  if (o.echo_directions && o.echo_planes && submaps.size() > 1) {
    const size_t edges_before = edges.size(), matches_before = match_edges.size();
    auto addPlaneEdges = [&]() {
      edges.resize(edges_before);
      match_edges.resize(matches_before);
      for (int k = 1; k < n_submaps; ++k) {
        std::vector<int> pairs;
        for (int gap = 1; k - gap >= 0; gap *= 2) pairs.push_back(k - gap);
        const std::vector<int> by_gap = pairs;
        appendNearestBefore(k, [&](int i) { return std::find(by_gap.begin(), by_gap.end(), i) == by_gap.end(); }, pairs);
        for (int i : pairs) {
          const Pose2 rel = between(estimate[i], estimate[k]);
          const double cz = std::cos(rel.phi), sz = std::sin(rel.phi);
          for (const PlaneMatch& pm : matchPlanes(submaps[i], submaps[k], rel, o)) {
            const EchoPlane& a = submaps[i].planes[pm.target];
            const EchoPlane& b = submaps[k].planes[pm.source];
            const double nx = std::cos(a.normal), ny = std::sin(a.normal);
            // The offset as a function of the edge's residual r (edgeResidual()), to first order:
            // g . r, with g = (R^T n, n . perp(R q)) for R the relative heading and q b's foot.
            const double qx = cz * b.x - sz * b.y, qy = sz * b.x + cz * b.y;
            const Eigen::Vector3d g(cz * nx + sz * ny, -sz * nx + cz * ny, -nx * qy + ny * qx);
            const Eigen::Matrix3d information = g * g.transpose() / pm.variance;
            edges.push_back(GraphEdge{i, k, Pose2{rel.x - pm.offset * nx, rel.y - pm.offset * ny, rel.phi}, information});
            MatchEdge plane{edges.size() - 1, information, false};
            plane.plane = true;
            match_edges.push_back(plane);
          }
        }
      }
    };
    optimise(1);
    addPlaneEdges();
    optimise(o.robust_rounds);
    addPlaneEdges();
  }
  if (submaps.size() > 1) {
    optimise(o.robust_rounds);
    // Outliers: matches the optimum still disagrees with far beyond their covariance.
    int dropped = 0;
    for (MatchEdge& m : match_edges) {
      if (residualChi2(m) <= o.max_residual_chi2) continue;
      edges[m.edge].information.setZero();
      m.dropped = true;
      ++dropped;
    }
    if (dropped > 0) optimise(1);
    for (const MatchEdge& m : match_edges) {
      if (m.dropped)
        ++(m.direction ? result.rejected_directions : m.plane ? result.rejected_planes : result.rejected_matches);
      else
        ++(m.direction ? result.direction_matches
           : m.plane   ? result.plane_matches
           : m.loop    ? result.loop_matches
                       : result.sequential_matches);
    }
    // The graph as optimised, each match with its own information (the kernel's weights are
    // the optimiser's business).
    using Kind = PoseGraphExport::Kind;
    PoseGraphExport& g = result.graph;
    g.vertices = estimate;
    for (const Submap& s : submaps) g.anchor_rings.push_back(s.anchor_ring);
    std::vector<int> match_of(edges.size(), -1);
    for (size_t q = 0; q < match_edges.size(); ++q) match_of[match_edges[q].edge] = static_cast<int>(q);
    for (size_t e = 0; e < edges.size(); ++e) {
      GraphEdge edge = edges[e];
      Kind kind = edge.to >= n_submaps ? Kind::kFrame : Kind::kOdometry;
      if (const int q = match_of[e]; q >= 0) {
        const MatchEdge& m = match_edges[q];
        if (m.dropped) {
          ++g.dropped;
          continue;
        }
        edge.information = m.information;
        kind = m.direction ? Kind::kDirection : m.plane ? Kind::kPlane : m.loop ? Kind::kLoop : Kind::kMatch;
      }
      g.edges.push_back(edge);
      g.kinds.push_back(kind);
    }
  }

  // Per ring: its odometry pose moved by the corrections of the anchors around it, blended.
  std::vector<Pose2> correction(submaps.size());
  for (size_t k = 0; k < submaps.size(); ++k) correction[k] = compose(estimate[k], inverse(submaps[k].anchor_odometry));
  size_t k = 0;
  for (int r = 0; r < n_rings; ++r) {
    while (k + 1 < submaps.size() && submaps[k + 1].anchor_ring <= r) ++k;
    const Pose2 a = compose(correction[k], rings[r].pose);
    if (k + 1 >= submaps.size() || r <= submaps[k].anchor_ring) {
      result.poses.push_back(a);
      continue;
    }
    const Pose2 b = compose(correction[k + 1], rings[r].pose);
    const double t = static_cast<double>(r - submaps[k].anchor_ring) / (submaps[k + 1].anchor_ring - submaps[k].anchor_ring);
    result.poses.push_back(Pose2{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), wrapPi(a.phi + t * wrapPi(b.phi - a.phi))});
  }
  // Skipped only where the walls' directions, echoes' planes included, say odometry drifts: from
  // the matches or the learned maps' walls alone, exact odometry can estimate as high.
  if (o.check_consistency && !(noise_from_echo_directions && result.odometry_noise[0] >= o.check_below_noise)) {
    result.consistency = checkConsistency(rings, result.poses, inserter, robot, o);
    if (result.consistency.kept_odometry) {
      for (size_t r = 0; r < rings.size(); ++r) result.poses[r] = rings[r].pose;
    }
  }
  return result;
}

// Least squares of y on the columns of x in `use`, with a Cauchy kernel; the unused parameters 0.
struct BiasFit {
  Eigen::Vector2d p = Eigen::Vector2d::Zero(), sd = Eigen::Vector2d::Zero();
};
BiasFit fitBias(const std::vector<Eigen::Vector2d>& x, const std::vector<double>& y, const std::array<bool, 2>& use) {
  BiasFit f;
  const int n = static_cast<int>(y.size()), k = int(use[0]) + int(use[1]);
  if (k == 0 || n <= k) return f;
  std::vector<double> w(n, 1.0);
  Eigen::Matrix2d a;
  for (int round = 0; round < 6; ++round) {
    a = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d xi(use[0] ? x[i](0) : 0.0, use[1] ? x[i](1) : 0.0);
      a += w[i] * xi * xi.transpose();
      b += w[i] * y[i] * xi;
    }
    for (int j = 0; j < 2; ++j) {
      if (!use[j]) a(j, j) = 1.0;
    }
    f.p = a.ldlt().solve(b);
    // The kernel's scale from the residuals' median absolute value (at least 0.05 degrees).
    std::vector<double> r(n);
    for (int i = 0; i < n; ++i) r[i] = std::abs(y[i] - x[i].dot(f.p));
    std::vector<double> sorted = r;
    std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
    const double c = 2.385 * std::max(1.4826 * sorted[n / 2], 0.05 * M_PI / 180.0);
    for (int i = 0; i < n; ++i) w[i] = 1.0 / (1.0 + (r[i] / c) * (r[i] / c));
  }
  double chi2 = 0.0, weight = 0.0;
  for (int i = 0; i < n; ++i) {
    const double r = y[i] - x[i].dot(f.p);
    chi2 += w[i] * r * r;
    weight += w[i];
  }
  const Eigen::Matrix2d cov = chi2 / std::max(1.0, weight - k) * a.inverse();
  for (int j = 0; j < 2; ++j) f.sd(j) = use[j] ? std::sqrt(std::max(0.0, cov(j, j))) : 0.0;
  return f;
}
}  // namespace

OdometryBias estimateOdometryBias(const std::vector<SonarRing>& rings, const PoseGraphExport& graph) {
  OdometryBias bias;
  const std::vector<int>& anchors = graph.anchor_rings;
  if (anchors.size() < 3 || graph.vertices.size() < anchors.size()) return bias;
  std::vector<Eigen::Vector2d> x;  // the graph's turn, the distance driven
  std::vector<double> y;           // odometry's turn less the graph's
  double turned = 0.0, driven = 0.0;
  for (size_t i = 0; i + 1 < anchors.size(); ++i) {
    const int from = anchors[i], to = anchors[i + 1];
    if (from < 0 || to >= static_cast<int>(rings.size()) || to <= from) continue;
    double turn = 0.0, distance = 0.0;
    for (int r = from; r < to; ++r) {
      const Pose2 d = between(rings[r].pose, rings[r + 1].pose);
      turn += d.phi;
      distance += std::hypot(d.x, d.y);
    }
    const double graph_turn = turn + wrapPi(graph.vertices[i + 1].phi - graph.vertices[i].phi - turn);
    x.emplace_back(graph_turn, distance);
    y.push_back(turn - graph_turn);
    turned += std::abs(graph_turn);
    driven += distance;
  }
  bias.intervals = static_cast<int>(y.size());
  // Each parameter only where the run turns (a full turn in all) or drives (two metres) enough.
  const std::array<bool, 2> use{turned >= 2.0 * M_PI, driven >= 2.0};
  const BiasFit f = fitBias(x, y, use);
  bias.rotation_scale = f.p(0);
  bias.drift_rad_per_m = f.p(1);
  bias.rotation_scale_sd = f.sd(0);
  bias.drift_sd = f.sd(1);
  return bias;
}

std::vector<SonarRing> correctOdometryBias(const std::vector<SonarRing>& rings, const OdometryBias& bias) {
  if (!(1.0 + bias.rotation_scale > 0.0)) throw std::invalid_argument("correctOdometryBias: rotation_scale must be > -1");
  std::vector<SonarRing> out = rings;
  for (size_t r = 1; r < rings.size(); ++r) {
    Pose2 d = between(rings[r - 1].pose, rings[r].pose);
    d.phi = (d.phi - bias.drift_rad_per_m * std::hypot(d.x, d.y)) / (1.0 + bias.rotation_scale);
    out[r].pose = compose(out[r - 1].pose, d);
  }
  return out;
}

PoseGraphResult optimiseTrajectory(const std::vector<SonarRing>& rings, const RingInserter& inserter, const RobotConfig& robot,
                                   const PoseGraphOptions& options) {
  PoseGraphResult result = optimiseOnce(rings, inserter, robot, options);
  // Odometry's systematic error: fitted to the graph, corrected where significant, the graph
  // run again from the corrected odometry; each round's fit is of what the last left.
  OdometryBias total, fit;
  std::vector<SonarRing> corrected;
  for (int round = 0; round < options.bias_rounds; ++round) {
    fit = estimateOdometryBias(round == 0 ? rings : corrected, result.graph);
    OdometryBias step;
    if (fit.rotation_scale_sd > 0.0 && std::abs(fit.rotation_scale) >= options.bias_min_z * fit.rotation_scale_sd)
      step.rotation_scale = fit.rotation_scale;
    if (fit.drift_sd > 0.0 && std::abs(fit.drift_rad_per_m) >= options.bias_min_z * fit.drift_sd) step.drift_rad_per_m = fit.drift_rad_per_m;
    if (fit.intervals < options.bias_min_intervals || (step.rotation_scale == 0.0 && step.drift_rad_per_m == 0.0)) break;
    // Odometry's turn (1 + s_t)(1 + s) times the truth's, its drift d_t + (1 + s_t) d per metre.
    OdometryBias next;
    next.rotation_scale = (1.0 + total.rotation_scale) * (1.0 + step.rotation_scale) - 1.0;
    next.drift_rad_per_m = total.drift_rad_per_m + (1.0 + total.rotation_scale) * step.drift_rad_per_m;
    if (!(1.0 + next.rotation_scale > 0.5)) break;  // not a calibration error: leave it
    total = next;
    corrected = correctOdometryBias(rings, total);
    result = optimiseOnce(corrected, inserter, robot, options);
    result.bias_applied = total;
    result.bias_rounds = round + 1;
  }
  result.bias_fit = fit;
  return result;
}

void writeG2o(const PoseGraphExport& graph, std::ostream& out) {
  using Kind = PoseGraphExport::Kind;
  auto name = [](Kind k) {
    switch (k) {
      case Kind::kOdometry: return "odometry between consecutive sub-maps' middles";
      case Kind::kMatch: return "a correlative match between sub-maps close in time";
      case Kind::kLoop: return "a correlative match closing a loop";
      case Kind::kDirection: return "the walls' directions: a heading between two frame vertices";
      case Kind::kPlane: return "an echo plane both sub-maps share: an offset along its normal";
      case Kind::kFrame: return "a sub-map to the frame of its walls (its own error in their directions)";
    }
    return "";
  };
  // Written through a stream of its own: the caller's keeps its formatting.
  std::ostringstream text;
  text << std::setprecision(10);
  if (graph.vertices.empty()) {
    text << "# sonar_nn_mapping pose graph: none (fewer than two sub-maps)\n";
    out << text.str();
    return;
  }
  text << "# sonar_nn_mapping pose graph: " << graph.anchor_rings.size() << " sub-maps (vertices 0-"
       << static_cast<int>(graph.anchor_rings.size()) - 1 << ", each its middle ring's pose in the map frame), "
       << graph.vertices.size() - graph.anchor_rings.size() << " frames of their walls (heading only), " << graph.edges.size()
       << " constraints with their own information (" << graph.dropped << " dropped as outliers, not written)\n";
  for (size_t v = 0; v < graph.vertices.size(); ++v) {
    if (v < graph.anchor_rings.size()) text << "# sub-map " << v << ": rings around ring " << graph.anchor_rings[v] << "\n";
    const Pose2& p = graph.vertices[v];
    text << "VERTEX_SE2 " << v << ' ' << p.x << ' ' << p.y << ' ' << p.phi << "\n";
  }
  text << "FIX 0\n";
  for (size_t e = 0; e < graph.edges.size(); ++e) {
    if (e == 0 || graph.kinds[e] != graph.kinds[e - 1]) text << "# " << name(graph.kinds[e]) << "\n";
    const GraphEdge& g = graph.edges[e];
    const Eigen::Matrix3d& w = g.information;
    text << "EDGE_SE2 " << g.from << ' ' << g.to << ' ' << g.mean.x << ' ' << g.mean.y << ' ' << g.mean.phi << ' ' << w(0, 0) << ' '
         << w(0, 1) << ' ' << w(0, 2) << ' ' << w(1, 1) << ' ' << w(1, 2) << ' ' << w(2, 2) << "\n";
  }
  out << text.str();
}

void insertRingsAt(const std::vector<SonarRing>& rings, const std::vector<Pose2>& poses, SonarGridMap& map) {
  if (poses.size() != rings.size()) throw std::invalid_argument("insertRingsAt: one pose per ring");
  for (size_t k = 0; k < rings.size(); ++k) {
    SonarRing ring = rings[k];
    ring.pose = poses[k];
    map.insertRing(ring);
  }
  map.finishInsertions();
}

}  // namespace sonar_nn
