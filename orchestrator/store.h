// The SQLite store of SERVICE.md, as its callers see it: one object over the layers
//   sqlite.h    RAII over the C API (connections, statements, transactions)
//   schema.h    the DDL, one place, and its version
//   database.h  the file: one write connection behind a mutex, a pool of read-only ones
//   queue.h     the job state machine's transitions (job_state.h), each one transaction:
//               one result per job, no job lost
//   reads.h     the queries
//   compression.h, records.h: the stored series' zlib format; the rows handed out
// A layer calls only the ones below it. Store's methods forward to queue() and reads(), which
// callers may also use directly. Proved by tests/daemon/test_store.cpp.
#pragma once
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "batch_tasks.h"
#include "campaign.h"
#include "compression.h"
#include "job_state.h"
#include "queue.h"
#include "reads.h"
#include "records.h"
#include "store_error.h"

namespace talus::orch {

class Database;  // database.h: SQLite stays behind this line, callers never see it

class Store {
 public:
  // Read connections of the pool: more than the API's HTTP threads seldom wait.
  static constexpr int kReadConnections = 8;

  // Opens or creates the database file (its directory must exist). max_bytes > 0: the file may
  // not grow past it (SQLite's max_page_count), a write that would is refused as on a full disk.
  explicit Store(const std::string& path, int read_connections = kReadConnections, std::uint64_t max_bytes = 0);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  const std::string& path() const;
  // Whether writes succeed (database.h WriteHealth).
  StoreHealth health() const;
  Queue& queue() { return queue_; }
  Reads& reads() { return reads_; }

  // --- writes: the queue (queue.h says what each guarantees) ---
  Submitted submit(const std::string& verbatim, const Plan& plan) { return queue_.submit(verbatim, plan); }
  Submitted submit_study(const std::string& verbatim, const common::StudyPlan& plan) {
    return queue_.submit_study(verbatim, plan);
  }
  std::optional<std::vector<std::string>> cancel(const std::string& campaign) { return queue_.cancel(campaign); }
  int recover(bool adopt_batch = false) { return queue_.recover(adopt_batch); }
  BatchTasks& batch() { return batch_; }
  std::optional<Claim> claim(const std::string& worker, const std::string& held_sample,
                             const std::set<std::string>& busy, double now,
                             const std::set<std::string>& preparing = {}) {
    return queue_.claim(worker, held_sample, busy, now, preparing);
  }
  bool complete(const std::string& job, int attempt, const json& metrics, const json& run, const json& series,
                double now, const json& analysis = nullptr) {
    return queue_.complete(job, attempt, metrics, run, series, now, analysis);
  }
  bool fail(const std::string& job, int attempt, const std::string& code, const std::string& message,
            std::optional<double> retry_at, double now) {
    return queue_.fail(job, attempt, code, message, retry_at, now);
  }
  bool requeue(const std::string& job, int attempt, const std::string& why, double now) {
    return queue_.requeue(job, attempt, why, now);
  }

  // --- reads (reads.h) ---
  std::optional<CampaignRow> campaign(const std::string& id) { return reads_.campaign(id); }
  std::vector<CampaignRow> campaigns(std::initializer_list<const char*> kinds = {kKindCampaign, kKindCalibration}) {
    return reads_.campaigns(kinds);
  }
  std::vector<StudyRun> study_runs(const std::string& study) { return reads_.study_runs(study); }
  std::vector<JobRow> jobs(const std::string& campaign, std::optional<int> case_index, bool with_metrics) {
    return reads_.jobs(campaign, case_index, with_metrics);
  }
  std::optional<JobRow> job(const std::string& id) { return reads_.job(id); }
  std::vector<Attempt> attempts(const std::string& job) { return reads_.attempts(job); }
  std::optional<json> series(const std::string& job) { return reads_.series(job); }
  std::optional<json> analysis(const std::string& job) { return reads_.analysis(job); }
  std::vector<CaseSpec> cases(const std::string& campaign) { return reads_.cases(campaign); }
  std::optional<SampleRow> sample(const std::string& key) { return reads_.sample(key); }
  std::vector<SampleRow> samples() { return reads_.samples(); }
  StoreStats stats() { return reads_.stats(); }
  double recent_mean_wall(int n) { return reads_.recent_mean_wall(n); }
  std::vector<DoneRun> done_runs(const std::string& campaign, int recent) { return reads_.done_runs(campaign, recent); }
  double next_ready() { return reads_.next_ready(); }

 private:
  std::unique_ptr<Database> db_;
  Queue queue_;
  Reads reads_;
  BatchTasks batch_;
};

}  // namespace talus::orch
