// Fuzz target: a campaign spec as POST /v1/campaigns reads it (api/campaign_routes.cpp): the
// strict JSON reader, campaign_violations, then for a valid spec plan_campaign, and for a spec in
// fidelity mode auto its pilot and the pilot's studies. Each input ends refused as text, with
// violations, or planned; never another exception, never a crash. A planned campaign's jobs must
// be scenes the engine runs (runnable.h).
#include "campaign.h"
#include "common/study.h"
#include "pilot.h"
#include "runnable.h"
#include "target.h"

using namespace talus;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto spec = fuzz::json_input(fuzz::as_text(data, size));
  if (!spec) return 0;
  const orch::Limits limits;
  if (!fuzz::checked("campaign_violations", [&] { return orch::campaign_violations(*spec, limits); }).empty()) {
    fuzz::count("with violations");
    return 0;
  }
  const orch::Plan plan = fuzz::checked("plan_campaign", [&] { return orch::plan_campaign(*spec, limits); });
  if (plan.jobs() == 0) fuzz::fail("a valid campaign with no jobs");
  fuzz::spread(plan.jobs(), [&](std::size_t i) {
    const orch::CaseSpec& c = plan.cases[i / plan.locations.size()];
    const orch::LocationSpec& l = plan.locations[i % plan.locations.size()];
    fuzz::require_runnable(orch::job_scene(plan, c, l), "job " + std::to_string(i) + " of the campaign");
  });
  if (orch::auto_fidelity(plan.normalized)) {
    const orch::Pilot pilot = fuzz::checked("plan_pilot", [&] { return orch::plan_pilot(plan, *spec); });
    for (const orch::PilotCase& pc : pilot.cases)
      fuzz::checked("plan_study of a pilot case", [&] { return common::plan_study(pc.study); });
    fuzz::count("planned, with a pilot");
    return 0;
  }
  fuzz::count("planned");
  return 0;
}
