// The learned inverse sensor model: the network evaluated at every local-map cell centre.
#pragma once

#include "sonar_nn_mapping/mapping/inverse_model.h"
#include "sonar_nn_mapping/nn/sensor_net.h"

namespace sonar_nn {

class MlpInverseModel : public InverseSensorModel {
 public:
  /// Throws InputError when the model was trained for another sonar layout.
  MlpInverseModel(SensorNet model, const RobotConfig& robot, const LocalMapGeometry& geometry = {},
                  const std::string& model_source = "model");
  std::string name() const override { return "mlp"; }
  const LocalMapGeometry& geometry() const override { return geometry_; }
  /// One batched forward pass over all non-footprint cells (no allocation per call).
  void fillLocalMap(const SonarRing& ring, LocalMap& out) const override;
  const SensorNet& model() const { return model_; }

 private:
  SensorNet model_;
  LocalMapGeometry geometry_;
  std::vector<int> cells_;               ///< local-map indices evaluated (not the footprint)
  std::vector<int> uncovered_;           ///< cells no sonar looks towards: left at 0.5
  std::vector<PointFeatures> features_;  ///< their fixed point features
  // Inference runs in single precision (vectorised tanh); training stays in double.
  std::vector<LayerParams<float>> layers_f_;  ///< the network's weights in single precision
  Eigen::VectorXf mean_f_, inv_scale_f_;
  mutable Eigen::MatrixXf inputs_;
  mutable std::vector<Eigen::MatrixXf> activations_;
};

}  // namespace sonar_nn
