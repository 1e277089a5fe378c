// The one error the store lets out: it could not read or write (busy beyond its timeout, disk
// full, read-only, corrupt). Callers above the store (the API: 503) catch this, never SQLite's
// own types.
#pragma once
#include <stdexcept>

namespace talus::orch {

class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace talus::orch
