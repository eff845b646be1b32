// The forward kernel built for AVX2 + FMA. This file is the whole of its library, built with
// -mavx2 -mfma and hidden visibility: its inline functions (Eigen's among them) stay inside
// it, so no code for these instructions can be picked up by the rest of the package.
#define SONAR_NN_KERNELS_NS avx2
#define SONAR_NN_KERNELS_EXPORT __attribute__((visibility("default")))
#include "kernels_impl.h"
