#include "sonar_nn_mapping/nn/mlp.h"

#include <cmath>
#include <random>

#include "sonar_nn_mapping/common/error.h"

namespace sonar_nn {
namespace {

// Derivative from the activation's output value.
Eigen::ArrayXXd activationSlope(Activation a, const Eigen::MatrixXd& out) {
  switch (a) {
    case Activation::kTanh:
      return 1.0 - out.array().square();
    case Activation::kRelu:
      return (out.array() > 0.0).cast<double>();
    case Activation::kSigmoid:
      return out.array() * (1.0 - out.array());
  }
  return Eigen::ArrayXXd();
}

Mlp::Gradients zerosLike(const Mlp& net) {
  Mlp::Gradients g;
  for (const auto& l : net.layers()) {
    g.weights.push_back(Eigen::MatrixXd::Zero(l.weights.rows(), l.weights.cols()));
    g.bias.push_back(Eigen::VectorXd::Zero(l.bias.size()));
  }
  return g;
}

double bce(double p, double t) {
  constexpr double kEps = 1e-12;
  return -(t * std::log(std::max(p, kEps)) + (1.0 - t) * std::log(std::max(1.0 - p, kEps)));
}

}  // namespace

Activation parseActivation(const std::string& name) {
  if (name == "tanh") return Activation::kTanh;
  if (name == "relu") return Activation::kRelu;
  if (name == "sigmoid") return Activation::kSigmoid;
  throw InputError("unknown activation '" + name + "' (known: tanh, relu, sigmoid)");
}

std::string activationName(Activation a) {
  switch (a) {
    case Activation::kTanh: return "tanh";
    case Activation::kRelu: return "relu";
    case Activation::kSigmoid: return "sigmoid";
  }
  return "tanh";
}

Mlp::Mlp(const std::vector<int>& sizes, Activation hidden, std::uint64_t seed) : hidden_(hidden) {
  std::mt19937_64 rng(seed);
  for (size_t l = 0; l + 1 < sizes.size(); ++l) {
    const int in = sizes[l], out = sizes[l + 1];
    const bool last = l + 2 == sizes.size();
    const Activation act = last ? Activation::kSigmoid : hidden;
    const double limit = act == Activation::kRelu ? std::sqrt(6.0 / in) : std::sqrt(6.0 / (in + out));
    std::uniform_real_distribution<double> u(-limit, limit);
    Layer layer{Eigen::MatrixXd(out, in), Eigen::VectorXd::Zero(out)};
    for (int r = 0; r < out; ++r)
      for (int c = 0; c < in; ++c) layer.weights(r, c) = u(rng);
    layers_.push_back(std::move(layer));
  }
}

void Mlp::setLayers(std::vector<Layer> layers, Activation hidden) {
  layers_ = std::move(layers);
  hidden_ = hidden;
  activations_.clear();
}

std::vector<int> Mlp::sizes() const {
  std::vector<int> s;
  if (layers_.empty()) return s;
  s.push_back(static_cast<int>(layers_.front().weights.cols()));
  for (const auto& l : layers_) s.push_back(static_cast<int>(l.weights.rows()));
  return s;
}

void Mlp::forwardInternal(const Eigen::Ref<const Eigen::MatrixXd>& inputs) const {
  forwardLayers(layers_, hidden_, inputs, activations_);
}

void Mlp::forward(const Eigen::Ref<const Eigen::MatrixXd>& inputs, Eigen::Ref<Eigen::RowVectorXd> out) const {
  forwardInternal(inputs);
  out = activations_.back().row(0);
}

double Mlp::loss(const Eigen::Ref<const Eigen::MatrixXd>& inputs, const Eigen::Ref<const Eigen::RowVectorXd>& target,
                 const Eigen::Ref<const Eigen::RowVectorXd>& weight) const {
  forwardInternal(inputs);
  const Eigen::MatrixXd& p = activations_.back();
  double sum = 0.0;
  for (Eigen::Index i = 0; i < p.cols(); ++i) sum += weight(i) * bce(p(0, i), target(i));
  return sum / weight.sum();
}

double Mlp::lossAndGradient(const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                            const Eigen::Ref<const Eigen::RowVectorXd>& target,
                            const Eigen::Ref<const Eigen::RowVectorXd>& weight, double weight_decay,
                            Gradients& grad) const {
  forwardInternal(inputs);
  const double total_weight = weight.sum();
  const Eigen::MatrixXd& p = activations_.back();
  double sum = 0.0;
  for (Eigen::Index i = 0; i < p.cols(); ++i) sum += weight(i) * bce(p(0, i), target(i));
  double decay = 0.0;
  for (const auto& l : layers_) decay += 0.5 * weight_decay * l.weights.squaredNorm();

  if (grad.weights.size() != layers_.size()) grad = zerosLike(*this);
  // Sigmoid output with cross-entropy: dL/dz = w (p - t) / sum w.
  Eigen::MatrixXd delta = ((p.row(0) - target).array() * weight.array() / total_weight).matrix();
  for (size_t l = layers_.size(); l-- > 0;) {
    const Eigen::MatrixXd& below = l == 0 ? Eigen::MatrixXd(inputs) : activations_[l - 1];
    grad.weights[l].noalias() = delta * below.transpose();
    grad.weights[l] += weight_decay * layers_[l].weights;
    grad.bias[l] = delta.rowwise().sum();
    if (l > 0) {
      Eigen::MatrixXd back = layers_[l].weights.transpose() * delta;
      delta = (back.array() * activationSlope(hidden_, activations_[l - 1])).matrix();
    }
  }
  return sum / total_weight + decay;
}

AdamOptimizer::AdamOptimizer(const Mlp& net, double learning_rate, double beta1, double beta2, double epsilon)
    : lr_(learning_rate), beta1_(beta1), beta2_(beta2), eps_(epsilon), m_(zerosLike(net)), v_(zerosLike(net)) {}

void AdamOptimizer::step(Mlp& net, const Mlp::Gradients& grad) {
  ++t_;
  const double c1 = 1.0 - std::pow(beta1_, static_cast<double>(t_));
  const double c2 = 1.0 - std::pow(beta2_, static_cast<double>(t_));
  auto& layers = net.layers();
  for (size_t l = 0; l < layers.size(); ++l) {
    m_.weights[l] = beta1_ * m_.weights[l] + (1 - beta1_) * grad.weights[l];
    v_.weights[l] = beta2_ * v_.weights[l] + (1 - beta2_) * grad.weights[l].cwiseAbs2();
    layers[l].weights.array() -= lr_ * (m_.weights[l].array() / c1) / ((v_.weights[l].array() / c2).sqrt() + eps_);
    m_.bias[l] = beta1_ * m_.bias[l] + (1 - beta1_) * grad.bias[l];
    v_.bias[l] = beta2_ * v_.bias[l] + (1 - beta2_) * grad.bias[l].cwiseAbs2();
    layers[l].bias.array() -= lr_ * (m_.bias[l].array() / c1) / ((v_.bias[l].array() / c2).sqrt() + eps_);
  }
}

}  // namespace sonar_nn
