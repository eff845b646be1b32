#include "sonar_nn_mapping/mapping/mlp_model.h"

#include <algorithm>
#include <cmath>

namespace sonar_nn {

MlpInverseModel::MlpInverseModel(SensorNet model, const RobotConfig& robot, const LocalMapGeometry& geometry,
                                 const std::string& model_source)
    : model_(std::move(model)), robot_(robot), source_(model_source), geometry_(geometry) {
  model_.checkCompatible(robot, model_source);
  std::vector<PointFeatures> features;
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
      features.push_back(describePoint(geometry_.cellCentre(i, j), robot.sonars, model_.encoding));
      sensors_.push_back(features.back().sensors);
    }
  }
  const auto n = static_cast<Eigen::Index>(cells_.size());
  const auto& layers = model_.net.layers();
  const Mlp::Layer& first = layers.front();
  const Eigen::VectorXd inv_scale = model_.input_scale.cwiseInverse();
  // The fixed part in double, then stored in single precision.
  fixed_part_.resize(first.weights.rows(), n);
  Eigen::VectorXd raw(kFeatureCount);
  for (Eigen::Index c = 0; c < n; ++c) {
    writeFeatures(features[c], std::vector<double>(robot.sonars.size(), 0.0), raw);
    const Eigen::VectorXd scaled = (raw - model_.input_mean).cwiseProduct(inv_scale);
    fixed_part_.col(c) = (first.bias + first.weights.rightCols(kFeatureCount - 4) * scaled.tail(kFeatureCount - 4)).cast<float>();
  }
  range_weights_ = first.weights.leftCols(4).cast<float>();
  range_mean_ = model_.input_mean.head(4).cast<float>().array();
  range_inv_scale_ = inv_scale.head(4).cast<float>().array();
  for (size_t l = 1; l < layers.size(); ++l) {
    layers_f_.push_back(LayerParams<float>{layers[l].weights.cast<float>(), layers[l].bias.cast<float>()});
  }
  Eigen::Index widest = first.weights.rows();
  for (const auto& l : layers_f_) {
    kernel_layers_.push_back(kernels::Layer{l.weights.data(), l.bias.data(), static_cast<int>(l.weights.rows()),
                                               static_cast<int>(l.weights.cols())});
    widest = std::max(widest, l.weights.rows());
  }
  const kernels::Kernels best = kernels::bestKernels();
  forward_ = best.forward;
  kernel_name_ = best.name;
  range_part_.resize(first.weights.rows(), 4 * static_cast<Eigen::Index>(robot.sonars.size()));
  hidden_.resize(static_cast<size_t>(first.weights.rows()) * n);
  scratch_a_.resize(static_cast<size_t>(widest) * n);
  scratch_b_.resize(static_cast<size_t>(widest) * n);
  probabilities_.resize(n);
  // sigmoid(z) within a dead zone dz of 0.5 <=> |z| <= logit(0.5 + dz).
  auto logit = [](double dz) { return static_cast<float>(std::log((0.5 + dz) / (0.5 - dz))); };
  occupied_logit_ = logit(model_.occupiedDeadZone());
  free_logit_ = logit(model_.output_dead_zone);
}

std::shared_ptr<const InverseSensorModel> MlpInverseModel::forAnotherThread() const {
  return std::make_shared<MlpInverseModel>(model_, robot_, geometry_, source_);
}

void MlpInverseModel::fillLocalMap(const SonarRing& ring, LocalMap& out) const {
  const Eigen::Index sonars = static_cast<Eigen::Index>(ring.range_m.size());
  // The four range inputs' contribution, for every (slot, sonar).
  for (int k = 0; k < 4; ++k) {
    for (Eigen::Index s = 0; s < sonars; ++s) {
      const float scaled = (static_cast<float>(ring.range_m[s]) - range_mean_[k]) * range_inv_scale_[k];
      range_part_.col(k * sonars + s) = range_weights_.col(k) * scaled;
    }
  }
  const kernels::FirstLayer first{fixed_part_.data(), range_part_.data(), sensors_.empty() ? nullptr : sensors_.front().data(),
                                     static_cast<int>(sonars), static_cast<int>(fixed_part_.rows())};
  const kernels::Net net{kernel_layers_.data(), static_cast<int>(kernel_layers_.size()),
                         static_cast<int>(model_.net.hiddenActivation()), static_cast<float>(model_.occupiedDeadZone()),
                         occupied_logit_, static_cast<float>(model_.output_dead_zone), free_logit_};
  forward_(first, net, static_cast<int>(cells_.size()), hidden_.data(), scratch_a_.data(), scratch_b_.data(), probabilities_.data());
  out.geometry = geometry_;
  out.p_occ.assign(geometry_.count(), kFootprintPOcc);
  for (size_t c = 0; c < cells_.size(); ++c) out.p_occ[cells_[c]] = probabilities_[c];
  for (int k : uncovered_) out.p_occ[k] = 0.5f;
}

}  // namespace sonar_nn
