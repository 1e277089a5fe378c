// The worker's protocol channel (worker.h, SERVICE.md): protocol lines out on stdout (whole
// lines, from any thread; a closed stdout is noticed), protocol lines in from stdin (split at
// newlines, a line over the limit refused), `error` messages, the wake-up pipe through which
// SIGTERM or the job thread interrupts the main loop's poll, and log lines on stderr.
#pragma once
#include <atomic>
#include <cstddef>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/json_schema.h"
#include "common/protocol.h"

namespace talus::app {

// A log line on stderr: "talus-engine worker[PID]: ...".
__attribute__((format(printf, 1, 2))) void note(const char* fmt, ...);

// The wake-up pipe and the signals: SIGTERM sets terminate_requested() and wakes, SIGPIPE is
// ignored (a closed stdout is seen as EPIPE). False when the pipe cannot be made.
bool install_wake_pipe();
void wake();                  // from any thread or the signal handler
int wake_fd();                // the read end, to poll
void drain_wake();            // empties the pipe after poll saw it readable
bool terminate_requested();

// Protocol lines on stdout, whole lines only, from any thread.
class Output {
 public:
  void send(const nlohmann::json& message);
  bool broken() const { return broken_; }  // stdout closed: nobody reads us any more

 private:
  std::mutex mutex_;
  std::atomic<bool> broken_{false};
};

// An `error` message for a job (null: none known), with the violations as details.
nlohmann::json error_message(const nlohmann::json& job, protocol::ErrorCode code,
                             const std::string& message,
                             const std::vector<common::Violation>& violations = {});

// A `progress` message for a job: where it is (phase, simulated time, fraction done, rate) and
// its wall so far, clamped to the protocol's ranges (a worker's heartbeat; a Slurm task's
// progress file).
nlohmann::json progress_message(const std::string& job, const std::string& phase, double time, double fraction,
                                double rate, double wall);

// Splits the bytes read from stdin into lines.
class LineReader {
 public:
  explicit LineReader(std::size_t max_line) : max_line_(max_line) {}
  // Each complete line goes to `line`, in order, until it returns false (the rest stays
  // pending). A pending line longer than the limit is dropped: `too_long` is called once and the
  // line is skipped up to its newline.
  void feed(std::string_view bytes, const std::function<bool(std::string)>& line,
            const std::function<void()>& too_long);
  // End of input: the unterminated last line, unless it was being skipped.
  std::optional<std::string> finish();

 private:
  std::size_t max_line_;
  std::string buffer_;
  bool skipping_ = false;
};

}  // namespace talus::app
