// Automatic fidelity through the store: the step that starts a campaign once its pilot is over
// (pilot.h chooses; the queue inserts the jobs at the choice and stores it, in one transaction).
// Idempotent and safe from any thread: it is called after every job that ends (the backend), at
// startup (a daemon killed between the pilot's last result and the choice makes it then), after
// a submit whose pilot runs were all in the store already, and after a cancel.
#pragma once
#include <string>
#include <vector>

#include "pilot.h"
#include "store.h"

namespace talus::orch {

// Starts every campaign whose pilot studies have all their runs finished; returns their ids.
std::vector<std::string> start_piloted_campaigns(Store& store);

// The pilot's studies of an auto campaign as pilot.h takes them (pilot cases' order), each with
// the outcomes of its runs so far; a study of the pilot the store does not hold is left out.
std::vector<PilotStudy> pilot_studies(Store& store, const CampaignRow& campaign, const Pilot& pilot);

}  // namespace talus::orch
