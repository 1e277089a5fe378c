#include "common/protocol.h"

namespace talus::protocol {

namespace {

constexpr ErrorCode kAll[] = {ErrorCode::invalid_scene, ErrorCode::unstable,       ErrorCode::outside_validity,
                              ErrorCode::invalid_message, ErrorCode::cancelled,    ErrorCode::internal,
                              ErrorCode::worker_crashed, ErrorCode::timeout};

}  // namespace

const char* name(ErrorCode code) {
  switch (code) {
    case ErrorCode::invalid_scene: return "invalid_scene";
    case ErrorCode::unstable: return "unstable";
    case ErrorCode::outside_validity: return "outside_validity";
    case ErrorCode::invalid_message: return "invalid_message";
    case ErrorCode::cancelled: return "cancelled";
    case ErrorCode::internal: return "internal";
    case ErrorCode::worker_crashed: return "worker_crashed";
    case ErrorCode::timeout: return "timeout";
  }
  return "internal";
}

std::optional<ErrorCode> parse_error_code(std::string_view text) {
  for (ErrorCode c : kAll)
    if (text == name(c)) return c;
  return std::nullopt;
}

bool retryable(ErrorCode code) {
  switch (code) {
    case ErrorCode::internal:
    case ErrorCode::worker_crashed:
    case ErrorCode::timeout: return true;
    case ErrorCode::invalid_scene:
    case ErrorCode::unstable:
    case ErrorCode::outside_validity:
    case ErrorCode::invalid_message:
    case ErrorCode::cancelled: return false;
  }
  return true;
}

int exit_status(ErrorCode code) {
  switch (code) {
    case ErrorCode::invalid_scene:
    case ErrorCode::invalid_message: return 2;
    case ErrorCode::unstable: return 3;
    case ErrorCode::outside_validity: return 4;
    case ErrorCode::cancelled: return 130;
    case ErrorCode::internal:
    case ErrorCode::worker_crashed:
    case ErrorCode::timeout: return 1;
  }
  return 1;
}

}  // namespace talus::protocol
