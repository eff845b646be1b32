// The learned model's forward pass after its first layer, as a kernel chosen for the CPU at
// run time: the baseline build (SSE2 on x86-64, NEON on ARM, as the compiler targets), and on
// x86-64 AVX2 + FMA and AVX-512 builds, each in a library of its own (libsonar_nn_mlp_avx2,
// libsonar_nn_mlp_avx512), used only when the processor has those instructions. The interface is plain pointers, so no Eigen object crosses
// between code built for different instruction sets.
#pragma once

#include <string>

namespace sonar_nn::mlp_kernel {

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

/// Computes the logits of n cells into `logits`; `hidden`, `scratch_a` and `scratch_b` are
/// buffers of at least (widest layer) x n floats.
using Forward = void (*)(const FirstLayer& first, const Net& net, int n, float* hidden, float* scratch_a,
                         float* scratch_b, float* logits);

/// The fastest kernel this CPU runs, and its name ("avx512", "avx2-fma" or "baseline").
/// SONAR_NN_MLP_KERNEL=baseline or avx2-fma in the environment caps the choice there.
Forward bestForward(std::string* name = nullptr);

}  // namespace sonar_nn::mlp_kernel
