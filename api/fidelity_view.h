// What a campaign runs at (GET /v1/campaigns/{id}/fidelity, and the `fidelity` of its row): the
// fixed knobs, or in mode auto (orchestrator/pilot.h) the pilot studies while they run, then the
// choice with its evidence: every candidate with its cost and its error on each pilot case.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "common/study.h"
#include "pilot.h"
#include "records.h"

namespace talus::api {

using nlohmann::json;

// {"campaign", "mode", "state": fixed | piloting | chosen | cancelled, "settings" (the knobs the
// jobs run at; null while piloting), "pilot": [{"study", "radius_rm", "thickness_rm", "state",
// "progress", "link"}], then the choice's basis, candidate, reason, tolerance, pinned, tuned and
// candidates}. `pilots`: the rows of c.pilots.
json fidelity_json(const orch::CampaignRow& c, const std::vector<orch::CampaignRow>& pilots);

// The campaign row's summary: mode, state and settings.
json fidelity_brief(const orch::CampaignRow& c);

// A dry run in mode auto: the pilot (its cases, tuned and pinned knobs, runs) and what the
// prediction is at; `studies` are the pilot cases' studies (verbatim spec and plan), in order.
json pilot_cost_json(const json& normalized, const orch::Pilot& pilot,
                     const std::vector<std::pair<std::string, common::StudyPlan>>& studies);

}  // namespace talus::api
