// The batch tasks of the store: which task of which batch-scheduler job (a Slurm job array) runs
// an attempt (table batch_tasks, schema.h). Written right after the submission that created the
// tasks, read back by a restarted talusd to re-adopt what is still queued or running in the
// scheduler (Store::recover with adopt_batch keeps those attempts running).
//
// The window between a claim and its record: a talusd killed after sbatch and before
// record() leaves the attempts without a row; recover() requeues them, and the orphan tasks'
// answers are ignored (that attempt is no longer the running one: Queue::complete), so a job is
// run twice at worst, never stored twice.
#pragma once
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace talus::orch {

class Database;  // database.h
namespace sql {
class Statement;  // sqlite.h
}

struct BatchTask {
  std::string job;
  int attempt = 0;
  std::string batch_job;  // the scheduler's job id (a Slurm array's job id)
  int task = 0;           // the index in the array
  std::string dir;        // the array's spool directory (manifest, answers)
  double submitted = 0;
  // What the scheduler last said of the task: its node ("" until seen running), its state
  // (squeue's %T, or sacct's once squeue forgot it: PENDING, RUNNING, COMPLETED, TIMEOUT,
  // NODE_FAIL, ...; "" until seen) and when that was (NaN until seen).
  std::string node, state;
  double seen = std::numeric_limits<double>::quiet_NaN();

  // A task just submitted: nothing seen of it yet.
  static BatchTask submitted_now(std::string job, int attempt, std::string batch_job, int task, std::string dir,
                                 double submitted) {
    BatchTask b;
    b.job = std::move(job);
    b.attempt = attempt;
    b.batch_job = std::move(batch_job);
    b.task = task;
    b.dir = std::move(dir);
    b.submitted = submitted;
    return b;
  }
};

// The columns of a BatchTask in a query that names batch_tasks `b`, and the task read from them
// (from column `first`). With a LEFT JOIN that found no task, column `first` is NULL.
inline constexpr const char* kBatchTaskColumns =
    "b.job, b.attempt, b.batch_job, b.task, b.dir, b.submitted, b.node, b.state, b.seen";
inline constexpr int kBatchTaskColumnCount = 9;
BatchTask read_batch_task(const sql::Statement& q, int first);

class BatchTasks {
 public:
  explicit BatchTasks(Database& db) : db_(db) {}
  // Records the tasks, and names each in its job's worker ("slurm <array>_<task>"), in one
  // transaction.
  void record(const std::vector<BatchTask>& tasks);
  // What the scheduler said of these tasks (their node, state and seen), in one transaction; a
  // task's node goes into its job's worker too ("slurm <array>_<task> on <node>", kept in the
  // attempt history) while that attempt is the running one.
  void note_seen(const std::vector<BatchTask>& tasks);
  // The tasks of the attempts that are running now (the current attempt of a running job).
  std::vector<BatchTask> running();
  // The task of one attempt, if it had one.
  std::optional<BatchTask> of(const std::string& job, int attempt);

 private:
  Database& db_;
};

}  // namespace talus::orch
