// The forward kernel's body, compiled once per instruction set: the including file defines
// SONAR_NN_KERNELS_NS (the namespace) and SONAR_NN_KERNELS_EXPORT.
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include "sonar_nn_mapping/mapping/kernels.h"
#include "sonar_nn_mapping/nn/mlp.h"

namespace sonar_nn::kernels::SONAR_NN_KERNELS_NS {

SONAR_NN_KERNELS_EXPORT void forward(const FirstLayer& first, const Net& net, int n, float* hidden, float* scratch_a,
                                        float* scratch_b, float* probabilities) {
  float* logits = probabilities;
  using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;
  const auto act = static_cast<Activation>(net.activation);
  const int rows = first.rows, sonars = first.sonars;
  Eigen::Map<Matrix> in(hidden, rows, n);
  const Eigen::Map<const Matrix> fixed(first.fixed, rows, n), ranges(first.range_part, rows, 4 * sonars);
  for (int c = 0; c < n; ++c) {
    const int* s = first.sensors + 4 * c;
    in.col(c) = fixed.col(c) + ranges.col(s[0]) + ranges.col(sonars + s[1]) + ranges.col(2 * sonars + s[2]) +
                ranges.col(3 * sonars + s[3]);
  }
  // The output: P(occupied) = sigmoid(logit), within the dead zone of 0.5 exactly 0.5,
  // beyond it moved that much towards 0.5.
  auto output = [&] {
    Eigen::Map<Eigen::ArrayXf> z(logits, n);
    const float dz = net.dead_zone, bound = net.dead_zone_logit;
    const Eigen::ArrayXf p = (1.0f + (-z).exp()).inverse();
    z = (z.abs() <= bound).select(Eigen::ArrayXf::Constant(n, 0.5f), (p > 0.5f).select(p - dz, p + dz));
  };
  if (net.count == 0) {  // no hidden layer: the first layer was the output
    Eigen::Map<Eigen::RowVectorXf>(logits, n) = in.row(0);
    output();
    return;
  }
  applyActivation(act, in);
  const float* below = hidden;
  int below_rows = rows;
  for (int l = 0; l < net.count; ++l) {
    const Layer& layer = net.layers[l];
    const bool last = l + 1 == net.count;
    float* out_data = last ? logits : (l % 2 == 0 ? scratch_a : scratch_b);
    Eigen::Map<Matrix> out(out_data, layer.rows, n);
    const Eigen::Map<const Matrix> w(layer.weights, layer.rows, layer.cols);
    const Eigen::Map<const Eigen::VectorXf> b(layer.bias, layer.rows);
    out.noalias() = w * Eigen::Map<const Matrix>(below, below_rows, n);
    out.colwise() += b;
    if (!last) applyActivation(act, out);
    below = out_data;
    below_rows = layer.rows;
  }
  output();
}

SONAR_NN_KERNELS_EXPORT void eq4(const Eq4Input& in, Eq4Output& out) {
  const int n = in.n;
  const double half = n * in.cell_m / 2.0;
  const double reach = half * std::sqrt(2.0);
  const double c = std::cos(in.pose_phi), s = std::sin(in.pose_phi);
  auto x2idx = [&](double x) { return static_cast<int>((x - in.x_min) / in.resolution); };
  auto y2idx = [&](double y) { return static_cast<int>((y - in.y_min) / in.resolution); };
  auto idx2x = [&](int i) { return in.x_min + (i + 0.5f) * in.resolution; };
  auto idx2y = [&](int i) { return in.y_min + (i + 0.5f) * in.resolution; };
  const int ix0 = std::max(0, x2idx(in.pose_x - reach)), ix1 = std::min(in.size_x - 1, x2idx(in.pose_x + reach));
  const int iy0 = std::max(0, y2idx(in.pose_y - reach)), iy1 = std::min(in.size_y - 1, y2idx(in.pose_y + reach));
  // The local map's fractional cell index of a global cell centre (cell i's centre at i) is
  // affine in (ix, iy).
  const double res = in.resolution, to_index = 1.0 / in.cell_m, centre = n / 2.0 - 0.5;
  const float step_fx = static_cast<float>(c * res * to_index), step_fy = static_cast<float>(-s * res * to_index);
  const float last = static_cast<float>(n - 1), last_inside = std::nextafter(last, 0.0f);
  const float* value = in.value;
  const int* informative = in.informative;
  float* evidence = out.evidence;
  float* keep = out.scratch;
  out.rows = 0;
  for (int iy = iy0; iy <= iy1; ++iy) {
    const double dy = idx2y(iy) - in.pose_y;
    // The columns of this row inside the rotated square: |c dx + s dy| <= half and
    // |-s dx + c dy| <= half bound dx to an interval.
    double lo = -reach - res, hi = reach + res;
    auto clip = [&](double a, double b) {  // |a dx + b| <= half
      if (std::abs(a) < 1e-12) {
        if (std::abs(b) > half) hi = lo - 1;
        return;
      }
      const double x1 = (-half - b) / a, x2 = (half - b) / a;
      lo = std::max(lo, std::min(x1, x2));
      hi = std::min(hi, std::max(x1, x2));
    };
    clip(c, s * dy);
    clip(-s, c * dy);
    if (hi < lo) continue;
    const int jx0 = std::max(ix0, x2idx(in.pose_x + lo) - 1), jx1 = std::min(ix1, x2idx(in.pose_x + hi) + 1);
    const int columns = jx1 - jx0 + 1;
    if (columns <= 0) continue;
    const double dx0 = idx2x(jx0) - in.pose_x;
    const float fx0 = static_cast<float>((c * dx0 + s * dy) * to_index + centre);
    const float fy0 = static_cast<float>((-s * dx0 + c * dy) * to_index + centre);
    // Cells whose four nearest local centres do not all exist, or whose block says nothing,
    // get weight 0 in `keep`; the rest Eq. 4's value, clamped for its log-odds.
    int t = 0;
#if defined(__AVX2__) && defined(__FMA__)
    // Eight cells at a time, the four values gathered.
    const __m256 lane = _mm256_setr_ps(0, 1, 2, 3, 4, 5, 6, 7), zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
    const __m256 vx0 = _mm256_set1_ps(fx0), vy0 = _mm256_set1_ps(fy0), sx = _mm256_set1_ps(step_fx), sy = _mm256_set1_ps(step_fy);
    const __m256 vlast = _mm256_set1_ps(last), vinside = _mm256_set1_ps(last_inside), eps = _mm256_set1_ps(1e-14f);
    const __m256 half_ = _mm256_set1_ps(0.5f), three_halves = _mm256_set1_ps(1.5f);
    const __m256 lo_p = _mm256_set1_ps(1e-6f), hi_p = _mm256_set1_ps(1.0f - 1e-6f);
    const __m256i vn = _mm256_set1_epi32(n);
    // 1 / sqrt: the hardware estimate and one Newton step (relative error about 1e-7).
    auto inverse_sqrt = [&](__m256 d2) {
      d2 = _mm256_max_ps(d2, eps);
      const __m256 r = _mm256_rsqrt_ps(d2);
      return _mm256_mul_ps(r, _mm256_fnmadd_ps(_mm256_mul_ps(half_, d2), _mm256_mul_ps(r, r), three_halves));
    };
    for (; t + 8 <= columns; t += 8) {
      const __m256 tt = _mm256_add_ps(_mm256_set1_ps(static_cast<float>(t)), lane);
      const __m256 fx = _mm256_fmadd_ps(tt, sx, vx0), fy = _mm256_fmadd_ps(tt, sy, vy0);
      const __m256 inside = _mm256_and_ps(_mm256_and_ps(_mm256_cmp_ps(fx, zero, _CMP_GE_OQ), _mm256_cmp_ps(fy, zero, _CMP_GE_OQ)),
                                          _mm256_and_ps(_mm256_cmp_ps(fx, vlast, _CMP_LT_OQ), _mm256_cmp_ps(fy, vlast, _CMP_LT_OQ)));
      const __m256 x = _mm256_min_ps(_mm256_max_ps(fx, zero), vinside), y = _mm256_min_ps(_mm256_max_ps(fy, zero), vinside);
      const __m256i i0 = _mm256_cvttps_epi32(x), j0 = _mm256_cvttps_epi32(y);
      const __m256i k0 = _mm256_add_epi32(_mm256_mullo_epi32(j0, vn), i0);
      const __m256 u = _mm256_sub_ps(x, _mm256_cvtepi32_ps(i0)), v = _mm256_sub_ps(y, _mm256_cvtepi32_ps(j0));
      const __m256 u1 = _mm256_sub_ps(one, u), v1 = _mm256_sub_ps(one, v);
      const __m256 uu = _mm256_mul_ps(u, u), vv = _mm256_mul_ps(v, v), uu1 = _mm256_mul_ps(u1, u1), vv1 = _mm256_mul_ps(v1, v1);
      const __m256 w0 = inverse_sqrt(_mm256_add_ps(uu, vv)), w1 = inverse_sqrt(_mm256_add_ps(uu1, vv));
      const __m256 w2 = inverse_sqrt(_mm256_add_ps(uu, vv1)), w3 = inverse_sqrt(_mm256_add_ps(uu1, vv1));
      const __m256 a0 = _mm256_i32gather_ps(value, k0, 4), a1 = _mm256_i32gather_ps(value + 1, k0, 4);
      const __m256 a2 = _mm256_i32gather_ps(value + n, k0, 4), a3 = _mm256_i32gather_ps(value + n + 1, k0, 4);
      const __m256 num = _mm256_fmadd_ps(w0, a0, _mm256_fmadd_ps(w1, a1, _mm256_fmadd_ps(w2, a2, _mm256_mul_ps(w3, a3))));
      const __m256 p = _mm256_div_ps(num, _mm256_add_ps(_mm256_add_ps(w0, w1), _mm256_add_ps(w2, w3)));
      _mm256_storeu_ps(evidence + t, _mm256_min_ps(_mm256_max_ps(p, lo_p), hi_p));
      const __m256i said = _mm256_i32gather_epi32(informative, k0, 4);
      const __m256 says = _mm256_castsi256_ps(_mm256_xor_si256(_mm256_cmpeq_epi32(said, _mm256_setzero_si256()), _mm256_set1_epi32(-1)));
      _mm256_storeu_ps(keep + t, _mm256_and_ps(_mm256_and_ps(inside, says), one));
    }
#endif
    for (; t < columns; ++t) {
      const float fx = fx0 + static_cast<float>(t) * step_fx, fy = fy0 + static_cast<float>(t) * step_fy;
      const bool inside = fx >= 0.0f && fy >= 0.0f && fx < last && fy < last;
      const int i0 = static_cast<int>(std::min(std::max(fx, 0.0f), last_inside));  // truncation = floor here
      const int j0 = static_cast<int>(std::min(std::max(fy, 0.0f), last_inside));
      const int k0 = j0 * n + i0;
      if (!inside || !informative[k0]) {
        evidence[t] = 0.5f;
        keep[t] = 0.0f;
        continue;
      }
      const float x = fx, y = fy;
      const float u = x - static_cast<float>(i0), v = y - static_cast<float>(j0), u1 = 1.0f - u, v1 = 1.0f - v;
      // Inverse distances in cells (the cell size cancels); a coincident centre's weight is
      // so large that the cell takes its value.
      const float w0 = 1.0f / std::sqrt(std::max(u * u + v * v, 1e-14f));
      const float w1 = 1.0f / std::sqrt(std::max(u1 * u1 + v * v, 1e-14f));
      const float w2 = 1.0f / std::sqrt(std::max(u * u + v1 * v1, 1e-14f));
      const float w3 = 1.0f / std::sqrt(std::max(u1 * u1 + v1 * v1, 1e-14f));
      const float p = (w0 * value[k0] + w1 * value[k0 + 1] + w2 * value[k0 + n] + w3 * value[k0 + n + 1]) / (w0 + w1 + w2 + w3);
      evidence[t] = std::min(std::max(p, 1e-6f), 1.0f - 1e-6f);
      keep[t] = 1.0f;
    }
    Eigen::Map<Eigen::ArrayXf> e(evidence, columns);
    e = (e / (1.0f - e)).log() * Eigen::Map<const Eigen::ArrayXf>(keep, columns);
    out.start[out.rows] = iy * in.size_x + jx0;
    out.length[out.rows] = columns;
    ++out.rows;
    evidence += (columns + kAlignFloats - 1) / kAlignFloats * kAlignFloats;
  }
}

}  // namespace sonar_nn::kernels::SONAR_NN_KERNELS_NS
