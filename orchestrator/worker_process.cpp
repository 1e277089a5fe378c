// A worker child process and its pipes (worker_process.h).
#include "worker_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace talus::orch {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr double kPollSlice = 1.0;       // [s] longest single poll() inside read_line
constexpr useconds_t kReapPollUs = 10000;  // between waitpid checks while a child is given its grace

std::string describe_status(int status) {
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return std::string("killed by signal ") + std::to_string(sig) + " (" + strsignal(sig) + ")";
  }
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  return "ended";
}

bool write_all(int fd, const std::string& data) {
  const char* p = data.data();
  std::size_t left = data.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;  // EPIPE: the worker is gone
    }
    p += n;
    left -= std::size_t(n);
  }
  return true;
}

// In the child, between fork and exec: only async-signal-safe calls.
[[noreturn]] void exec_child(int in, int out, int err, pid_t parent, char* const* argv) {
  ::dup2(in, STDIN_FILENO);
  ::dup2(out, STDOUT_FILENO);
  if (err >= 0) ::dup2(err, STDERR_FILENO);
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);  // the worker ends with the daemon
  if (::getppid() != parent) ::_exit(1);  // the daemon died before the prctl
  ::syscall(SYS_close_range, 3u, ~0u, 0u);
  sigset_t none;
  sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);
  ::signal(SIGPIPE, SIG_DFL);
  ::execv(argv[0], argv);
  ::_exit(127);
}

}  // namespace

WakePipe::WakePipe() {
  if (::pipe2(fds_, O_CLOEXEC | O_NONBLOCK) != 0) throw std::runtime_error("pipe2 failed");
}

WakePipe::~WakePipe() {
  for (int fd : fds_)
    if (fd >= 0) ::close(fd);
}

void WakePipe::poke() const {
  const char c = 'w';
  [[maybe_unused]] auto n = ::write(fds_[1], &c, 1);  // a full pipe is already a pending wake
}

void WakePipe::drain() const {
  char b[64];
  while (::read(fds_[0], b, sizeof b) > 0) {
  }
}

WorkerProcess::~WorkerProcess() {
  if (running()) reap(true, 1.0);
  close_pipes();
}

bool WorkerProcess::spawn(const std::vector<std::string>& args, const std::string& log_path) {
  int in[2], out[2];
  if (::pipe2(in, O_CLOEXEC) != 0) return false;
  if (::pipe2(out, O_CLOEXEC) != 0) {
    ::close(in[0]);
    ::close(in[1]);
    return false;
  }
  const int err = log_path.empty() ? -1 : ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  // Everything the child needs is prepared before fork.
  std::vector<std::string> owned = args;
  std::vector<char*> argv;
  for (auto& a : owned) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) exec_child(in[0], out[1], err, parent, argv.data());
  ::close(in[0]);
  ::close(out[1]);
  if (err >= 0) ::close(err);
  if (pid < 0) {
    ::close(in[1]);
    ::close(out[0]);
    return false;
  }
  to_ = in[1];
  from_ = out[0];
  buffer_.clear();
  ended_.clear();
  pid_ = pid;
  return true;
}

bool WorkerProcess::send(const std::string& line) { return to_ >= 0 && write_all(to_, line + "\n"); }

WorkerProcess::Read WorkerProcess::read_line(double timeout, std::string& line, const WakePipe& wake) {
  const auto t0 = Clock::now();
  for (;;) {
    const std::size_t nl = buffer_.find('\n');
    if (nl != std::string::npos) {
      line = buffer_.substr(0, nl);
      buffer_.erase(0, nl + 1);
      return Read::line;
    }
    if (buffer_.size() > kMaxLine || from_ < 0) return Read::eof;  // runaway output: treat as broken
    const double left = timeout - since(t0);
    if (left <= 0) return Read::timeout;
    pollfd fds[2] = {{from_, POLLIN, 0}, {wake.fd(), POLLIN, 0}};
    const int n = ::poll(fds, 2, int(std::ceil(std::min(left, kPollSlice) * 1000)));
    if (n < 0 && errno != EINTR) return Read::eof;
    if (n <= 0) continue;
    if (fds[1].revents & POLLIN) {
      wake.drain();
      return Read::woken;
    }
    if (fds[0].revents & (POLLIN | POLLHUP | POLLERR)) {
      char chunk[1 << 16];
      const ssize_t got = ::read(from_, chunk, sizeof chunk);
      if (got > 0) buffer_.append(chunk, std::size_t(got));
      else if (got == 0 || (errno != EINTR && errno != EAGAIN)) return Read::eof;
    }
  }
}

bool WorkerProcess::exited() {
  const pid_t pid = pid_.load();
  if (pid <= 0) return false;
  int status = 0;
  if (::waitpid(pid, &status, WNOHANG) != pid) return false;
  ended_ = describe_status(status);
  pid_ = 0;
  return true;
}

std::string WorkerProcess::reap(bool kill, double grace) {
  const pid_t pid = pid_.load();
  std::string how = ended_.empty() ? "not running" : ended_;
  if (pid > 0) {
    if (kill) ::kill(pid, SIGKILL);
    int status = 0;
    const auto t0 = Clock::now();
    for (;;) {
      const pid_t r = ::waitpid(pid, &status, WNOHANG);
      if (r == pid) {
        how = describe_status(status);
        break;
      }
      if (r < 0) {
        how = "lost";
        break;
      }
      if (since(t0) > grace) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &status, 0);
        how = describe_status(status);
        break;
      }
      ::usleep(kReapPollUs);
    }
  }
  close_pipes();
  ended_.clear();
  pid_ = 0;
  return how;
}

void WorkerProcess::close_pipes() {
  if (to_ >= 0) ::close(to_);
  if (from_ >= 0) ::close(from_);
  to_ = from_ = -1;
  buffer_.clear();
}

}  // namespace talus::orch
