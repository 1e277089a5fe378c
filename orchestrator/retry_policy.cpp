// The retry decisions (retry_policy.h).
#include "retry_policy.h"

#include <algorithm>
#include <cmath>

namespace talus::orch {

namespace {

constexpr double kRespawnFirst = 0.5;  // [s]
constexpr int kRespawnDoublings = 6;   // 0.5 s x 2^6 = 32 s, above the cap
constexpr double kRespawnMax = 30;     // [s]

}  // namespace

RetryPolicy::Decision RetryPolicy::after_failure(protocol::ErrorCode code, int attempt,
                                                 const std::string& message) const {
  const bool retryable = protocol::retryable(code);
  if (retryable && attempt < max_attempts)
    return {std::min(backoff_max, backoff * std::pow(2.0, attempt - 1)), message};
  if (retryable) return {std::nullopt, message + " (gave up after " + std::to_string(attempt) + " attempts)"};
  return {std::nullopt, message};
}

double respawn_delay(int failures) {
  return std::min(kRespawnMax, kRespawnFirst * std::pow(2.0, std::min(failures, kRespawnDoublings)));
}

}  // namespace talus::orch
