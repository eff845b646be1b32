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

/// A fully connected network: inputs -> hidden layers (one activation) -> one sigmoid output.
/// Batches are matrices with one column per sample.
class Mlp {
 public:
  struct Layer {
    Eigen::MatrixXd weights;  ///< outputs x inputs
    Eigen::VectorXd bias;
  };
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
