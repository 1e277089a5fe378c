// One `talus-engine worker` child process and its pipes: spawn (fork/exec with stdin/stdout on
// pipes, stderr to a log file, PR_SET_PDEATHSIG so it dies with the daemon), write a line, read a
// line with a timeout that a WakePipe can cut short, reap (optionally killing it first). No
// protocol here: lines in, lines out. Proved by tests/daemon/test_worker_process.cpp.
#pragma once
#include <sys/types.h>

#include <atomic>
#include <string>
#include <vector>

namespace talus::orch {

// A self-pipe another thread pokes to end a WorkerProcess::read_line early.
class WakePipe {
 public:
  WakePipe();  // throws std::runtime_error
  ~WakePipe();
  WakePipe(const WakePipe&) = delete;
  WakePipe& operator=(const WakePipe&) = delete;
  void poke() const;   // async-signal-safe; never blocks
  void drain() const;  // forgets every poke so far
  int fd() const { return fds_[0]; }

 private:
  int fds_[2] = {-1, -1};
};

class WorkerProcess {
 public:
  enum class Read { line, timeout, eof, woken };

  WorkerProcess() = default;
  ~WorkerProcess();  // kills and reaps a child still running
  WorkerProcess(const WorkerProcess&) = delete;
  WorkerProcess& operator=(const WorkerProcess&) = delete;

  // Starts argv[0] with these arguments; stderr appended to `log_path` ("" : inherited). False
  // when the pipes or the fork fail (an exec failure shows as the child exiting with 127).
  bool spawn(const std::vector<std::string>& argv, const std::string& log_path);
  pid_t pid() const { return pid_.load(); }  // 0: no child (any thread may ask)
  bool running() const { return pid() != 0; }

  // Writes `line` and a newline. False when the child is gone (EPIPE; SIGPIPE must be ignored).
  bool send(const std::string& line);
  // One line (without its newline), waiting at most `timeout` seconds; a poke of `wake` ends
  // the wait with Read::woken. Output without a newline beyond kMaxLine counts as eof.
  Read read_line(double timeout, std::string& line, const WakePipe& wake);
  // True when the child has ended on its own (reaped here; reap() then tells how).
  bool exited();
  // Ends the child: SIGKILL first when `kill`, else it is given `grace` seconds to exit before
  // the SIGKILL. Closes the pipes; returns how it ended ("killed by signal 9 (Killed)",
  // "exited with status 0", "not running").
  std::string reap(bool kill, double grace);

  static constexpr std::size_t kMaxLine = 256u << 20;  // a result line (series included) is at most this long

 private:
  std::atomic<pid_t> pid_{0};
  int to_ = -1, from_ = -1;
  std::string buffer_;
  std::string ended_;  // how the child ended, when exited() reaped it

  void close_pipes();
};

}  // namespace talus::orch
