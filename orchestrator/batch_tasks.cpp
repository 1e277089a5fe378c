// The batch tasks of the store (batch_tasks.h).
#include "batch_tasks.h"

#include "database.h"
#include "job_state.h"

namespace talus::orch {

namespace {

constexpr const char* kColumns = "b.job, b.attempt, b.batch_job, b.task, b.dir, b.submitted";

BatchTask row(sql::Statement& q) {
  return {q.text(0), int(q.integer(1)), q.text(2), int(q.integer(3)), q.text(4), q.real(5)};
}

}  // namespace

namespace {
std::string worker_name(const BatchTask& b) { return "slurm " + b.batch_job + "_" + std::to_string(b.task); }
}  // namespace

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

void BatchTasks::note_node(const BatchTask& b, const std::string& node) {
  auto db = db_.write();
  db->prepare("UPDATE jobs SET worker = ? WHERE id = ? AND attempts = ? AND state = ?")
      .bind_all(worker_name(b) + " on " + node, b.job, b.attempt, state_name(JobState::running))
      .run();
}

std::vector<BatchTask> BatchTasks::running() {
  auto db = db_.read();
  auto q = db->prepare(std::string("SELECT ") + kColumns +
                       " FROM jobs j JOIN batch_tasks b ON b.job = j.id AND b.attempt = j.attempts "
                       "WHERE j.state = ? ORDER BY b.batch_job, b.task");
  q.bind_all(state_name(JobState::running));
  std::vector<BatchTask> out;
  while (q.step()) out.push_back(row(q));
  return out;
}

std::optional<BatchTask> BatchTasks::of(const std::string& job, int attempt) {
  auto db = db_.read();
  auto q = db->prepare(std::string("SELECT ") + kColumns + " FROM batch_tasks b WHERE b.job = ? AND b.attempt = ?");
  q.bind_all(job, attempt);
  if (!q.step()) return std::nullopt;
  return row(q);
}

}  // namespace talus::orch
