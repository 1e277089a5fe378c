#include "pilot_store.h"

#include <limits>

#include "pilot.h"
#include "study_outcomes.h"

namespace talus::orch {

namespace {

// The submit checked the campaign against the daemon's limits; its replanning must not refuse it.
const Limits kNoLimit{std::numeric_limits<std::size_t>::max()};

}  // namespace

std::vector<PilotStudy> pilot_studies(Store& store, const CampaignRow& campaign, const Pilot& pilot) {
  std::vector<CampaignRow> rows;
  for (const std::string& id : campaign.pilots)
    if (auto row = store.campaign(id)) rows.push_back(*row);
  std::vector<PilotStudy> out;
  for (const PilotCase& c : pilot.cases) {
    common::StudyPlan plan = common::plan_study(c.study);
    for (const CampaignRow& row : rows)
      if (row.hash == plan.hash) {
        out.push_back({row.id, std::move(plan), study_outcomes(store.study_runs(row.id))});
        break;
      }
  }
  return out;
}

std::vector<std::string> start_piloted_campaigns(Store& store) {
  std::vector<std::string> started;
  for (const std::string& id : store.reads().pilots_over()) {
    const auto row = store.campaign(id);
    if (!row) continue;
    const json spec = json::parse(row->spec);
    const Plan plan = plan_campaign(spec, kNoLimit);
    const Pilot pilot = plan_pilot(plan, spec);
    const std::vector<PilotStudy> studies = pilot_studies(store, *row, pilot);
    if (studies.size() != pilot.cases.size()) continue;  // not the pilot this campaign was submitted with
    bool finished = true;
    for (const PilotStudy& s : studies) finished = finished && s.finished();
    if (!finished) continue;
    const json choice = choose_fidelity(plan.normalized, pilot, studies);
    const Plan chosen = plan_campaign(chosen_spec(plan.normalized, choice["settings"]), kNoLimit);
    if (store.queue().start_piloted(id, chosen, choice)) started.push_back(id);
  }
  return started;
}

}  // namespace talus::orch
