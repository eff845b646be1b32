#include "sonar_nn_mapping/mapping/mlp_model.h"

namespace sonar_nn {

MlpInverseModel::MlpInverseModel(SensorNet model, const RobotConfig& robot, const LocalMapGeometry& geometry,
                                 const std::string& model_source)
    : model_(std::move(model)), geometry_(geometry) {
  model_.checkCompatible(robot, model_source);
  for (int j = 0; j < geometry_.cells; ++j) {
    for (int i = 0; i < geometry_.cells; ++i) {
      if (geometry_.isFootprint(i, j)) continue;
      cells_.push_back(geometry_.index(i, j));
      features_.push_back(describePoint(geometry_.cellCentre(i, j), robot.sonars, model_.encoding));
    }
  }
  inputs_.resize(kFeatureCount, static_cast<Eigen::Index>(cells_.size()));
  outputs_.resize(static_cast<Eigen::Index>(cells_.size()));
}

void MlpInverseModel::fillLocalMap(const SonarRing& ring, LocalMap& out) const {
  for (size_t c = 0; c < cells_.size(); ++c) writeFeatures(features_[c], ring.range_m, inputs_.col(static_cast<Eigen::Index>(c)));
  inputs_ = (inputs_.colwise() - model_.input_mean).array().colwise() / model_.input_scale.array();
  model_.net.forward(inputs_, outputs_);
  out.geometry = geometry_;
  out.p_occ.assign(geometry_.count(), kFootprintPOcc);
  for (size_t c = 0; c < cells_.size(); ++c) out.p_occ[cells_[c]] = outputs_(static_cast<Eigen::Index>(c));
}

}  // namespace sonar_nn
