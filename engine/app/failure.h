// What went wrong in a run, in the protocol's words: the one mapping from the engine's exceptions
// to an error code (common/protocol.h), used by the worker (its `error` messages), by
// `talus-engine run` and by `talus-engine bench` (their exit status).
#pragma once
#include <exception>
#include <string>

#include "common/protocol.h"

namespace talus::app {

struct Failure {
  protocol::ErrorCode code = protocol::ErrorCode::internal;
  std::string message;
};

// The exception being handled (call inside a catch block): Cancelled -> cancelled, Unstable ->
// unstable, OutsideValidity -> outside_validity, std::invalid_argument (a scene the engine
// itself refused) -> invalid_scene, anything else -> internal.
Failure current_failure();

// Writes "error CODE: MESSAGE" on stderr and returns the exit status of the code.
int report_failure(const Failure& failure);

// Writes an output file of `talus-engine <command>` whole (common/file_replace.h); when it
// cannot, says so on stderr ("talus-engine COMMAND: cannot write PATH") and returns false.
bool write_output(const char* command, const std::string& path, const std::string& text);

}  // namespace talus::app
