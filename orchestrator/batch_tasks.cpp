// The batch tasks of the store (batch_tasks.h).
#include "batch_tasks.h"

#include "backend.h"
#include "database.h"
#include "job_state.h"
#include "slurm.h"

namespace talus::orch {

namespace {

std::string worker_name(const BatchTask& b) {
  return std::string(kSlurmBackend) + " " + slurm_task_id(b.batch_job, b.task);
}

}  // namespace

BatchTask read_batch_task(const sql::Statement& q, int first) {
  BatchTask b = BatchTask::submitted_now(q.text(first), int(q.integer(first + 1)), q.text(first + 2),
                                         int(q.integer(first + 3)), q.text(first + 4), q.real(first + 5));
  b.node = q.optional_text(first + 6).value_or("");
  b.state = q.optional_text(first + 7).value_or("");
  b.seen = q.real(first + 8);
  return b;
}

void BatchTasks::record(const std::vector<BatchTask>& tasks) {
  auto db = db_.write();
  sql::Transaction t(*db);
  for (const BatchTask& b : tasks) {
    db->prepare("INSERT OR REPLACE INTO batch_tasks(job, attempt, batch_job, task, dir, submitted) "
                "VALUES (?, ?, ?, ?, ?, ?)")
        .bind_all(b.job, b.attempt, b.batch_job, b.task, b.dir, b.submitted)
        .run();
    // The job's worker names the task (the attempt history keeps it).
    db->prepare("UPDATE jobs SET worker = ? WHERE id = ? AND attempts = ?")
        .bind_all(worker_name(b), b.job, b.attempt)
        .run();
  }
  t.commit();
}

void BatchTasks::note_seen(const std::vector<BatchTask>& tasks) {
  if (tasks.empty()) return;
  auto db = db_.write();
  sql::Transaction t(*db);
  for (const BatchTask& b : tasks) {
    db->prepare("UPDATE batch_tasks SET node = COALESCE(NULLIF(?, ''), node), state = ?, seen = ? "
                "WHERE job = ? AND attempt = ?")
        .bind_all(b.node, b.state, b.seen, b.job, b.attempt)
        .run();
    if (b.node.empty()) continue;
    db->prepare("UPDATE jobs SET worker = ? WHERE id = ? AND attempts = ? AND state = ?")
        .bind_all(worker_name(b) + " on " + b.node, b.job, b.attempt, state_name(JobState::running))
        .run();
  }
  t.commit();
}

std::vector<BatchTask> BatchTasks::running() {
  auto db = db_.read();
  auto q = db->prepare(std::string("SELECT ") + kBatchTaskColumns +
                       " FROM jobs j JOIN batch_tasks b ON b.job = j.id AND b.attempt = j.attempts "
                       "WHERE j.state = ? ORDER BY b.batch_job, b.task");
  q.bind_all(state_name(JobState::running));
  std::vector<BatchTask> out;
  while (q.step()) out.push_back(read_batch_task(q, 0));
  return out;
}

std::optional<BatchTask> BatchTasks::of(const std::string& job, int attempt) {
  auto db = db_.read();
  auto q = db->prepare(std::string("SELECT ") + kBatchTaskColumns + " FROM batch_tasks b WHERE b.job = ? AND b.attempt = ?");
  q.bind_all(job, attempt);
  if (!q.step()) return std::nullopt;
  return read_batch_task(q, 0);
}

}  // namespace talus::orch
