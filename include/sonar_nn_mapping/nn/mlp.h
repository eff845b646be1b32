// A small multilayer perceptron on Eigen: batched forward pass, back-propagation, Adam.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace sonar_nn {

enum class Activation { kTanh, kRelu, kSigmoid };
Activation parseActivation(const std::string& name);  ///< throws InputError
std::string activationName(Activation a);

/// One fully connected layer's parameters, in double for training or float for inference.
template <typename Scalar>
struct LayerParams {
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> weights;  ///< outputs x inputs
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> bias;
};

/// Applies an activation in place.
template <typename Matrix>
void applyActivation(Activation a, Matrix& m) {
  using Scalar = typename Matrix::Scalar;
  switch (a) {
    case Activation::kTanh:
      m = m.array().tanh();
      break;
    case Activation::kRelu:
      m = m.cwiseMax(Scalar(0));
      break;
    case Activation::kSigmoid:
      m = (Scalar(1) + (-m.array()).exp()).inverse();
      break;
  }
}

/// The forward pass, one implementation for both precisions: every layer's output goes to
/// `activations` (resized once per batch size, so no allocation afterwards); hidden layers
/// use `hidden`, the last one a sigmoid.
template <typename Scalar, typename Inputs>
void forwardLayers(const std::vector<LayerParams<Scalar>>& layers, Activation hidden, const Inputs& inputs,
                   std::vector<Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& activations) {
  activations.resize(layers.size());
  for (size_t l = 0; l < layers.size(); ++l) {
    auto& a = activations[l];
    a.resize(layers[l].weights.rows(), inputs.cols());
    if (l == 0) a.noalias() = layers[l].weights * inputs;
    else a.noalias() = layers[l].weights * activations[l - 1];
    a.colwise() += layers[l].bias;
    applyActivation(l + 1 == layers.size() ? Activation::kSigmoid : hidden, a);
  }
}

/// A fully connected network: inputs -> hidden layers (one activation) -> one sigmoid output.
/// Batches are matrices with one column per sample.
class Mlp {
 public:
  using Layer = LayerParams<double>;
  struct Gradients {
    std::vector<Eigen::MatrixXd> weights;
    std::vector<Eigen::VectorXd> bias;
  };

  Mlp() = default;
  /// `sizes` = {inputs, hidden..., 1}. Weights are initialised from `seed`: Glorot-uniform
  /// for tanh and sigmoid layers, He-uniform for ReLU; biases zero.
  Mlp(const std::vector<int>& sizes, Activation hidden, std::uint64_t seed);

  /// P(output) for each column of `inputs`, written into `out` (size = columns). Reuses
  /// internal buffers: no allocation once a batch size has been seen.
  void forward(const Eigen::Ref<const Eigen::MatrixXd>& inputs, Eigen::Ref<Eigen::RowVectorXd> out) const;

  /// Weighted binary cross-entropy of the batch (sum w * bce / sum w) plus
  /// weight_decay / 2 * |W|^2, and its gradient in `grad`.
  double lossAndGradient(const Eigen::Ref<const Eigen::MatrixXd>& inputs, const Eigen::Ref<const Eigen::RowVectorXd>& target,
                         const Eigen::Ref<const Eigen::RowVectorXd>& weight, double weight_decay, Gradients& grad) const;

  /// The same loss without the gradient.
  double loss(const Eigen::Ref<const Eigen::MatrixXd>& inputs, const Eigen::Ref<const Eigen::RowVectorXd>& target,
              const Eigen::Ref<const Eigen::RowVectorXd>& weight) const;

  std::vector<int> sizes() const;
  int inputSize() const { return layers_.empty() ? 0 : static_cast<int>(layers_.front().weights.cols()); }
  Activation hiddenActivation() const { return hidden_; }
  std::vector<Layer>& layers() { return layers_; }
  const std::vector<Layer>& layers() const { return layers_; }
  void setLayers(std::vector<Layer> layers, Activation hidden);

 private:
  void forwardInternal(const Eigen::Ref<const Eigen::MatrixXd>& inputs) const;

  std::vector<Layer> layers_;
  Activation hidden_ = Activation::kTanh;
  mutable std::vector<Eigen::MatrixXd> activations_;  ///< per layer output, reused
};

/// Adam (Kingma & Ba) over an Mlp's parameters.
class AdamOptimizer {
 public:
  AdamOptimizer(const Mlp& net, double learning_rate, double beta1 = 0.9, double beta2 = 0.999, double epsilon = 1e-8);
  void step(Mlp& net, const Mlp::Gradients& grad);

 private:
  double lr_, beta1_, beta2_, eps_;
  long long t_ = 0;
  Mlp::Gradients m_, v_;
};

}  // namespace sonar_nn
