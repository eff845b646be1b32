// Built-in plants after the seed paper's experiments, and random plants for training/testing.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sonar_nn_mapping/world/plant.h"

namespace sonar_nn {

struct PresetInfo {
  std::string name;
  std::string summary;  ///< one line for `sonar_nn plant --list`
};

/// The presets, in a stable order: plant1, plant2, plant3, corridor1, corridor2.
std::vector<PresetInfo> listPresets();

/// Builds a preset by name. Throws InputError for an unknown name (listing the known ones).
Plant makePreset(const std::string& name);

enum class SurfaceMix { kSmooth, kRough, kMixed };

/// Parses "smooth", "rough" or "mixed"; throws InputError naming `where`.
SurfaceMix parseSurfaceMix(const std::string& text, const std::string& where);
std::string surfaceMixName(SurfaceMix mix);

/// Random-plant seeds below this are for training and tuning; from it up, for evaluation only.
inline constexpr std::uint64_t kFirstEvaluationSeed = 1000;

/// A random indoor plant: two to six rectangular rooms on a jittered grid, joined by
/// doorways (and sometimes merged into larger non-rectangular rooms), with a few cylinders
/// and boxes kept clear of walls and doors. Deterministic per seed; always closed and
/// connected, with the start pose in the first room. Seeds 0-999 are for training and
/// tuning, seeds from 1000 up for evaluation only.
Plant makeRandomPlant(std::uint64_t seed, SurfaceMix mix);

/// The radii of the random plants' cylinders.
inline constexpr double kRandomCylinderMinRadius_m = 0.1, kRandomCylinderMaxRadius_m = 0.3;

/// Merges collinear walls that touch or overlap and share a surface into single walls,
/// so that only true junctions remain between walls.
std::vector<Wall> mergeCollinearWalls(const std::vector<Wall>& walls);

}  // namespace sonar_nn
