#include "sonar_nn_mapping/eval/local_map_quality.h"

#include <algorithm>
#include <utility>

namespace sonar_nn {

double rocAuc(const std::vector<double>& positive_scores, const std::vector<double>& negative_scores) {
  if (positive_scores.empty() || negative_scores.empty()) return 0.5;
  std::vector<std::pair<double, int>> all;
  all.reserve(positive_scores.size() + negative_scores.size());
  for (double s : positive_scores) all.emplace_back(s, 1);
  for (double s : negative_scores) all.emplace_back(s, 0);
  std::sort(all.begin(), all.end());
  double rank_sum = 0.0;
  for (size_t i = 0; i < all.size();) {
    size_t j = i;
    while (j < all.size() && all[j].first == all[i].first) ++j;
    const double mean_rank = (i + 1 + j) / 2.0;  // ranks i+1 .. j
    for (size_t k = i; k < j; ++k) rank_sum += all[k].second ? mean_rank : 0.0;
    i = j;
  }
  const double np = static_cast<double>(positive_scores.size()), nn = static_cast<double>(negative_scores.size());
  return (rank_sum - np * (np + 1) / 2.0) / (np * nn);
}

LocalMapQuality scoreLocalMaps(const InverseSensorModel& model, const std::vector<LabelledView>& views) {
  LocalMap map(model.geometry());
  std::vector<double> pos, neg;
  size_t right = 0, right_occ = 0, right_free = 0;
  for (const auto& v : views) {
    model.fillLocalMap(v.ring, map);
    for (size_t k = 0; k < v.labels.size(); ++k) {
      if (v.labels[k] == CellLabel::kUnobservable) continue;
      const double p = map.p_occ[k];
      if (v.labels[k] == CellLabel::kOccupied) {
        pos.push_back(p);
        right_occ += p > 0.5;
      } else {
        neg.push_back(p);
        right_free += p < 0.5;
      }
    }
  }
  LocalMapQuality q;
  q.cells = pos.size() + neg.size();
  right = right_occ + right_free;
  q.accuracy = q.cells ? static_cast<double>(right) / q.cells : 0.0;
  q.balanced_accuracy = 0.5 * ((pos.empty() ? 0.0 : static_cast<double>(right_occ) / pos.size()) +
                               (neg.empty() ? 0.0 : static_cast<double>(right_free) / neg.size()));
  q.auc = rocAuc(pos, neg);
  return q;
}

std::vector<HeldOutScore> scoreOnTestPlants(const std::vector<const InverseSensorModel*>& models, const RobotConfig& robot,
                                            const LocalMapGeometry& geometry, int plants, int views_per_plant) {
  // The view seed of a plant: a fixed function of its plant seed, so every model and every
  // training sees the same views.
  constexpr std::uint64_t kViewSeedFactor = 104729, kViewSeedOffset = 3;
  std::vector<HeldOutScore> scores;
  for (SurfaceMix mix : {SurfaceMix::kSmooth, SurfaceMix::kRough}) {
    std::vector<LabelledView> views;
    for (int i = 0; i < plants; ++i) {
      const std::uint64_t seed = kFirstEvaluationSeed + static_cast<std::uint64_t>(i);
      auto v = sampleViews(makeRandomPlant(seed, mix), robot, geometry, views_per_plant, seed * kViewSeedFactor + kViewSeedOffset);
      views.insert(views.end(), v.begin(), v.end());
    }
    for (const InverseSensorModel* m : models) scores.push_back(HeldOutScore{mix, m->name(), scoreLocalMaps(*m, views)});
  }
  return scores;
}

}  // namespace sonar_nn
