#include "fidelity_view.h"

#include "campaign.h"
#include "views.h"

namespace talus::api {

namespace {

// The knobs the jobs run at: the spec's fixed knobs with the choice's settings over them.
json settings_run(const orch::CampaignRow& c) {
  json s = orch::scene_fidelity(c.normalized["fidelity"]);
  if (c.fidelity.is_object())
    for (const auto& [knob, value] : c.fidelity["settings"].items()) s[knob] = value;
  return s;
}

std::string fidelity_state(const orch::CampaignRow& c) {
  if (!orch::auto_fidelity(c.normalized)) return "fixed";
  if (c.fidelity.is_object()) return "chosen";
  return c.cancelled ? "cancelled" : "piloting";
}

}  // namespace

json fidelity_brief(const orch::CampaignRow& c) {
  const std::string state = fidelity_state(c);
  return {{"mode", orch::auto_fidelity(c.normalized) ? "auto" : "fixed"},
          {"state", state},
          {"settings", state == "fixed" || state == "chosen" ? settings_run(c) : json(nullptr)}};
}

json fidelity_json(const orch::CampaignRow& c, const std::vector<orch::CampaignRow>& pilots) {
  json j = fidelity_brief(c);
  j["campaign"] = c.id;
  if (j["mode"] == "fixed") return j;
  json studies = json::array();
  for (const orch::CampaignRow& s : pilots)
    studies.push_back({{"study", s.id},
                       {"radius_rm", s.normalized["base"]["boulder_radius_rm"]},
                       {"thickness_rm", s.normalized["base"]["thickness_rm"]},
                       {"state", s.state()},
                       {"progress", progress_json(s.counts)},
                       {"link", "/v1/studies/" + s.id}});
  j["pilot"] = studies;
  j["auto"] = c.normalized["fidelity"]["auto"];
  if (c.fidelity.is_object()) {
    for (const char* k : {"basis", "candidate", "reason", "tolerance", "alpha_range", "pinned", "tuned", "pilot_cases", "candidates"})
      j[k] = c.fidelity.value(k, json(nullptr));
  } else {
    j["reason"] = c.cancelled ? "cancelled before its pilot was over" : "the pilot studies are running";
  }
  return j;
}

json pilot_cost_json(const json& normalized, const orch::Pilot& pilot,
                     const std::vector<std::pair<std::string, common::StudyPlan>>& studies) {
  double runs = 0;
  json cases = json::array();
  for (std::size_t i = 0; i < pilot.cases.size() && i < studies.size(); ++i) {
    const orch::PilotCase& pc = pilot.cases[i];
    const common::StudyPlan& plan = studies[i].second;
    runs += double(plan.runs.size());
    cases.push_back({{"radius_rm", pc.radius_rm}, {"thickness_rm", pc.thickness_rm}, {"runs", plan.runs.size()},
                     {"variants", plan.variants.size()}});
  }
  return {{"mode", "auto"},
          {"tuned", pilot.tuned},
          {"pinned", pilot.pinned},
          {"auto", normalized["fidelity"]["auto"]},
          {"pilot", {{"cases", cases}, {"runs", runs}}},
          {"prediction", "the jobs at the pilot's reference (the finest candidates): an upper bound; the pilot's runs "
                         "come on top, and a cheaper choice lowers it"}};
}

}  // namespace talus::api
