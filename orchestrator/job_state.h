// The job state machine of the store (SERVICE.md "Store"). A job is one (case, location) impact.
//
//   queued  --claim-->     running      (Queue::claim: the next ready job, attempt + 1)
//   running --complete-->  done         (the result is inserted in the same transaction)
//   running --fail-->      queued       (a retryable failure with attempts left; not before the backoff)
//   running --fail-->      failed       (not retryable, or attempts used up; the reason kept)
//   running --requeue-->   queued       (talusd shut down or was killed: the attempt does not count)
//   queued, running --cancel--> cancelled (the campaign was cancelled)
//
// done, failed and cancelled are final. Only the running attempt may leave `running`: a late
// answer of an earlier attempt changes nothing. The arrows are implemented in queue.cpp, each one
// transaction (tests/daemon/test_store.cpp proves each arrow).
#pragma once
#include <cstdint>
#include <optional>
#include <string>

namespace talus::orch {

enum class JobState { queued, running, done, failed, cancelled };
inline constexpr JobState kJobStates[] = {JobState::queued, JobState::running, JobState::done,
                                          JobState::failed, JobState::cancelled};

const char* state_name(JobState s);
std::optional<JobState> parse_state(const std::string& s);

// What one attempt of a job came to (its history: the attempts table, GET /v1/jobs/{id}).
//   done: its result was stored; retry: failed, queued again after the backoff; failed: failed
//   for good; cancelled: its campaign was cancelled; interrupted: talusd stopped under it (the
//   attempt does not count).
enum class Outcome { done, retry, failed, cancelled, interrupted };
const char* outcome_name(Outcome o);

// Jobs by state.
struct Counts {
  std::int64_t queued = 0, running = 0, done = 0, failed = 0, cancelled = 0;
  std::int64_t total() const { return queued + running + done + failed + cancelled; }
  std::int64_t pending() const { return queued + running; }
  std::int64_t& operator[](JobState s);
  std::int64_t operator[](JobState s) const;
};

}  // namespace talus::orch
