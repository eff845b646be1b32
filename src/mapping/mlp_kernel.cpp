#include "sonar_nn_mapping/mapping/mlp_kernel.h"

#include <cstdlib>
#include <cstring>

#define SONAR_NN_MLP_KERNEL_NS baseline
#define SONAR_NN_MLP_KERNEL_EXPORT
#include "mlp_kernel_impl.h"

#ifdef SONAR_NN_HAVE_AVX2_KERNEL
namespace sonar_nn::mlp_kernel::avx2 {
void forward(const Net& net, float* hidden, int first_rows, int n, float* scratch_a, float* scratch_b, float* logits);
}
#endif

namespace sonar_nn::mlp_kernel {

Forward bestForward(std::string* name) {
  const char* forced = std::getenv("SONAR_NN_MLP_KERNEL");
  const bool baseline_only = forced && std::strcmp(forced, "baseline") == 0;
#ifdef SONAR_NN_HAVE_AVX2_KERNEL
  if (!baseline_only && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
    if (name) *name = "avx2-fma";
    return &avx2::forward;
  }
#endif
  (void)baseline_only;
  if (name) *name = "baseline";
  return &baseline::forward;
}

}  // namespace sonar_nn::mlp_kernel
