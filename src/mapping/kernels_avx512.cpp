// The forward kernel built for AVX-512 (F, with AVX2 and FMA): like kernels_avx2.cpp, the
// whole of its own library, built with these instructions and hidden visibility.
#define SONAR_NN_KERNELS_NS avx512
#define SONAR_NN_KERNELS_EXPORT __attribute__((visibility("default")))
#include "kernels_impl.h"
