// The store's queries: campaigns with their job counts, jobs, one job with its scene and result,
// attempt histories, series, cases, samples and the totals of /metrics. Each runs on a read-only
// connection of the pool (database.h); a query that gathers several tables does it inside one
// read transaction, so its counts come from one snapshot and never mix two states of a job.
// Nothing here writes. Proved by tests/daemon/test_store.cpp (every Store test reads back what
// the queue wrote; Store.ConcurrentReadersAndWritersNeverSeeBusy).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "records.h"

namespace talus::orch {

class Database;  // database.h

class Reads {
 public:
  explicit Reads(Database& db) : db_(db) {}

  std::optional<CampaignRow> campaign(const std::string& id);  // of any kind (records.h)
  std::vector<CampaignRow> campaigns(const char* kind = kKindCampaign);  // of one kind, in submission order
  // The distinct runs of a study with their jobs' outcomes, in run order (reused runs sort by
  // their own job's case index).
  std::vector<StudyRun> study_runs(const std::string& study);
  // Jobs of a campaign (optionally one case), in case/location order; with_metrics loads the
  // metrics and run info of the done ones.
  std::vector<JobRow> jobs(const std::string& campaign, std::optional<int> case_index, bool with_metrics);
  std::optional<JobRow> job(const std::string& id);  // with scene, metrics and run
  std::vector<Attempt> attempts(const std::string& job);
  // The stored series ({"columns", "rows"}) of a done job.
  std::optional<json> series(const std::string& job);
  std::vector<CaseSpec> cases(const std::string& campaign);
  // One sample with the count of its jobs; every sample in the order they were first asked for.
  std::optional<SampleRow> sample(const std::string& key);
  std::vector<SampleRow> samples();
  StoreStats stats();
  // Mean wall time of the last `n` done jobs [s] (NaN when none).
  double recent_mean_wall(int n);
  // The earliest not_before of a queued job (NaN when none queued).
  double next_ready();

 private:
  Database& db_;
};

}  // namespace talus::orch
