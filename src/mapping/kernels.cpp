#include "sonar_nn_mapping/mapping/kernels.h"

#include <cmath>
#include <cstdlib>
#include <cstring>

#define SONAR_NN_KERNELS_NS baseline
#define SONAR_NN_KERNELS_EXPORT
#include "kernels_impl.h"

#ifdef SONAR_NN_HAVE_SIMD_KERNELS
namespace sonar_nn::kernels::avx2 {
void forward(const FirstLayer& first, const Net& net, int n, float* hidden, float* scratch_a, float* scratch_b,
             float* logits);
void eq4(const Eq4Input& in, Eq4Output& out);
void apply(const Bayes& grid, const int* start, const int* length, int rows, const float* evidence);
void match(const MatchInput& in, double* scores);
}  // namespace sonar_nn::kernels::avx2
namespace sonar_nn::kernels::avx512 {
void forward(const FirstLayer& first, const Net& net, int n, float* hidden, float* scratch_a, float* scratch_b,
             float* logits);
void eq4(const Eq4Input& in, Eq4Output& out);
void apply(const Bayes& grid, const int* start, const int* length, int rows, const float* evidence);
void match(const MatchInput& in, double* scores);
}  // namespace sonar_nn::kernels::avx512
#endif

namespace sonar_nn::kernels {

void eq4Bounds(const Eq4Input& in, int& bound_rows, int& bound_columns) {
  // The rotated local map spans at most its diagonal, plus the clipping's margin of a cell
  // each side and the rounding of both ends.
  const double reach = in.n * in.cell_m / 2.0 * std::sqrt(2.0);
  bound_rows = static_cast<int>(2.0 * reach / in.resolution) + 6;
  bound_columns = (bound_rows + kAlignFloats - 1) / kAlignFloats * kAlignFloats;
}

// The environment is read on every call: tests and benchmarks cap the choice through it.
Kernels bestKernels() {
  const char* cap = std::getenv("SONAR_NN_KERNELS");
  const bool baseline_only = cap && std::strcmp(cap, "baseline") == 0;
  const bool no_avx512 = baseline_only || (cap && std::strcmp(cap, "avx2-fma") == 0);
#ifdef SONAR_NN_HAVE_SIMD_KERNELS
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  if (!no_avx512 && avx2 && __builtin_cpu_supports("avx512f")) return Kernels{&avx512::forward, &avx512::eq4, &avx512::apply, &avx512::match, "avx512"};
  if (!baseline_only && avx2) return Kernels{&avx2::forward, &avx2::eq4, &avx2::apply, &avx2::match, "avx2-fma"};
#endif
  (void)baseline_only;
  (void)no_avx512;
  return Kernels{&baseline::forward, &baseline::eq4, &baseline::apply, &baseline::match, "baseline"};
}

}  // namespace sonar_nn::kernels
