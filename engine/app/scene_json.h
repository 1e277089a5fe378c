// Scene files and worker messages as JSON: validation against the compiled-in schemas of
// schemas/ (valijson), the semantic checks a schema cannot express, the scene -> ImpactSpec
// mapping with the engine's defaults, and results -> JSON / CSV.
#pragma once
#include <nlohmann/json.hpp>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "scenes/impact.h"

namespace talus::app {

// One reason a document is refused: where (a JSON pointer into the document, "" for the whole
// document) and why.
struct Violation {
  std::string pointer;
  std::string message;
};

// "pointer: message; pointer: message ..."
std::string violations_text(const std::vector<Violation>& violations);
// [{"pointer": ..., "message": ...}, ...]
nlohmann::json violations_json(const std::vector<Violation>& violations);

// Thrown by parse_scene with every violation found.
class InvalidScene : public std::invalid_argument {
 public:
  explicit InvalidScene(std::vector<Violation> violations);
  const std::vector<Violation>& violations() const { return violations_; }

 private:
  std::vector<Violation> violations_;
};

// A JSON Schema (draft-07) compiled once; validate() reports every violation, with the pointer of
// the offending field (unknown properties each by their own pointer) and a readable reason.
class JsonSchema {
 public:
  explicit JsonSchema(const std::string& text);
  ~JsonSchema();
  JsonSchema(const JsonSchema&) = delete;
  JsonSchema& operator=(const JsonSchema&) = delete;

  std::vector<Violation> validate(const nlohmann::json& document) const;
  const nlohmann::json& document() const { return schema_json_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  nlohmann::json schema_json_;
};

// The compiled-in schemas (the text of schemas/scene.schema.json and schemas/messages/*).
const JsonSchema& scene_schema();
const std::string& scene_schema_text();
// nullptr for an unknown message type.
const JsonSchema* message_schema(const std::string& type);

enum class SceneKind { impact, deposition, collision };
const char* kind_name(SceneKind kind);

struct Scene {
  SceneKind kind = SceneKind::impact;
  std::string name;
  ImpactSpec spec;  // medium, deposition (thickness, ...), contact, boulder, run, fidelity
};

// Scenes whose sample would hold more grains than this are refused ("absurd").
constexpr double kMaxGrains = 2e6;

// Estimated grain count of a layer: 3D 0.6 L W H / (4/3 pi E[r^3]), 2D 0.8 L H / (pi E[r^2]).
double estimated_grains(const Medium& medium, double thickness);

// Every violation of the scene: the schema's, then the semantic checks (on the fields the
// schema accepted). Empty when the scene is valid.
std::vector<Violation> scene_violations(const nlohmann::json& scene);

// Validates (throws InvalidScene listing every violation) and maps to the engine's types; what the
// scene leaves out keeps the engine's defaults.
Scene parse_scene(const nlohmann::json& scene);

// --- results ---------------------------------------------------------------------------------

nlohmann::json metrics_json(const ImpactMetrics& metrics);
nlohmann::json sample_json(const Sample& sample, bool reused);
// dt, time_step_factor, simulated, wall, particle_steps_per_s, steps, grains, length, width,
// early_stopped, early_stop_rule, auto_domain, sample {...}.
nlohmann::json run_info_json(const ImpactResult& result);
// {"columns": [...], "rows": [[...], ...]}; non-finite values become null.
nlohmann::json series_json(const Series& series);
// A header line of the column names, then one line per row (%.10g; nan/inf as written by printf).
std::string series_csv(const Series& series);
nlohmann::json collision_json(const CollisionResult& collision);

}  // namespace talus::app
