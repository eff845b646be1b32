// Inverse sensor models: one ring of sonar readings -> P(occupied) over the local map.
#pragma once

#include <memory>
#include <string>

#include "sonar_nn_mapping/sensor/local_map.h"

namespace sonar_nn {

/// P(occupied) given to the robot's own footprint cells: free.
constexpr double kFootprintPOcc = 0.2;

/// Sets every footprint cell of `map` to kFootprintPOcc.
inline void markFootprintFree(LocalMap& map) {
  const LocalMapGeometry& g = map.geometry;
  const int lo = (g.cells - g.footprint_cells) / 2;
  for (int j = lo; j < lo + g.footprint_cells; ++j)
    for (int i = lo; i < lo + g.footprint_cells; ++i) map.p_occ[g.index(i, j)] = kFootprintPOcc;
}

/// The interface every local-map sensor model implements; the mapper does not know which
/// one it drives.
class InverseSensorModel {
 public:
  virtual ~InverseSensorModel() = default;
  virtual std::string name() const = 0;
  virtual const LocalMapGeometry& geometry() const = 0;
  /// Fills `out` (sized to geometry()) from the ring's readings (one per sonar index).
  virtual void fillLocalMap(const SonarRing& ring, LocalMap& out) const = 0;
  /// For filling local maps on another thread at the same time: a model with buffers of its
  /// own, or nullptr (the default) when fillLocalMap keeps no state and this one can be shared.
  virtual std::shared_ptr<const InverseSensorModel> forAnotherThread() const { return nullptr; }
};

}  // namespace sonar_nn
