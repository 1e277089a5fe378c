// The worker protocol of SERVICE.md, as both sides speak it: its version, its message types
// (one schema each in schemas/messages/), and the stable error codes with what they mean for a
// retry and for the exit status of `talus-engine run`.
#pragma once
#include <optional>
#include <string>
#include <string_view>

namespace talus::protocol {

// Carried by `hello`; a daemon refuses a worker that speaks another version.
inline constexpr int kVersion = 1;

// Message types: worker -> daemon.
inline constexpr const char* kHello = "hello";
inline constexpr const char* kProgress = "progress";
inline constexpr const char* kResult = "result";
inline constexpr const char* kError = "error";
// Daemon -> worker.
inline constexpr const char* kRun = "run";
inline constexpr const char* kCancel = "cancel";
inline constexpr const char* kShutdown = "shutdown";

// Phases a progress line names (schemas/messages/progress.schema.json lists them all): the run
// reached the worker; its sample is being prepared (deposited, or loaded from the cache); the
// boulder runs. A sample's cache file is written before its first impact starts.
inline constexpr const char* kPhaseReceived = "received";
inline constexpr const char* kPhaseDeposition = "deposition";
inline constexpr const char* kPhaseImpact = "impact";

// A result's sample report (run.sample, or a deposition's metrics) names the cache file it refused
// (its checksum or version) under this key: talusd counts the rebuilt samples from it.
inline constexpr const char* kRejectedCacheFile = "rejected_cache_file";

// Why a job (or one message) did not give a result. The first six are sent by the worker; the
// last two are the daemon's own findings about a worker.
enum class ErrorCode {
  invalid_scene,    // the scene is refused (schema or semantic checks): rerunning cannot help
  unstable,         // the run broke a numerical guard (MODEL.md 3): rerunning cannot help
  outside_validity, // the run left the model's validity (common/validity.h, e.g. an overlap beyond
                    // the smaller radius) with sound numerics: rerunning cannot help
  invalid_message,  // the message itself is malformed: rerunning cannot help
  cancelled,        // stopped on request
  internal,         // anything else inside the engine: may be transient
  worker_crashed,   // the worker process ended while it held the job
  timeout,          // the worker gave no progress within the daemon's limit (it was killed)
};

const char* name(ErrorCode code);
// nullopt for a code this side does not know.
std::optional<ErrorCode> parse_error_code(std::string_view name);

// Whether another attempt of the same job may succeed (internal, worker_crashed, timeout).
// An unknown code counts as internal.
bool retryable(ErrorCode code);

// `talus-engine run` exit status for a run that ended with this code: 0 is success, 2 a refused
// scene or message, 3 unstable, 4 outside validity, 130 cancelled (as an interrupted shell
// command), 1 otherwise.
int exit_status(ErrorCode code);

}  // namespace talus::protocol
