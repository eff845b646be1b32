// The forward kernel's body, compiled once per instruction set: the including file defines
// SONAR_NN_KERNELS_NS (the namespace) and SONAR_NN_KERNELS_EXPORT.
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <utility>
#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include "sonar_nn_mapping/mapping/kernels.h"
#include "sonar_nn_mapping/nn/mlp.h"

namespace sonar_nn::kernels::SONAR_NN_KERNELS_NS {

#if defined(__AVX512F__)
// The values at sixteen indices of `base` and their right-hand neighbours, gathered as 64-bit
// pairs (half the gathered elements of two float gathers) and split into `at` and `right`.
inline void gatherPairs(__m512i index, const float* base, __m512& at, __m512& right) {
  const __m512i even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
  const __m512i odd = _mm512_setr_epi32(1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31);
  const __m512 lo = _mm512_castpd_ps(_mm512_i32gather_pd(_mm512_castsi512_si256(index), base, 4));
  const __m512 hi = _mm512_castpd_ps(_mm512_i32gather_pd(_mm512_extracti64x4_epi64(index, 1), base, 4));
  at = _mm512_permutex2var_ps(lo, even, hi);
  right = _mm512_permutex2var_ps(lo, odd, hi);
}

// The common shape, tanh with one hidden layer after the first (rows multiples of 16, at most
// 64): four cells at a time through the whole network, their activations kept in L1 and the
// hidden layer's weights loaded once for the four. Writes each cell's output logit.
template <int kHiddenBlocks>
void forwardTanhFused(const FirstLayer& first, const Layer& hidden, const Layer& output, int n, float* logits) {
  using Eigen::internal::ptanh;
  constexpr int kCells = 4, kHidden = 16 * kHiddenBlocks;
  const int rows = first.rows, blocks = rows / 16, sonars = first.sonars;
  alignas(64) float h[kCells][64];
  __m512 bias[kHiddenBlocks], out_w[kHiddenBlocks];
  for (int b = 0; b < kHiddenBlocks; ++b) {
    bias[b] = _mm512_loadu_ps(hidden.bias + 16 * b);
    out_w[b] = _mm512_loadu_ps(output.weights + 16 * b);  // one row: its columns are contiguous
  }
  const float out_bias = output.bias[0];
  for (int c0 = 0; c0 < n; c0 += kCells) {
    // The first layer of each cell: its fixed part plus its four sonars' range parts.
    for (int q = 0; q < kCells; ++q) {
      const int c = std::min(c0 + q, n - 1);  // past the end: the last cell again, not stored
      const int* s = first.sensors + 4 * c;
      const float* f = first.fixed + static_cast<size_t>(c) * rows;
      const float* r0 = first.range_part + static_cast<size_t>(s[0]) * rows;
      const float* r1 = first.range_part + static_cast<size_t>(sonars + s[1]) * rows;
      const float* r2 = first.range_part + static_cast<size_t>(2 * sonars + s[2]) * rows;
      const float* r3 = first.range_part + static_cast<size_t>(3 * sonars + s[3]) * rows;
      for (int b = 0; b < blocks; ++b) {
        const __m512 x = _mm512_add_ps(_mm512_add_ps(_mm512_add_ps(_mm512_loadu_ps(f + 16 * b), _mm512_loadu_ps(r0 + 16 * b)),
                                                     _mm512_add_ps(_mm512_loadu_ps(r1 + 16 * b), _mm512_loadu_ps(r2 + 16 * b))),
                                       _mm512_loadu_ps(r3 + 16 * b));
        _mm512_store_ps(h[q] + 16 * b, ptanh(x));
      }
    }
    __m512 acc[kCells][kHiddenBlocks];
    for (int q = 0; q < kCells; ++q)
      for (int b = 0; b < kHiddenBlocks; ++b) acc[q][b] = bias[b];
    for (int k = 0; k < rows; ++k) {
      __m512 w[kHiddenBlocks];
      for (int b = 0; b < kHiddenBlocks; ++b) w[b] = _mm512_loadu_ps(hidden.weights + static_cast<size_t>(k) * kHidden + 16 * b);
      for (int q = 0; q < kCells; ++q) {
        const __m512 x = _mm512_set1_ps(h[q][k]);
        for (int b = 0; b < kHiddenBlocks; ++b) acc[q][b] = _mm512_fmadd_ps(w[b], x, acc[q][b]);
      }
    }
    for (int q = 0; q < kCells && c0 + q < n; ++q) {
      __m512 sum = _mm512_mul_ps(out_w[0], ptanh(acc[q][0]));
      for (int b = 1; b < kHiddenBlocks; ++b) sum = _mm512_fmadd_ps(out_w[b], ptanh(acc[q][b]), sum);
      logits[c0 + q] = _mm512_reduce_add_ps(sum) + out_bias;
    }
  }
}
#endif

SONAR_NN_KERNELS_EXPORT void forward(const FirstLayer& first, const Net& net, int n, float* hidden, float* scratch_a,
                                        float* scratch_b, float* probabilities) {
  float* logits = probabilities;
  using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;
  const auto act = static_cast<Activation>(net.activation);
  const int rows = first.rows, sonars = first.sonars;
  Eigen::Map<Matrix> in(hidden, rows, n);
  const Eigen::Map<const Matrix> fixed(first.fixed, rows, n), ranges(first.range_part, rows, 4 * sonars);
  // The output: P(occupied) = sigmoid(logit), within its side's dead zone of 0.5 exactly 0.5,
  // beyond it moved that much towards 0.5.
  auto output = [&] {
    Eigen::Map<Eigen::ArrayXf> z(logits, n);
    const Eigen::ArrayXf p = (1.0f + (-z).exp()).inverse(), half = Eigen::ArrayXf::Constant(n, 0.5f);
    z = (z > 0.0f).select((z <= net.occupied_logit).select(half, p - net.occupied_dead_zone),
                          (z >= -net.free_logit).select(half, p + net.free_dead_zone));
  };
#if defined(__AVX512F__)
  if (act == Activation::kTanh && net.count == 2 && first.rows % 16 == 0 && first.rows <= 64 && net.layers[0].cols == first.rows &&
      net.layers[1].rows == 1 && net.layers[1].cols == net.layers[0].rows && n > 0) {
    const Layer& h = net.layers[0];
    auto fused = h.rows == 16 ? &forwardTanhFused<1> : h.rows == 32 ? &forwardTanhFused<2> : h.rows == 48 ? &forwardTanhFused<3>
               : h.rows == 64 ? &forwardTanhFused<4> : nullptr;
    if (fused) {
      fused(first, h, net.layers[1], n, logits);
      output();
      return;
    }
  }
#endif
  for (int c = 0; c < n; ++c) {
    const int* s = first.sensors + 4 * c;
    in.col(c) = fixed.col(c) + ranges.col(s[0]) + ranges.col(sonars + s[1]) + ranges.col(2 * sonars + s[2]) +
                ranges.col(3 * sonars + s[3]);
  }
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
  // Cell indices are clamped to just outside the grid before they become ints: a ring far
  // outside the grid touches nothing, and its index must still fit an int.
  auto to_index = [](double f, int size) { return static_cast<int>(std::clamp(f, -2.0, size + 1.0)); };
  auto x2idx = [&](double x) { return to_index((x - in.x_min) / in.resolution, in.size_x); };
  auto y2idx = [&](double y) { return to_index((y - in.y_min) / in.resolution, in.size_y); };
  auto idx2x = [&](int i) { return in.x_min + (i + 0.5f) * in.resolution; };
  auto idx2y = [&](int i) { return in.y_min + (i + 0.5f) * in.resolution; };
  const int ix0 = std::max(0, x2idx(in.pose_x - reach)), ix1 = std::min(in.size_x - 1, x2idx(in.pose_x + reach));
  const int iy0 = std::max(0, y2idx(in.pose_y - reach)), iy1 = std::min(in.size_y - 1, y2idx(in.pose_y + reach));
  // The local map's fractional cell index of a global cell centre (cell i's centre at i) is
  // affine in (ix, iy).
  // The cell indices are found in double precision, as Eq. 4's definition finds them: Eq. 4's
  // four-nearest interpolation jumps where a point crosses a line of local centres, and a
  // robot driving at a heading of exactly 0 or 90 degrees puts whole rows of global cells
  // exactly on such lines, where a float would round them to the other side.
  const double res = in.resolution, centre = n / 2.0 - 0.5;
  const double step_fxd = c * res / in.cell_m, step_fyd = -s * res / in.cell_m;
  const double last_inside = std::nextafter(static_cast<double>(n - 1), 0.0);
  const float* value = in.value;
  float* evidence = out.evidence;
  float* keep = out.scratch;
  out.rows = 0;
  // The per-row bounds below carry a cell's margin each side, so they may multiply by
  // reciprocals; only the decisions of which cells are inside divide as the definition does.
  const double inv_res = 1.0 / res, inv_c = std::abs(c) < 1e-12 ? 0.0 : 1.0 / c, inv_ms = std::abs(s) < 1e-12 ? 0.0 : -1.0 / s;
  const double inv_step_x = std::abs(step_fxd) < 1e-12 ? 0.0 : 1.0 / step_fxd;
  const double inv_step_y = std::abs(step_fyd) < 1e-12 ? 0.0 : 1.0 / step_fyd;
  for (int iy = iy0; iy <= iy1; ++iy) {
    const double dy = idx2y(iy) - in.pose_y;
    // The columns of this row inside the rotated square: |c dx + s dy| <= half and
    // |-s dx + c dy| <= half bound dx to an interval.
    double lo = -reach - res, hi = reach + res;
    auto clip = [&](double inv_a, double b) {  // |a dx + b| <= half
      if (inv_a == 0.0) {
        if (std::abs(b) > half) hi = lo - 1;
        return;
      }
      const double x1 = (-half - b) * inv_a, x2 = (half - b) * inv_a;
      lo = std::max(lo, std::min(x1, x2));
      hi = std::min(hi, std::max(x1, x2));
    };
    clip(inv_c, s * dy);
    clip(inv_ms, c * dy);
    if (hi < lo) continue;
    auto column = [&](double x) { return to_index((x - in.x_min) * inv_res, in.size_x); };
    const int jx0 = std::max(ix0, column(in.pose_x + lo) - 1), jx1 = std::min(ix1, column(in.pose_x + hi) + 1);
    const int columns = jx1 - jx0 + 1;
    if (columns <= 0) continue;
    const double dx0 = idx2x(jx0) - in.pose_x;
    const double fx0d = (c * dx0 + s * dy) / in.cell_m + centre, fy0d = (-s * dx0 + c * dy) / in.cell_m + centre;
    // The cells whose four nearest local centres all exist (0 <= f and f < n - 1 for both
    // indices) form one run of the row, [inside_lo, inside_hi]: decided in double precision
    // from each cell's offset as the definition computes it, so that a row running along the
    // local map's edge (a heading of exactly 0 or 90 degrees) is in or out as the exact
    // geometry says, not as float rounding does.
    const double lastd = n - 1;
    auto offset_x = [&](int t) { return static_cast<double>(idx2x(jx0 + t)) - in.pose_x; };
    auto inside_at = [&](int t) {
      const double dx = offset_x(t);
      const double x = (c * dx + s * dy) / in.cell_m + centre, y = (-s * dx + c * dy) / in.cell_m + centre;
      return x >= 0.0 && y >= 0.0 && x < lastd && y < lastd;
    };
    double t_lo = 0.0, t_hi = columns - 1.0;
    for (const auto& [f0, inv_step] : {std::pair<double, double>{fx0d, inv_step_x}, std::pair<double, double>{fy0d, inv_step_y}}) {
      if (inv_step == 0.0) continue;  // constant along the row: inside_at decides
      const double a = (0.0 - f0) * inv_step, b = (lastd - f0) * inv_step;
      t_lo = std::max(t_lo, std::floor(std::min(a, b)) - 1.0);
      t_hi = std::min(t_hi, std::ceil(std::max(a, b)) + 1.0);
    }
    int inside_lo = static_cast<int>(std::clamp(t_lo, 0.0, static_cast<double>(columns))),
        inside_hi = static_cast<int>(std::clamp(t_hi, -1.0, columns - 1.0));
    while (inside_lo <= inside_hi && !inside_at(inside_lo)) ++inside_lo;
    while (inside_hi >= inside_lo && !inside_at(inside_hi)) --inside_hi;
    // Within the row a cell's local indices are the row's first plus t steps (exact when the
    // heading makes a step 0, as along an axis; otherwise within 1e-14 of a cell).
    // Cells whose four nearest local centres do not all exist, or are all 0.5 (Eq. 4 gives
    // 0.5, which leaves the cell unchanged), get weight 0 in `keep`; the rest Eq. 4's value,
    // clamped for its log-odds.
    int t = 0;
    int padded = columns;  // the row's cells plus the lanes the vector loop ran past its end
#if defined(__AVX512F__)
    // Sixteen cells at a time, the four values gathered; the last step's lanes past the row
    // get 0.5 and weight 0 (the row's storage is a multiple of 16 floats).
    {
      const __m512 one = _mm512_set1_ps(1.0f), half_ = _mm512_set1_ps(0.5f), three_halves = _mm512_set1_ps(1.5f);
      const __m512 eps = _mm512_set1_ps(1e-14f), lo_p = _mm512_set1_ps(1e-6f), hi_p = _mm512_set1_ps(1.0f - 1e-6f);
      const __m512i lane_i = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
      const __m512i run_lo = _mm512_set1_epi32(inside_lo - 1), run_hi = _mm512_set1_epi32(inside_hi + 1);
      const __m512d lane_d = _mm512_setr_pd(0, 1, 2, 3, 4, 5, 6, 7), eight = _mm512_set1_pd(8.0);
      const __m512d vfx0 = _mm512_set1_pd(fx0d), vfy0 = _mm512_set1_pd(fy0d);
      const __m512d vsx = _mm512_set1_pd(step_fxd), vsy = _mm512_set1_pd(step_fyd);
      const __m512d zero_d = _mm512_setzero_pd(), vinside = _mm512_set1_pd(last_inside);
      const __m512i vn = _mm512_set1_epi32(n);
      // 1 / sqrt: the hardware estimate (14 bits) and one Newton step.
      auto inverse_sqrt = [&](__m512 d2) {
        d2 = _mm512_max_ps(d2, eps);
        const __m512 r = _mm512_rsqrt14_ps(d2);
        return _mm512_mul_ps(r, _mm512_fnmadd_ps(_mm512_mul_ps(half_, d2), _mm512_mul_ps(r, r), three_halves));
      };
      // Eight lanes of a fractional index in double: its floor and its fraction.
      auto split = [&](__m512d f, __m256i& whole, __m256& fraction) {
        f = _mm512_min_pd(_mm512_max_pd(f, zero_d), vinside);
        whole = _mm512_cvttpd_epi32(f);  // truncation = floor here
        fraction = _mm512_cvtpd_ps(_mm512_sub_pd(f, _mm512_cvtepi32_pd(whole)));
      };
      auto join_i = [](__m256i lo, __m256i hi) { return _mm512_inserti64x4(_mm512_castsi256_si512(lo), hi, 1); };
      auto join_f = [](__m256 lo, __m256 hi) {
        return _mm512_castpd_ps(_mm512_insertf64x4(_mm512_castps_pd(_mm512_castps256_ps512(lo)), _mm256_castps_pd(hi), 1));
      };
      for (; t < columns; t += 16) {
        const __m512d ta = _mm512_add_pd(_mm512_set1_pd(static_cast<double>(t)), lane_d), tb = _mm512_add_pd(ta, eight);
        __m256i ia, ib, ja, jb;
        __m256 ua, ub, va, vb;
        split(_mm512_add_pd(vfx0, _mm512_mul_pd(ta, vsx)), ia, ua);
        split(_mm512_add_pd(vfx0, _mm512_mul_pd(tb, vsx)), ib, ub);
        split(_mm512_add_pd(vfy0, _mm512_mul_pd(ta, vsy)), ja, va);
        split(_mm512_add_pd(vfy0, _mm512_mul_pd(tb, vsy)), jb, vb);
        const __m512i k0 = _mm512_add_epi32(_mm512_mullo_epi32(join_i(ja, jb), vn), join_i(ia, ib));
        const __m512 u = join_f(ua, ub), v = join_f(va, vb);
        const __m512 u1 = _mm512_sub_ps(one, u), v1 = _mm512_sub_ps(one, v);
        const __m512 uu = _mm512_mul_ps(u, u), vv = _mm512_mul_ps(v, v), uu1 = _mm512_mul_ps(u1, u1), vv1 = _mm512_mul_ps(v1, v1);
        const __m512 w0 = inverse_sqrt(_mm512_add_ps(uu, vv)), w1 = inverse_sqrt(_mm512_add_ps(uu1, vv));
        const __m512 w2 = inverse_sqrt(_mm512_add_ps(uu, vv1)), w3 = inverse_sqrt(_mm512_add_ps(uu1, vv1));
        __m512 a0, a1, a2, a3;
        gatherPairs(k0, value, a0, a1);
        gatherPairs(k0, value + n, a2, a3);
        const __m512 num = _mm512_fmadd_ps(w0, a0, _mm512_fmadd_ps(w1, a1, _mm512_fmadd_ps(w2, a2, _mm512_mul_ps(w3, a3))));
        const __m512 p = _mm512_div_ps(num, _mm512_add_ps(_mm512_add_ps(w0, w1), _mm512_add_ps(w2, w3)));
        const __m512i ti = _mm512_add_epi32(_mm512_set1_epi32(t), lane_i);
        const __mmask16 inside = _mm512_cmpgt_epi32_mask(ti, run_lo) & _mm512_cmpgt_epi32_mask(run_hi, ti);
        const __mmask16 says = _mm512_cmp_ps_mask(a0, half_, _CMP_NEQ_UQ) | _mm512_cmp_ps_mask(a1, half_, _CMP_NEQ_UQ) |
                               _mm512_cmp_ps_mask(a2, half_, _CMP_NEQ_UQ) | _mm512_cmp_ps_mask(a3, half_, _CMP_NEQ_UQ);
        const __mmask16 kept = inside & says;
        _mm512_store_ps(evidence + t, _mm512_mask_blend_ps(kept, half_, _mm512_min_ps(_mm512_max_ps(p, lo_p), hi_p)));
        _mm512_storeu_ps(keep + t, _mm512_maskz_mov_ps(kept, one));
      }
      padded = t;
    }
#elif defined(__AVX2__) && defined(__FMA__)
    // Eight cells at a time, the four values gathered.
    {
      const __m256 one = _mm256_set1_ps(1.0f);
      const __m256i lane_i = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
      const __m256i run_lo = _mm256_set1_epi32(inside_lo - 1), run_hi = _mm256_set1_epi32(inside_hi + 1);
      const __m256d lane_d = _mm256_setr_pd(0, 1, 2, 3), four = _mm256_set1_pd(4.0);
      const __m256d vfx0 = _mm256_set1_pd(fx0d), vfy0 = _mm256_set1_pd(fy0d);
      const __m256d vsx = _mm256_set1_pd(step_fxd), vsy = _mm256_set1_pd(step_fyd);
      const __m256d zero_d = _mm256_setzero_pd(), vinside = _mm256_set1_pd(last_inside);
      const __m256 eps = _mm256_set1_ps(1e-14f);
      const __m256 half_ = _mm256_set1_ps(0.5f), three_halves = _mm256_set1_ps(1.5f);
      const __m256 lo_p = _mm256_set1_ps(1e-6f), hi_p = _mm256_set1_ps(1.0f - 1e-6f);
      const __m256i vn = _mm256_set1_epi32(n);
      // 1 / sqrt: the hardware estimate and one Newton step (relative error about 1e-7).
      auto inverse_sqrt = [&](__m256 d2) {
        d2 = _mm256_max_ps(d2, eps);
        const __m256 r = _mm256_rsqrt_ps(d2);
        return _mm256_mul_ps(r, _mm256_fnmadd_ps(_mm256_mul_ps(half_, d2), _mm256_mul_ps(r, r), three_halves));
      };
      // Four lanes of a fractional index in double: its floor and its fraction.
      auto split = [&](__m256d f, __m128i& whole, __m128& fraction) {
        f = _mm256_min_pd(_mm256_max_pd(f, zero_d), vinside);
        whole = _mm256_cvttpd_epi32(f);  // truncation = floor here
        fraction = _mm256_cvtpd_ps(_mm256_sub_pd(f, _mm256_cvtepi32_pd(whole)));
      };
      for (; t < columns; t += 8) {
        const __m256i ti = _mm256_add_epi32(_mm256_set1_epi32(t), lane_i);
        const __m256 inside = _mm256_castsi256_ps(_mm256_and_si256(_mm256_cmpgt_epi32(ti, run_lo), _mm256_cmpgt_epi32(run_hi, ti)));
        const __m256d ta = _mm256_add_pd(_mm256_set1_pd(static_cast<double>(t)), lane_d), tb = _mm256_add_pd(ta, four);
        __m128i ia, ib, ja, jb;
        __m128 ua, ub, va, vb;
        split(_mm256_add_pd(vfx0, _mm256_mul_pd(ta, vsx)), ia, ua);
        split(_mm256_add_pd(vfx0, _mm256_mul_pd(tb, vsx)), ib, ub);
        split(_mm256_add_pd(vfy0, _mm256_mul_pd(ta, vsy)), ja, va);
        split(_mm256_add_pd(vfy0, _mm256_mul_pd(tb, vsy)), jb, vb);
        const __m256i i0 = _mm256_set_m128i(ib, ia), j0 = _mm256_set_m128i(jb, ja);
        const __m256i k0 = _mm256_add_epi32(_mm256_mullo_epi32(j0, vn), i0);
        const __m256 u = _mm256_set_m128(ub, ua), v = _mm256_set_m128(vb, va);
        const __m256 u1 = _mm256_sub_ps(one, u), v1 = _mm256_sub_ps(one, v);
        const __m256 uu = _mm256_mul_ps(u, u), vv = _mm256_mul_ps(v, v), uu1 = _mm256_mul_ps(u1, u1), vv1 = _mm256_mul_ps(v1, v1);
        const __m256 w0 = inverse_sqrt(_mm256_add_ps(uu, vv)), w1 = inverse_sqrt(_mm256_add_ps(uu1, vv));
        const __m256 w2 = inverse_sqrt(_mm256_add_ps(uu, vv1)), w3 = inverse_sqrt(_mm256_add_ps(uu1, vv1));
        const __m256 a0 = _mm256_i32gather_ps(value, k0, 4), a1 = _mm256_i32gather_ps(value + 1, k0, 4);
        const __m256 a2 = _mm256_i32gather_ps(value + n, k0, 4), a3 = _mm256_i32gather_ps(value + n + 1, k0, 4);
        const __m256 num = _mm256_fmadd_ps(w0, a0, _mm256_fmadd_ps(w1, a1, _mm256_fmadd_ps(w2, a2, _mm256_mul_ps(w3, a3))));
        const __m256 p = _mm256_div_ps(num, _mm256_add_ps(_mm256_add_ps(w0, w1), _mm256_add_ps(w2, w3)));
        const __m256 says = _mm256_or_ps(_mm256_or_ps(_mm256_cmp_ps(a0, half_, _CMP_NEQ_UQ), _mm256_cmp_ps(a1, half_, _CMP_NEQ_UQ)),
                                         _mm256_or_ps(_mm256_cmp_ps(a2, half_, _CMP_NEQ_UQ), _mm256_cmp_ps(a3, half_, _CMP_NEQ_UQ)));
        const __m256 kept = _mm256_and_ps(inside, says);
        _mm256_store_ps(evidence + t, _mm256_blendv_ps(half_, _mm256_min_ps(_mm256_max_ps(p, lo_p), hi_p), kept));
        _mm256_storeu_ps(keep + t, _mm256_and_ps(kept, one));
      }
      padded = t;
    }
#endif
    for (; t < columns; ++t) {
      const bool inside = t >= inside_lo && t <= inside_hi;
      const double x = std::min(std::max(fx0d + t * step_fxd, 0.0), last_inside);
      const double y = std::min(std::max(fy0d + t * step_fyd, 0.0), last_inside);
      const int i0 = static_cast<int>(x), j0 = static_cast<int>(y);  // truncation = floor here
      const int k0 = j0 * n + i0;
      if (!inside || (value[k0] == 0.5f && value[k0 + 1] == 0.5f && value[k0 + n] == 0.5f && value[k0 + n + 1] == 0.5f)) {
        evidence[t] = 0.5f;
        keep[t] = 0.0f;
        continue;
      }
      const float u = static_cast<float>(x - i0), v = static_cast<float>(y - j0), u1 = 1.0f - u, v1 = 1.0f - v;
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
    // The log-odds over whole vectors (the padding lanes hold 0.5 and weight 0).
    Eigen::Map<Eigen::ArrayXf> e(evidence, padded);
    e = (e / (1.0f - e)).log() * Eigen::Map<const Eigen::ArrayXf>(keep, padded);
    out.start[out.rows] = iy * in.size_x + jx0;
    out.length[out.rows] = columns;
    ++out.rows;
    evidence += (columns + kAlignFloats - 1) / kAlignFloats * kAlignFloats;
  }
}

SONAR_NN_KERNELS_EXPORT void apply(const Bayes& grid, const int* start, const int* length, int rows, const float* evidence) {
  const float max_l = grid.max_log_odds, range = grid.range, per_unit = grid.per_unit;
  for (int r = 0; r < rows; ++r) {
    float* l = grid.log_odds + start[r];
    signed char* cell = grid.cells + start[r];
    const int count = length[r];
    int t = 0;
#if defined(__AVX512F__)
    const __m512 vmax = _mm512_set1_ps(max_l), vmin = _mm512_set1_ps(-max_l), vper = _mm512_set1_ps(per_unit);
    const __m512 vrange = _mm512_set1_ps(range), vlow = _mm512_set1_ps(-range);
    const __m512 half_ = _mm512_set1_ps(0.5f), zero = _mm512_setzero_ps();
    for (; t < count; t += 16) {
      const __mmask16 lanes = count - t >= 16 ? static_cast<__mmask16>(0xffff) : static_cast<__mmask16>((1u << (count - t)) - 1u);
      const __m512 e = _mm512_maskz_loadu_ps(lanes, evidence + t);
      const __m512 sum = _mm512_min_ps(_mm512_max_ps(_mm512_add_ps(_mm512_maskz_loadu_ps(lanes, l + t), e), vmin), vmax);
      _mm512_mask_storeu_ps(l + t, lanes, sum);
      const __mmask16 changed = _mm512_mask_cmp_ps_mask(lanes, e, zero, _CMP_NEQ_UQ);
      const __m512 at = _mm512_add_ps(_mm512_mul_ps(_mm512_add_ps(_mm512_min_ps(_mm512_max_ps(sum, vlow), vrange), vrange), vper), half_);
      const __m512i value = _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), changed, _mm512_cvttps_epi32(at), grid.cell_value, 4);
      _mm512_mask_cvtepi32_storeu_epi8(cell + t, changed, value);
    }
#endif
    for (; t < count; ++t) {
      const float sum = std::min(std::max(l[t] + evidence[t], -max_l), max_l);
      l[t] = sum;
      if (evidence[t] != 0.0f) {
        cell[t] = static_cast<signed char>(grid.cell_value[static_cast<int>((std::min(std::max(sum, -range), range) + range) * per_unit + 0.5f)]);
      }
    }
    evidence += (count + kAlignFloats - 1) / kAlignFloats * kAlignFloats;
  }
}

