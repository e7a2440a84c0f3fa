#include "beat_activation_model.hpp"

#include <algorithm>
#include <cmath>

namespace d2m {

RhythmModel beat_activation_structure(const std::vector<int>& meters, int cells) {
  std::vector<RhythmModel::Meter> ms;
  for (int beats : meters) {
    RhythmModel::Meter m{beats, std::vector<int>(static_cast<size_t>(beats), 1)};
    m.kinds[0] = 0;
    ms.push_back(m);
  }
  RhythmModel::Component unit{};
  unit.weight = 1;
  for (int i = 0, k = 0; i < RhythmModel::kDim; ++i)
    for (int j = i; j < RhythmModel::kDim; ++j, ++k) unit.cov[k] = i == j ? 1.0f : 0.0f;
  return RhythmModel(cells, 1, ms, std::vector<RhythmModel::Component>(static_cast<size_t>(2 * cells), unit));
}

const RhythmModel& builtin_activation_structure() {
  static const RhythmModel m = beat_activation_structure();
  return m;
}

void activation_log_likelihoods(const float* p, int cells, float* out) {
  // Floored, so that a network sure of a silence still lets the path through a beat at a cost.
  constexpr float kFloor = 1e-6f;
  const float none = std::log(std::max(kFloor, p[0]) / static_cast<float>(cells - 1));
  std::fill(out, out + 2 * cells, none);
  out[0] = std::log(std::max(kFloor, p[2]));
  out[cells] = std::log(std::max(kFloor, p[1]));
}

}  // namespace d2m
