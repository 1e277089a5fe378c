// Fidelity studies (schemas/study.schema.json; the issue "Speed against accuracy"): validation
// (the JSON Schema, then the semantic checks, each violation with its JSON pointer) and expansion
// into variants: the reference, then each axis value (one_at_a_time) or each combination (grid),
// every variant a list of impact scenes, one per location. Scenes are named by their content hash
// (common/scene_hash.h): variants with identical scenes share them, and each distinct
// scene is run once. Shared by `talus-engine study` and talusd; engine-free.
#pragma once
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/json_schema.h"
#include "common/study_scene.h"

namespace talus::common {

class InvalidStudy : public Invalid {
 public:
  explicit InvalidStudy(std::vector<Violation> v) : Invalid("invalid study", std::move(v)) {}
};

struct StudyVariant {
  std::string id;              // "reference", "time_step_factor=0.1", grid: "time_step_factor=0.1 early_stop=true"
  std::string axis;            // "reference", the knob varied (one_at_a_time) or "grid"
  nlohmann::json value;        // the knob's value; grid: {knob: value} of every axis; reference: its settings
  std::string pointer;         // where the study names it: "/reference", "/axes/KNOB/i" or "/axes"
  nlohmann::json settings;     // {knob: value} of every knob set (the others are the base's)
  std::vector<StudyLocation> locations;
  std::vector<std::string> scenes;  // content hash of each location's scene
  bool same_as_reference = false;   // another variant with exactly the reference's scenes: no run of its own
};

struct StudyPlan {
  nlohmann::json normalized;   // the spec with every default filled in
  std::string hash;            // of the normalized spec (16 hex digits)
  std::vector<StudyVariant> variants;          // [0] is the reference
  std::map<std::string, nlohmann::json> scenes;  // every distinct scene, by hash
  std::vector<std::string> runs;               // the distinct scene hashes, in first-use order
  const StudyVariant& reference() const { return variants.front(); }
};

// Every violation: the schema's (unknown knob or field, empty axis, value out of range, duplicate
// values), then, when it accepted the spec, the semantic checks: locations (coincident, area 0,
// more asked than there are), the number of variants against max_variants (at /axes), an axis
// whose values all give the reference's scenes (at /axes/KNOB), and the engine's scene checks
// (scene_violations) on each variant's boundary locations, at the study pointer the offending
// value comes from (e.g. /axes/mean_radius/2, /base/run/duration).
std::vector<Violation> study_violations(const nlohmann::json& spec);

// Validates (throws InvalidStudy) and expands.
StudyPlan plan_study(const nlohmann::json& spec);

// The number of variants the spec asks for (reference included), without expanding it; the spec
// must have its defaults.
double study_variant_count(const nlohmann::json& normalized);

}  // namespace talus::common
