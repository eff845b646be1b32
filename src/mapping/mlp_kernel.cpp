#include "sonar_nn_mapping/mapping/mlp_kernel.h"

#include <cstdlib>
#include <cstring>

#define SONAR_NN_MLP_KERNEL_NS baseline
#define SONAR_NN_MLP_KERNEL_EXPORT
#include "mlp_kernel_impl.h"

#ifdef SONAR_NN_HAVE_SIMD_KERNELS
namespace sonar_nn::mlp_kernel::avx2 {
void forward(const FirstLayer& first, const Net& net, int n, float* hidden, float* scratch_a, float* scratch_b,
             float* logits);
}
namespace sonar_nn::mlp_kernel::avx512 {
void forward(const FirstLayer& first, const Net& net, int n, float* hidden, float* scratch_a, float* scratch_b,
             float* logits);
}
#endif

namespace sonar_nn::mlp_kernel {

Forward bestForward(std::string* name) {
  const char* cap = std::getenv("SONAR_NN_MLP_KERNEL");
  const bool baseline_only = cap && std::strcmp(cap, "baseline") == 0;
  const bool no_avx512 = baseline_only || (cap && std::strcmp(cap, "avx2-fma") == 0);
#ifdef SONAR_NN_HAVE_SIMD_KERNELS
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  if (!no_avx512 && avx2 && __builtin_cpu_supports("avx512f")) {
    if (name) *name = "avx512";
    return &avx512::forward;
  }
  if (!baseline_only && avx2) {
    if (name) *name = "avx2-fma";
    return &avx2::forward;
  }
#endif
  (void)baseline_only;
  (void)no_avx512;
  if (name) *name = "baseline";
  return &baseline::forward;
}

}  // namespace sonar_nn::mlp_kernel
