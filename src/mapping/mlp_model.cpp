#include "sonar_nn_mapping/mapping/mlp_model.h"

#include <cmath>

namespace sonar_nn {

MlpInverseModel::MlpInverseModel(SensorNet model, const RobotConfig& robot, const LocalMapGeometry& geometry,
                                 const std::string& model_source)
    : model_(std::move(model)), geometry_(geometry) {
  model_.checkCompatible(robot, model_source);
  for (int j = 0; j < geometry_.cells; ++j) {
    for (int i = 0; i < geometry_.cells; ++i) {
      if (geometry_.isFootprint(i, j)) continue;
      // Cells no sonar looks towards stay at 0.5 (the network was taught "unknown" there; not
      // asking it keeps its small errors from adding up into free space over many rings).
      if (!sonarsCover(geometry_.cellCentre(i, j), robot)) {
        uncovered_.push_back(geometry_.index(i, j));
        continue;
      }
      cells_.push_back(geometry_.index(i, j));
      features_.push_back(describePoint(geometry_.cellCentre(i, j), robot.sonars, model_.encoding));
    }
  }
  const auto n = static_cast<Eigen::Index>(cells_.size());
  inputs_.resize(kFeatureCount, n);
  for (const auto& l : model_.net.layers()) {
    layers_f_.push_back(LayerParams<float>{l.weights.cast<float>(), l.bias.cast<float>()});
    activations_.emplace_back(l.weights.rows(), n);
  }
  mean_f_ = model_.input_mean.cast<float>();
  inv_scale_f_ = model_.input_scale.cwiseInverse().cast<float>();
}

void MlpInverseModel::fillLocalMap(const SonarRing& ring, LocalMap& out) const {
  for (size_t c = 0; c < cells_.size(); ++c) {
    auto col = inputs_.col(static_cast<Eigen::Index>(c));
    writeFeatures(features_[c], ring.range_m, col);
  }
  inputs_ = (inputs_.colwise() - mean_f_).array().colwise() * inv_scale_f_.array();
  forwardLayers(layers_f_, model_.net.hiddenActivation(), inputs_, activations_);
  out.geometry = geometry_;
  out.p_occ.assign(geometry_.count(), kFootprintPOcc);
  const Eigen::MatrixXf& p = activations_.back();
  const float dz = static_cast<float>(model_.output_dead_zone);
  for (size_t c = 0; c < cells_.size(); ++c) {
    const float v = p(0, static_cast<Eigen::Index>(c));
    const float d = std::abs(v - 0.5f);
    out.p_occ[cells_[c]] = d <= dz ? 0.5f : (v > 0.5f ? v - dz : v + dz);
  }
  for (int k : uncovered_) out.p_occ[k] = 0.5f;
}

}  // namespace sonar_nn
