// A scene file (schemas/scene.schema.json) as the engine's types: validated by the shared
// rules (common/scene_rules.h), then mapped to an ImpactSpec; what the scene leaves out keeps
// the engine's defaults.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/json_schema.h"
#include "scenes/impact.h"
#include "scenes/triaxial.h"

namespace talus::app {

using common::Violation;

// Thrown by parse_scene with every violation found.
class InvalidScene : public common::Invalid {
 public:
  explicit InvalidScene(std::vector<Violation> violations) : Invalid("invalid scene", std::move(violations)) {}
};

enum class SceneKind { impact, deposition, collision, triaxial };
const char* kind_name(SceneKind kind);

struct Scene {
  SceneKind kind = SceneKind::impact;
  std::string name;
  ImpactSpec spec;  // medium, deposition (thickness, ...), contact, boulder, run, fidelity
  TriaxialSpec triaxial;  // kind triaxial: its medium, contact, step and threads are spec's
};

// Validates (throws InvalidScene listing every violation) and maps to the engine's types.
Scene parse_scene(const nlohmann::json& scene);

}  // namespace talus::app
