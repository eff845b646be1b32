// The learned model's forward pass after its first layer, as a kernel chosen for the CPU at
// run time: the baseline build (SSE2 on x86-64, NEON on ARM, as the compiler targets), and on
// x86-64 an AVX2 + FMA build in a library of its own (libsonar_nn_mlp_avx2), used only when
// the processor has both. The interface is plain pointers, so no Eigen object crosses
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

/// `hidden`: the first layer's pre-activations, first_rows x n column-major (overwritten);
/// `scratch_a` and `scratch_b`: each at least (widest layer) x n floats; `logits`: n floats.
using Forward = void (*)(const Net& net, float* hidden, int first_rows, int n, float* scratch_a, float* scratch_b,
                         float* logits);

/// The fastest kernel this CPU runs, and its name ("avx2-fma" or "baseline").
/// SONAR_NN_MLP_KERNEL=baseline in the environment forces the baseline one.
Forward bestForward(std::string* name = nullptr);

}  // namespace sonar_nn::mlp_kernel
