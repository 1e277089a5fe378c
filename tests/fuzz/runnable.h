// What talusd plans must run: a scene of a planned campaign or study goes to a worker, whose
// parser (engine/app/scene.h) must accept it; an InvalidScene there is a failure (talusd would
// accept work that every worker refuses). The planners check only the scenes that bound a plan,
// so the targets check others too, a few spread over the plan.
#pragma once
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>

namespace talus::fuzz {

// Scenes of one plan checked at most (each costs a scene validation).
inline constexpr std::size_t kScenesChecked = 12;

// Indices of at most kScenesChecked items spread over [0, n), the first and the last included.
template <class F>
void spread(std::size_t n, F&& visit) {
  if (n <= kScenesChecked) {
    for (std::size_t i = 0; i < n; ++i) visit(i);
    return;
  }
  for (std::size_t k = 0; k < kScenesChecked; ++k) visit(k * (n - 1) / (kScenesChecked - 1));
}

// `what` names the scene in the failure ("job 3 of the campaign").
void require_runnable(const nlohmann::json& scene, const std::string& what);

}  // namespace talus::fuzz
