// The outcomes of a study's stored runs (records.h StudyRun) as common/study_errors.h compares
// them: what the API serves of a study and what the automatic fidelity chooses from (pilot.h).
#pragma once
#include <vector>

#include "common/study_errors.h"
#include "records.h"

namespace talus::orch {

// By scene hash: done runs with their metrics and run info, failed or cancelled ones with their
// code and message; queued and running runs have none yet.
common::Outcomes study_outcomes(const std::vector<StudyRun>& runs);

}  // namespace talus::orch
