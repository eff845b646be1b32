// The mapper's two hot loops as kernels chosen for the CPU at run time: the learned model's
// forward pass, and Eq. 4 of a local map onto the global cells under it. Each has a baseline
// build (SSE2 on x86-64, NEON on ARM, as the compiler targets) and, on x86-64, AVX2 + FMA and
// AVX-512 builds, each in a library of its own (libsonar_nn_kernels_avx2,
// libsonar_nn_kernels_avx512), used only when the processor has those instructions. The
// interface is plain pointers, so no Eigen object crosses between code built for different
// instruction sets.
#pragma once

#include <cstddef>
#include <new>
#include <string>
#include <vector>

namespace sonar_nn::kernels {

/// Buffers the kernels work on are 64-byte aligned (and rows of Eq. 4's output start on a
/// multiple of kAlignFloats): the vectorised maths then splits every buffer the same way
/// whatever its address, so every thread and every run computes the same floats.
constexpr int kAlignFloats = 16;
template <typename T>
struct Aligned64 {
  using value_type = T;
  Aligned64() = default;
  template <typename U>
  Aligned64(const Aligned64<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(64))); }
  void deallocate(T* p, std::size_t) { ::operator delete(p, std::align_val_t(64)); }
  template <typename U>
  bool operator==(const Aligned64<U>&) const { return true; }
  template <typename U>
  bool operator!=(const Aligned64<U>&) const { return false; }
};
using AlignedFloats = std::vector<float, Aligned64<float>>;

/// One dense layer: `weights` column-major rows x cols, `bias` rows.
struct Layer {
  const float* weights;
  const float* bias;
  int rows, cols;
};

/// The layers after the first: hidden ones use `activation` (an nn::Activation value), the
/// last (one row) gives the output's logit.
struct Net {
  const Layer* layers;
  int count;
  int activation;
  /// Outputs within a side's dead zone of 0.5 become 0.5, the others move that much towards
  /// it; each side (above 0.5: occupied, below: free) has its own zone.
  float occupied_dead_zone;
  float occupied_logit;  ///< logit(0.5 + occupied_dead_zone): a logit in (0, it] is in the zone
  float free_dead_zone;
  float free_logit;      ///< logit(0.5 + free_dead_zone): a logit in [-it, 0] is in the zone
};

/// The first layer's pre-activation of each of n cells, in two parts: `fixed` (first_rows x n,
/// column-major: bias plus the cell's point features) and four columns of `range_part`
/// (first_rows x 4 * sonars: column k * sonars + s is slot k's weights times sonar s's
/// scaled range); `sensors` holds each cell's four sonars (4 x n).
struct FirstLayer {
  const float* fixed;
  const float* range_part;
  const int* sensors;
  int sonars;
  int rows;
};

/// Computes P(occupied) of n cells, the dead zone applied, into `probabilities`; `hidden`,
/// `scratch_a` and `scratch_b` are buffers of at least (widest layer) x n floats.
using Forward = void (*)(const FirstLayer& first, const Net& net, int n, float* hidden, float* scratch_a,
                         float* scratch_b, float* probabilities);

/// Eq. 4 of one ring's local map at the global cells under it.
struct Eq4Input {
  const float* value;      ///< the local map, n x n, cell (i, j) at j * n + i
  int n;
  double cell_m;
  double pose_x, pose_y, pose_phi;  ///< the ring's pose in the grid's frame
  float x_min, y_min, resolution;   ///< the grid, with MRPT's index formulas
  int size_x, size_y;
};

/// The cells come out by rows of the grid: row r covers `length[r]` cells from row-major
/// index `start[r]`; `evidence` holds their log-odds, each row from a multiple of
/// kAlignFloats (0: the cell stays as it is). The caller gives room for bound_rows rows of bound_columns cells (eq4Bounds).
struct Eq4Output {
  int* start;
  int* length;
  float* evidence;
  float* scratch;  ///< bound_columns floats
  int rows = 0;
};
using Eq4 = void (*)(const Eq4Input& in, Eq4Output& out);

/// The most rows and cells per row a ring's output can have.
void eq4Bounds(const Eq4Input& in, int& bound_rows, int& bound_columns);

/// Bayes' rule for one ring's evidence (Eq4Output's rows): each cell's log-odds plus its
/// evidence, clamped to +-max_log_odds, and MRPT's 8-bit cell rewritten where the evidence
/// is not 0.
struct Bayes {
  float* log_odds;         ///< the exact layer, row-major as the grid
  signed char* cells;      ///< MRPT's cells, the same order
  const int* cell_value;   ///< MRPT's cell of log-odds l: cell_value[(clamp(l, -range, range) + range) * per_unit + 0.5]
  float range, per_unit;
  float max_log_odds;
};
using Apply = void (*)(const Bayes& grid, const int* start, const int* length, int rows, const float* evidence);

/// Pose correction's match: for each candidate offset (dx[k], dy[k]), the sum over the points
/// of w times the window's bilinear value at the point moved by the offset. Coordinates are
/// window cells, the centre of the window's cell (0, 0) at (0, 0); the window is row-major,
/// wx x wy. A point whose four window cells are not all inside adds nothing.
struct MatchInput {
  const float* x;
  const float* y;
  const float* w;
  int n;
  const float* window;
  int wx, wy;
  const float* dx;
  const float* dy;
  int candidates;
};
using Match = void (*)(const MatchInput& in, double* scores);

/// The fastest kernels this CPU runs, and their name ("avx512", "avx2-fma" or "baseline").
/// SONAR_NN_KERNELS=baseline or avx2-fma in the environment caps the choice there.
struct Kernels {
  Forward forward;
  Eq4 eq4;
  Apply apply;
  Match match;
  std::string name;
};
Kernels bestKernels();

}  // namespace sonar_nn::kernels
