// Campaign specs (SERVICE.md "Campaign spec", schemas/campaign.schema.json): validation (the
// JSON Schema through valijson, then semantic checks, each violation with its JSON pointer),
// normalization (every default filled in), and expansion into cases and jobs whose scenes are
// those of schemas/scene.schema.json.
#pragma once
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/json_schema.h"

namespace talus::orch {

using common::Violation;
using nlohmann::json;

// What a campaigns row holds: a diagram campaign (POST /v1/campaigns), a calibration (POST
// /v1/campaigns with "kind": "calibration", calibration.h: triaxial tests of a contact law) or a
// fidelity study (POST /v1/studies, common/study.h), whose jobs are its distinct runs.
inline constexpr const char* kKindCampaign = "campaign";
inline constexpr const char* kKindCalibration = "calibration";
inline constexpr const char* kKindStudy = "study";

struct Limits {
  std::size_t max_jobs = 20000;  // jobs of one campaign at most (cases x locations)
};

class InvalidCampaign : public common::Invalid {
 public:
  explicit InvalidCampaign(std::vector<Violation> v) : Invalid("invalid campaign", std::move(v)) {}
};

struct CaseSpec {
  int index = 0;           // row-major: radius outer, thickness inner (the order of the lists)
  double radius_rm = 0;    // R_b / R_m
  double thickness_rm = 0; // H / R_m
  std::string sample;      // key of the sample the case runs on
};

struct LocationSpec {
  int index = 0;  // 3D: iy * a + ix
  double x = 0, y = 0;
  int rank = 0;   // the order a case claims its locations in: index, or space-filling when adaptive
};

struct Plan {
  std::string kind = kKindCampaign;  // or kKindCalibration (calibration.h says how it maps on cases and jobs)
  json normalized;
  std::string hash;    // of the normalized spec (16 hex digits)
  int dimension = 3;
  std::vector<CaseSpec> cases;
  std::vector<LocationSpec> locations;
  std::size_t jobs() const { return cases.size() * locations.size(); }
};

// Every violation: schema first, then (when the schema accepted the spec) the semantic checks,
// including the engine's own scene checks on the expanded scenes, mapped back to the campaign's
// pointers (e.g. /grid/thickness_rm/2).
std::vector<Violation> campaign_violations(const json& spec, const Limits& limits);

// Validates (throws InvalidCampaign) and expands.
Plan plan_campaign(const json& spec, const Limits& limits);

// The campaign's fidelity as scenes (and a study's base) take it: the knobs, without `mode` and
// `auto` (how the knobs are set, not knobs).
json scene_fidelity(const json& fidelity);

// The impact scene of one job (schemas/scene.schema.json); the campaign's `deposition` is passed
// on when not empty. A calibration's job: its triaxial scene (calibration.h calibration_scene).
json job_scene(const Plan& plan, const CaseSpec& c, const LocationSpec& l);

// The key of the sample a scene runs on: "s" + the hash of its dimension, medium (box, law, seed;
// its thickness_rm, and its width in 2D, left out), thickness and deposition options (the scene's
// `deposition`). The deposition enters the hash only when, with the scene schema's defaults
// filled in, it differs from the defaults: {} and {"method": "cut"} are one sample, and the keys
// of campaigns without deposition options are those they always had. Jobs on one key share a
// sample, which the workers keep between jobs.
std::string sample_key(int dimension, const json& medium, double thickness_rm, const json& deposition);

}  // namespace talus::orch
