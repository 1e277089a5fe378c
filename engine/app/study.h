// `talus-engine study STUDY.json`: a fidelity study (schemas/study.schema.json) run here, each
// distinct scene once, through the worker's own job runner (job_runner.h). Writes
// DIR/variants.json (common/study_report.h), DIR/variants.csv (one row per variant) and
// DIR/runs/HASH.json (each scene with its outcome: a rerun with the same DIR reuses them), and
// prints the table. Samples are prepared before each timed run, so a run's cost is its impact.
// Exit codes: 0 the study ran (failed variants are part of its answer), 2 invalid study (every
// violation printed), 1 internal error, 130 interrupted.
#pragma once
#include <string>

#include "defaults.h"

namespace talus::app {

struct StudyOptions {
  std::string study;                 // path of the study file
  std::string out = "study";         // output directory (created)
  std::string cache = kDefaultCacheDir;   // sample cache directory
  int threads = 0;                   // > 0: overrides the scenes' run.threads
};

int run_study_file(const StudyOptions& options);

}  // namespace talus::app
