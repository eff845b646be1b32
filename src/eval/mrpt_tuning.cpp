#include "sonar_nn_mapping/eval/mrpt_tuning.h"

#include <algorithm>
#include <memory>

#include "sonar_nn_mapping/eval/model_comparison.h"

namespace sonar_nn {

std::vector<MrptTuningResult> tuneMrptInsertion(const std::vector<MrptTuningScenario>& scenarios, const RobotConfig& robot,
                                                const std::function<void(size_t, size_t)>& progress) {
  const std::vector<float> occupancy{0.55f, 0.65f, 0.8f, 0.95f};
  const std::vector<float> freeness{0.0f, 0.52f, 0.55f, 0.6f, 0.7f};
  const std::vector<float> max_distance_m{2.0f, 3.5f, 6.0f};
  const size_t total = occupancy.size() * freeness.size() * max_distance_m.size() * 2;
  std::vector<MrptTuningResult> results;
  for (float occ : occupancy) {
    for (float fre : freeness) {
      for (float dist : max_distance_m) {
        for (bool invalid_free : {true, false}) {
          MrptTuningResult r;
          r.options.maxOccupancyUpdateCertainty = occ;
          r.options.maxFreenessUpdateCertainty = fre;
          r.options.maxDistanceInsertion = dist;
          r.options.considerInvalidRangesAsFreeSpace = invalid_free;
          for (const auto& s : scenarios) {
            const ModelRun run = mapAndScoreWith(*s.observations, std::make_shared<MrptStockInserter>(robot, r.options, "mrpt-tuned"),
                                                 robot, *s.truth, *s.path);
            r.balanced += run.score.balanced_accuracy / scenarios.size();
            r.false_free += run.score.false_free_rate / scenarios.size();
          }
          results.push_back(r);
        }
      }
    }
    if (progress) progress(results.size(), total);
  }
  std::stable_sort(results.begin(), results.end(), [](const MrptTuningResult& a, const MrptTuningResult& b) {
    return a.balanced != b.balanced ? a.balanced > b.balanced : a.false_free < b.false_free;
  });
  return results;
}

}  // namespace sonar_nn