SONAR_NN_KERNELS_EXPORT void match(const MatchInput& in, double* scores) {
  const int wx = in.wx, last_i = in.wx - 2, last_j = in.wy - 2;
  auto bilinear = [&](float fx, float fy, float& out) {
    const float fi = std::floor(fx), fj = std::floor(fy);
    if (!(fi >= 0.0f && fj >= 0.0f && fi <= static_cast<float>(last_i) && fj <= static_cast<float>(last_j))) return false;
    const int i = static_cast<int>(fi), j = static_cast<int>(fj);
    const float u = fx - fi, v = fy - fj;
    const float* r0 = in.window + static_cast<size_t>(j) * wx + i;
    const float* r1 = r0 + wx;
    out = (1 - v) * ((1 - u) * r0[0] + u * r0[1]) + v * ((1 - u) * r1[0] + u * r1[1]);
    return true;
  };
  for (int k = 0; k < in.candidates; ++k) {
    const float ox = in.dx[k], oy = in.dy[k];
    double total = 0.0;
    int t = 0;
#if defined(__AVX512F__)
    {
      const __m512 vox = _mm512_set1_ps(ox), voy = _mm512_set1_ps(oy), zero = _mm512_setzero_ps(), one = _mm512_set1_ps(1.0f);
      const __m512 max_i = _mm512_set1_ps(static_cast<float>(last_i)), max_j = _mm512_set1_ps(static_cast<float>(last_j));
      const __m512i vwx = _mm512_set1_epi32(wx);
      __m512 acc = zero;
      for (; t + 16 <= in.n; t += 16) {
        const __m512 fx = _mm512_add_ps(_mm512_loadu_ps(in.x + t), vox), fy = _mm512_add_ps(_mm512_loadu_ps(in.y + t), voy);
        const __m512 fi = _mm512_roundscale_ps(fx, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
        const __m512 fj = _mm512_roundscale_ps(fy, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
        const __mmask16 inside = _mm512_cmp_ps_mask(fi, zero, _CMP_GE_OQ) & _mm512_cmp_ps_mask(fj, zero, _CMP_GE_OQ) &
                                 _mm512_cmp_ps_mask(fi, max_i, _CMP_LE_OQ) & _mm512_cmp_ps_mask(fj, max_j, _CMP_LE_OQ);
        // Outside lanes read cell (0, 0) and are masked out of the sum.
        const __m512i i = _mm512_cvttps_epi32(_mm512_maskz_mov_ps(inside, fi)), j = _mm512_cvttps_epi32(_mm512_maskz_mov_ps(inside, fj));
        const __m512 u = _mm512_sub_ps(fx, fi), v = _mm512_sub_ps(fy, fj);
        const __m512i k0 = _mm512_add_epi32(_mm512_mullo_epi32(j, vwx), i);
        __m512 a0, a1, a2, a3;
        gatherPairs(k0, in.window, a0, a1);
        gatherPairs(k0, in.window + wx, a2, a3);
        const __m512 u1 = _mm512_sub_ps(one, u), v1 = _mm512_sub_ps(one, v);
        const __m512 top = _mm512_add_ps(_mm512_mul_ps(u1, a0), _mm512_mul_ps(u, a1));
        const __m512 bottom = _mm512_add_ps(_mm512_mul_ps(u1, a2), _mm512_mul_ps(u, a3));
        const __m512 m = _mm512_add_ps(_mm512_mul_ps(v1, top), _mm512_mul_ps(v, bottom));
        acc = _mm512_mask3_fmadd_ps(_mm512_loadu_ps(in.w + t), m, acc, inside);
      }
      total = _mm512_reduce_add_ps(acc);
    }
#endif
    for (; t < in.n; ++t) {
      float m = 0.0f;
      if (bilinear(in.x[t] + ox, in.y[t] + oy, m)) total += in.w[t] * m;
    }
    scores[k] = total;
  }
}

}  // namespace sonar_nn::kernels::SONAR_NN_KERNELS_NS
