// The forward kernel's body, compiled once per instruction set: the including file defines
// SONAR_NN_MLP_KERNEL_NS (the namespace) and SONAR_NN_MLP_KERNEL_EXPORT.
#include <Eigen/Core>

#include "sonar_nn_mapping/mapping/mlp_kernel.h"
#include "sonar_nn_mapping/nn/mlp.h"

namespace sonar_nn::mlp_kernel::SONAR_NN_MLP_KERNEL_NS {

SONAR_NN_MLP_KERNEL_EXPORT void forward(const FirstLayer& first, const Net& net, int n, float* hidden, float* scratch_a,
                                        float* scratch_b, float* logits) {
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
  if (net.count == 0) {  // no hidden layer: the first layer was the output
    Eigen::Map<Eigen::RowVectorXf>(logits, n) = in.row(0);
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
}

}  // namespace sonar_nn::mlp_kernel::SONAR_NN_MLP_KERNEL_NS
