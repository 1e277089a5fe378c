// Fuzz target: a fidelity study spec as POST /v1/studies and `talus-engine study` read it: the
// strict JSON reader, study_violations, then for a valid spec plan_study. Each input ends refused
// as text, with violations, or planned; never another exception, never a crash. A planned
// study's scenes must be scenes the engine runs (runnable.h).
#include "common/study.h"
#include "runnable.h"
#include "target.h"

using namespace talus;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto spec = fuzz::json_input(fuzz::as_text(data, size));
  if (!spec) return 0;
  if (!fuzz::checked("study_violations", [&] { return common::study_violations(*spec); }).empty()) {
    fuzz::count("with violations");
    return 0;
  }
  const common::StudyPlan plan = fuzz::checked("plan_study", [&] { return common::plan_study(*spec); });
  if (plan.variants.empty() || plan.runs.empty()) fuzz::fail("a valid study with no variant or no run");
  fuzz::spread(plan.runs.size(), [&](std::size_t i) {
    fuzz::require_runnable(plan.scenes.at(plan.runs[i]), "run " + std::to_string(i) + " of the study");
  });
  fuzz::count("planned");
  return 0;
}
