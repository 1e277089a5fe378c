// The worker's protocol channel (worker_channel.h).
#include "worker_channel.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdarg>
#include <cstdio>

namespace talus::app {

namespace {

// Self-pipe: the signal handler and the job thread wake the main loop through it.
int g_wake[2] = {-1, -1};
std::atomic<bool> g_terminate{false};

extern "C" void on_terminate(int) {
  g_terminate = true;
  wake();
}

}  // namespace

void note(const char* fmt, ...) {
  char line[1024];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(line, sizeof line, fmt, args);
  va_end(args);
  std::fprintf(stderr, "talus-engine worker[%d]: %s\n", int(::getpid()), line);
}

bool install_wake_pipe() {
  if (::pipe(g_wake) != 0) {
    std::perror("talus-engine worker: pipe");
    return false;
  }
  for (int fd : g_wake) {
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
    ::fcntl(fd, F_SETFD, FD_CLOEXEC);
  }
  struct sigaction sa {};
  sa.sa_handler = on_terminate;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGTERM, &sa, nullptr);
  ::signal(SIGPIPE, SIG_IGN);  // a closed stdout is seen as EPIPE
  return true;
}

void wake() {
  const char c = 'w';
  if (g_wake[1] >= 0) {
    [[maybe_unused]] const ssize_t n = ::write(g_wake[1], &c, 1);
  }
}

int wake_fd() { return g_wake[0]; }

void drain_wake() {
  char drain[64];
  while (::read(g_wake[0], drain, sizeof drain) > 0) {
  }
}

bool terminate_requested() { return g_terminate; }

void Output::send(const nlohmann::json& message) {
  std::string line = message.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  line += '\n';
  std::lock_guard<std::mutex> lock(mutex_);
  const char* p = line.data();
  std::size_t left = line.size();
  while (left > 0 && !broken_) {
    const ssize_t n = ::write(STDOUT_FILENO, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      broken_ = true;  // EPIPE: nobody reads us any more
      wake();
      break;
    }
    p += n;
    left -= std::size_t(n);
  }
}

nlohmann::json error_message(const nlohmann::json& job, protocol::ErrorCode code,
                             const std::string& message,
                             const std::vector<common::Violation>& violations) {
  nlohmann::json e = {{"type", protocol::kError}, {"job", job}, {"code", protocol::name(code)}, {"message", message}};
  if (!violations.empty())
    e["details"] = {{"pointer", violations.front().pointer}, {"violations", common::violations_json(violations)}};
  return e;
}

nlohmann::json progress_message(const std::string& job, const std::string& phase, double time, double fraction,
                                double rate, double wall) {
  return {{"type", protocol::kProgress},
          {"job", job},
          {"phase", phase},
          {"time", std::max(0.0, time)},
          {"fraction", std::clamp(fraction, 0.0, 1.0)},
          {"particle_steps_per_s", std::max(0.0, rate)},
          {"wall", wall}};
}

void LineReader::feed(std::string_view bytes, const std::function<bool(std::string)>& line,
                      const std::function<void()>& too_long) {
  buffer_.append(bytes);
  std::size_t start = 0;
  for (;;) {
    const std::size_t nl = buffer_.find('\n', start);
    if (nl == std::string::npos) break;
    const bool skipped = skipping_;
    skipping_ = false;
    const bool more = skipped || line(buffer_.substr(start, nl - start));
    start = nl + 1;
    if (!more) break;
  }
  buffer_.erase(0, start);
  if (buffer_.size() > max_line_) {
    if (!skipping_) too_long();
    skipping_ = true;
    buffer_.clear();
  }
}

std::optional<std::string> LineReader::finish() {
  std::optional<std::string> last;
  if (!buffer_.empty() && !skipping_) last = std::move(buffer_);
  buffer_.clear();
  return last;
}

}  // namespace talus::app
