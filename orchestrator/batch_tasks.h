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
#include <optional>
#include <string>
#include <vector>

namespace talus::orch {

class Database;  // database.h

struct BatchTask {
  std::string job;
  int attempt = 0;
  std::string batch_job;  // the scheduler's job id (a Slurm array's job id)
  int task = 0;           // the index in the array
  std::string dir;        // the array's spool directory (manifest, answers)
  double submitted = 0;
};

class BatchTasks {
 public:
  explicit BatchTasks(Database& db) : db_(db) {}
  // Records the tasks, and names each in its job's worker ("slurm <array>_<task>"), in one
  // transaction.
  void record(const std::vector<BatchTask>& tasks);
  // The node the attempt's task runs on, into its job's worker ("slurm <array>_<task> on <node>",
  // kept in the attempt history), while that attempt is the running one.
  void note_node(const BatchTask& task, const std::string& node);
  // The tasks of the attempts that are running now (the current attempt of a running job).
  std::vector<BatchTask> running();
  // The task of one attempt, if it had one.
  std::optional<BatchTask> of(const std::string& job, int attempt);

 private:
  Database& db_;
};

}  // namespace talus::orch
