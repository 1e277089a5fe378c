// The store's queries: campaigns with their job counts, jobs, one job with its scene and result,
// attempt histories, series, cases, samples, the totals of /metrics and the done jobs the cost
// model calibrates on (tests/daemon/test_cost_model.cpp). Each runs on a read-only
// connection of the pool (database.h); a query that gathers several tables does it inside one
// read transaction, so its counts come from one snapshot and never mix two states of a job.
// Nothing here writes. Proved by tests/daemon/test_store.cpp (every Store test reads back what
// the queue wrote; Store.ConcurrentReadersAndWritersNeverSeeBusy).
#pragma once
#include <cstddef>
#include <mutex>
#include <initializer_list>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "records.h"

namespace talus::orch {

class Database;  // database.h

// One done job as the cost model (cost_model.h) calibrates on it: where it ran, what its scene
// asked for and what its result's run measured.
struct DoneRun {
  std::string job, campaign, sample;
  int case_index = 0;
  double occupancy = 0;  // [s] its worker slot's time from claim to result (the store's clock)
  double gap = 0;        // [s] from its result to its slot's next claim of a done job; NaN: none
  json scene;            // its scene's kind, dimension, medium, contact, boulder, run, fidelity, triaxial
  json run;              // its result's run.dt, steps, grains, simulated, wall, particle_steps, sample.reused
  std::optional<bool> bounced;  // its local verdict at its campaign's alpha_cri; none outside an impact campaign
};

class Reads {
 public:
  explicit Reads(Database& db) : db_(db) {}

  std::optional<CampaignRow> campaign(const std::string& id);  // of any kind (records.h)
  // Of these kinds (default: what GET /v1/campaigns lists, impact campaigns and calibrations), in
  // submission order.
  std::vector<CampaignRow> campaigns(std::initializer_list<const char*> kinds = {kKindCampaign, kKindCalibration});
  // The distinct runs of a study with their jobs' outcomes, in run order (reused runs sort by
  // their own job's case index).
  std::vector<StudyRun> study_runs(const std::string& study);
  // The campaigns waiting on a pilot (fidelity mode auto) none of whose pilot studies has a
  // queued or running run left: ready to choose their fidelity (pilot_store.h).
  std::vector<std::string> pilots_over();
  // Jobs of a campaign (optionally one case), in case/location order; with_metrics loads the
  // metrics of the done ones (their run info: job()).
  std::vector<JobRow> jobs(const std::string& campaign, std::optional<int> case_index, bool with_metrics);
  std::optional<JobRow> job(const std::string& id);  // with scene, metrics and run
  std::vector<Attempt> attempts(const std::string& job);
  // The stored series ({"columns", "rows"}) of a done job.
  std::optional<json> series(const std::string& job);
  // The stored analyses object of a done job (null when its scene asked for none); nullopt when
  // the job has no result.
  std::optional<json> analysis(const std::string& job);
  std::vector<CaseSpec> cases(const std::string& campaign);
  // One sample with the count of its jobs; every sample in the order they were first asked for.
  std::optional<SampleRow> sample(const std::string& key);
  std::vector<SampleRow> samples();
  StoreStats stats();
  // Mean wall time of the last `n` done jobs [s] (NaN when none).
  double recent_mean_wall(int n);
  // The done jobs of `campaign` ("" : none) and the `recent` last finished ones of the whole
  // store, each once, in finishing order. Only the few fields the cost model reads are taken
  // out of the stored JSON (by SQLite), once per job (the memo below), so that a campaign polled
  // while it runs costs the parsing of its newly done jobs only.
  std::vector<DoneRun> done_runs(const std::string& campaign, int recent);
  // The earliest not_before of a queued job (NaN when none queued).
  double next_ready();

 private:
  // done_runs' memo, the only state here (nothing is written): job id -> its scene and run
  // subsets as SQLite wrote them (JSON text, ~300 bytes) and its local verdict. A done job's row never changes (queue.h:
  // done is final, its one result inserted with it), so an entry never goes stale; the memo is
  // emptied when it grows beyond kDoneMemo entries (a few MB).
  static constexpr std::size_t kDoneMemo = 20000;
  std::mutex memo_mutex_;
  struct DoneFields {
    std::string scene, run;
    std::optional<bool> bounced;
  };
  std::unordered_map<std::string, DoneFields> done_memo_;

  Database& db_;
};

}  // namespace talus::orch
