#include "study_outcomes.h"

namespace talus::orch {

common::Outcomes study_outcomes(const std::vector<StudyRun>& runs) {
  common::Outcomes out;
  for (const StudyRun& r : runs) {
    common::RunOutcome o;
    if (r.state == JobState::done) {
      o.ok = true;
      o.metrics = r.metrics;
      o.run = r.run;
    } else if (r.state == JobState::failed || r.state == JobState::cancelled) {
      o.code = r.error_code.value_or(state_name(r.state));
      o.message = r.error_message.value_or("");
    } else {
      continue;
    }
    out[r.scene_hash] = std::move(o);
  }
  return out;
}

}  // namespace talus::orch
