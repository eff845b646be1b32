// The learned inverse sensor model: the network evaluated at every local-map cell centre.
#pragma once

#include <array>

#include "sonar_nn_mapping/mapping/inverse_model.h"
#include "sonar_nn_mapping/mapping/kernels.h"
#include "sonar_nn_mapping/nn/sensor_net.h"

namespace sonar_nn {

class MlpInverseModel : public InverseSensorModel {
 public:
  /// Throws InputError when the model was trained for another sonar layout.
  MlpInverseModel(SensorNet model, const RobotConfig& robot, const LocalMapGeometry& geometry = {},
                  const std::string& model_source = "model");
  MlpInverseModel(const MlpInverseModel&) = delete;  // kernel_layers_ points into layers_f_
  MlpInverseModel& operator=(const MlpInverseModel&) = delete;
  std::string name() const override { return "mlp"; }
  const LocalMapGeometry& geometry() const override { return geometry_; }
  /// One batched forward pass over all non-footprint cells (no allocation per call).
  void fillLocalMap(const SonarRing& ring, LocalMap& out) const override;
  const SensorNet& model() const { return model_; }
  /// The same model with buffers of its own.
  std::shared_ptr<const InverseSensorModel> forAnotherThread() const override;
  /// The forward kernel in use: "avx2-fma" or "baseline".
  const std::string& kernelName() const { return kernel_name_; }

 private:
  SensorNet model_;
  RobotConfig robot_;
  std::string source_;
  LocalMapGeometry geometry_;
  std::vector<int> cells_;                  ///< local-map indices evaluated (not the footprint)
  std::vector<int> uncovered_;              ///< cells no sonar looks towards: left at 0.5
  std::vector<std::array<int, 4>> sensors_;  ///< each evaluated cell's four sonars, in feature order
  // Inference runs in single precision (vectorised tanh); training stays in double. The
  // first layer's pre-activation is split: the part of the fixed point features (rho and the
  // angles) is computed once per cell, the part of the four ranges once per ring and sonar.
  Eigen::MatrixXf fixed_part_;                   ///< bias + weights x scaled point features, per cell
  Eigen::MatrixXf range_weights_;                ///< first layer's weights of r1..r4 (hidden x 4)
  Eigen::Array4f range_mean_, range_inv_scale_;  ///< the range features' scaling
  std::vector<LayerParams<float>> layers_f_;     ///< the layers after the first, single precision
  float occupied_logit_ = 0.0f, free_logit_ = 0.0f;  ///< logit(0.5 + each side's dead zone)
  std::vector<kernels::Layer> kernel_layers_;  ///< views of layers_f_ for the kernel
  kernels::Forward forward_ = nullptr;         ///< the forward kernel chosen for this CPU
  std::string kernel_name_;
  mutable Eigen::MatrixXf range_part_;           ///< per ring: hidden x (4 slots x sonars)
  mutable kernels::AlignedFloats hidden_, scratch_a_, scratch_b_;
  mutable kernels::AlignedFloats probabilities_;  ///< per ring: P(occupied) of each evaluated cell
};

}  // namespace sonar_nn
