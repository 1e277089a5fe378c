// What happens to a job whose attempt failed, and how soon a slot tries to start a worker again.
// Which codes may succeed on another attempt is the protocol's fact (protocol::retryable:
// internal, worker_crashed, timeout); this policy adds how many attempts and how long between
// them: backoff before the 2nd attempt, doubling each time, capped. Proved by
// tests/daemon/test_retry_policy.cpp; the daemon tests check it end to end (a SIGKILLed worker's
// job is retried, an unstable run fails at once).
#pragma once
#include <optional>
#include <string>

#include "common/protocol.h"

namespace talus::orch {

struct RetryPolicy {
  int max_attempts = 3;
  double backoff = 1;       // [s] before the 2nd attempt; doubles each time
  double backoff_max = 60;  // [s]

  struct Decision {
    std::optional<double> delay;  // set: queue again after this many seconds; unset: fail for good
    std::string message;          // the reason to store (says when the attempts are used up)
  };
  // Attempt `attempt` (1 for the first) failed with `code` and `message`.
  Decision after_failure(protocol::ErrorCode code, int attempt, const std::string& message) const;
};

// Seconds a slot waits before its next try after `failures` consecutive worker start failures
// (0.5 s doubling, capped at 30 s: a missing engine is not retried in a tight loop).
double respawn_delay(int failures);

}  // namespace talus::orch
