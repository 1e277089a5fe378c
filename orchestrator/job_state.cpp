#include "job_state.h"

namespace talus::orch {

const char* state_name(JobState s) {
  switch (s) {
    case JobState::queued: return "queued";
    case JobState::running: return "running";
    case JobState::done: return "done";
    case JobState::failed: return "failed";
    case JobState::cancelled: return "cancelled";
  }
  return "queued";
}

std::optional<JobState> parse_state(const std::string& s) {
  for (JobState j : kJobStates)
    if (s == state_name(j)) return j;
  return std::nullopt;
}

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::done: return "done";
    case Outcome::retry: return "retry";
    case Outcome::failed: return "failed";
    case Outcome::cancelled: return "cancelled";
    case Outcome::interrupted: return "interrupted";
  }
  return "failed";
}

std::int64_t& Counts::operator[](JobState s) {
  switch (s) {
    case JobState::queued: return queued;
    case JobState::running: return running;
    case JobState::done: return done;
    case JobState::failed: return failed;
    case JobState::cancelled: return cancelled;
  }
  return queued;
}

std::int64_t Counts::operator[](JobState s) const { return const_cast<Counts&>(*this)[s]; }

}  // namespace talus::orch
