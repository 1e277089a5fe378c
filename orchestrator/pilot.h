// Automatic fidelity (campaign spec fidelity.mode "auto"; README "Automatic fidelity"): the
// pilot a campaign runs before its jobs, and the choice of its fidelity from the pilot's answer.
//
// The pilot is one fidelity study (common/study.h, design grid) per bounding case of the grid
// (the smallest and the largest R_b on the thinnest and the thickest layer), on the first
// `auto.locations` of the campaign's locations in space-filling order, over the candidates of
// every knob the spec does not pin (a knob written in its `fidelity` is pinned). The reference
// of each study is the finest candidate of each knob. A candidate is accepted when, on every
// pilot case, all its runs are done, its mean max F_boul is within `auto.tolerance` of the
// reference's (relative error of the mean over the locations: what a cell is judged by) and its
// case verdict is the reference's at every alpha_cri of [auto.alpha_min, criteria.alpha_max]
// (below alpha_min, 0.05 by default, a verdict turns on a window force of exactly zero); the campaign
// runs at the accepted candidate of least particle-steps over the pilot, the reference when no
// other is accepted (or when the reference itself did not finish: said in the reason). A pilot
// location where the reference run left the model's validity (outside_validity) is outside the
// model at any fidelity: it is compared nowhere, and a pilot case with no other location gives
// no evidence (`pilot_cases` says which).
// Engine-free and without I/O: the store keeps the pilot (queue.h) and the choice.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "campaign.h"
#include "records.h"
#include "common/study.h"
#include "common/study_errors.h"

namespace talus::orch {

// The knobs mode auto tunes, in report order: time_step_factor, domain.
const std::vector<std::string>& tuned_knobs();

// Whether the normalized spec asks for automatic fidelity.
bool auto_fidelity(const json& normalized);

struct PilotCase {
  double radius_rm = 0, thickness_rm = 0;
  json study;  // the study spec (schemas/study.schema.json)
};

struct Pilot {
  std::vector<std::string> tuned;  // knobs with more than one candidate, not pinned
  json pinned;                     // {knob: value} the spec writes
  std::vector<PilotCase> cases;
};

// The pilot of an auto campaign: `plan` its plan, `spec` the spec as submitted (which knobs it
// pins).
Pilot plan_pilot(const Plan& plan, const json& spec);

// What makes an auto campaign's pilot impossible, at the campaign's pointers: nothing to tune
// (every knob pinned or with one candidate), more pilot locations than the campaign has, fixed
// against auto on a 3D box that is not square, and the pilot studies' own violations.
// Empty for a campaign at fixed fidelity.
std::vector<Violation> pilot_violations(const Plan& plan, const json& spec);

// One pilot study as the store holds it: its id, plan and the outcomes of its runs so far.
struct PilotStudy {
  std::string id;
  common::StudyPlan plan;
  common::Outcomes outcomes;
  bool finished() const { return outcomes.size() == plan.runs.size(); }
};

// The choice from finished pilot studies (pilot_cases' order):
//   {"mode": "auto", "basis": "pilot" | "reference", "candidate": variant id, "settings":
//    {knob: campaign value}, "pinned", "tuned", "tolerance", "alpha_range" ([alpha_min, alpha_max]: where
//    verdicts are compared), "reason", "pilot_cases": [{"study",
//    "radius_rm", "thickness_rm", "locations" (compared), "outside_validity" (left out), "used"}],
//    "candidates": [{"id", "settings", "accepted", "reasons": [...], "particle_steps",
//                    "cost_ratio" (to the reference), "cases": [{"study", "radius_rm",
//                    "thickness_rm", "status", "max_f_boul_error", "verdicts_agree",
//                    "disagree_alphas" (every alpha_cri of [0, alpha_max] whose case verdict
//                    differs), "particle_steps"}]}]}
json choose_fidelity(const json& normalized, const Pilot& pilot, const std::vector<PilotStudy>& studies);

// The settings of the pilot's reference (the finest candidates), as the choice's `settings` are.
json reference_settings(const json& normalized, const Pilot& pilot);

// The normalized spec at fixed fidelity with the chosen settings in its knobs: the spec the jobs
// are expanded from (the campaign keeps the spec it was submitted with).
json chosen_spec(const json& normalized, const json& settings);

// The spec a campaign's jobs run at: chosen_spec of its choice once made (mode auto), else its
// normalized spec. What the cost model prices the campaign's remaining jobs at (their time step).
json jobs_spec(const CampaignRow& c);

}  // namespace talus::orch
