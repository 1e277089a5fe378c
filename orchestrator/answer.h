// How a backend stores the end of an attempt it ran: a `result` or `error` message (the worker
// protocol's, from a worker's pipe or a batch task's answer file) or a failure it found itself
// (a crash, a hang, a task Slurm lost). One home for the rules both backends follow:
//   - a result: Store::complete (refused, and logged, when the attempt is no longer the running one);
//   - an error code this talusd does not know counts as internal;
//   - `cancelled` ends the job cancelled when talusd asked for it, else it is an internal error
//     (nobody asked);
//   - any other failure: retried after the backoff or failed for good, as RetryPolicy decides.
// A StoreError (the store cannot write: disk full, read-only) goes out to the caller, which
// keeps what it was storing and tries again (the answer is never dropped, nor charged to the job).
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "backend.h"
#include "common/protocol.h"
#include "retry_policy.h"

namespace talus::orch {

class Store;

enum class Ended { done, retried, failed, cancelled, not_stored };

Ended store_answer(Store& store, const RetryPolicy& retry, const std::string& job, int attempt,
                   const nlohmann::json& message, bool cancel_asked);
Ended store_failure(Store& store, const RetryPolicy& retry, const std::string& job, int attempt,
                    protocol::ErrorCode code, const std::string& message);
// The counter of /metrics an ending adds to (none for not_stored).
void tally(PoolCounters& counters, Ended ended);

}  // namespace talus::orch
