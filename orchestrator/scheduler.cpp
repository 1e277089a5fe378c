#include "scheduler.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

#include "common/protocol.h"

namespace talus::orch {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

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

std::string describe_status(int status) {
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return std::string("killed by signal ") + std::to_string(sig) + " (" + strsignal(sig) + ")";
  }
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  return "ended";
}

constexpr std::size_t kMaxLine = 256u << 20;  // a result line is at most this long

}  // namespace

struct WorkerPool::Slot {
  int index = 0;
  std::string name;
  std::thread thread;
  int wake[2] = {-1, -1};

  // Owned by the slot thread.
  int to = -1, from = -1;
  std::string buffer;
  int spawn_failures = 0;

  mutable std::mutex mutex;  // guards what status() reads, and cancel_requests
  pid_t pid = 0;
  bool busy = false;
  std::string held_sample, engine;
  int restarts = 0;
  Live live;
  std::set<std::string> cancel_requests;

  void poke() const {
    const char c = 'w';
    if (wake[1] >= 0) [[maybe_unused]] auto n = ::write(wake[1], &c, 1);
  }
  void drain() const {
    char b[64];
    while (::read(wake[0], b, sizeof b) > 0) {
    }
  }
};

WorkerPool::WorkerPool(Store& store, PoolOptions options) : store_(store), options_(std::move(options)) {
  options_.workers = std::max(1, options_.workers);
  for (int i = 0; i < options_.workers; ++i) {
    auto s = std::make_unique<Slot>();
    s->index = i;
    s->name = "w" + std::to_string(i);
    if (::pipe2(s->wake, O_CLOEXEC | O_NONBLOCK) != 0) throw std::runtime_error("pipe2 failed");
    slots_.push_back(std::move(s));
  }
}

WorkerPool::~WorkerPool() {
  stop();
  for (auto& s : slots_)
    for (int fd : s->wake)
      if (fd >= 0) ::close(fd);
}

void WorkerPool::start() {
  for (auto& s : slots_) {
    Slot* slot = s.get();
    slot->thread = std::thread([this, slot] { supervise(*slot); });
  }
}

void WorkerPool::stop() {
  if (stopping_.exchange(true)) {
    for (auto& s : slots_)
      if (s->thread.joinable()) s->thread.join();
    return;
  }
  notify();
  for (auto& s : slots_) s->poke();
  for (auto& s : slots_)
    if (s->thread.joinable()) s->thread.join();
}

void WorkerPool::notify() {
  {
    std::lock_guard<std::mutex> lock(work_mutex_);
    ++work_generation_;
  }
  work_cv_.notify_all();
}

void WorkerPool::wait_for_work(double seconds) {
  std::unique_lock<std::mutex> lock(work_mutex_);
  const std::uint64_t g = work_generation_;
  work_cv_.wait_for(lock, std::chrono::duration<double>(std::max(0.01, seconds)),
                    [&] { return stopping_ || work_generation_ != g; });
}

void WorkerPool::cancel_jobs(const std::vector<std::string>& jobs) {
  const std::set<std::string> wanted(jobs.begin(), jobs.end());
  for (auto& s : slots_) {
    std::lock_guard<std::mutex> lock(s->mutex);
    if (s->busy && wanted.count(s->live.job)) {
      s->cancel_requests.insert(s->live.job);
      s->poke();
    }
  }
}

std::vector<SlotStatus> WorkerPool::status() const {
  std::vector<SlotStatus> out;
  for (const auto& s : slots_) {
    std::lock_guard<std::mutex> lock(s->mutex);
    out.push_back({s->index, s->pid, s->busy, s->held_sample, s->engine, s->restarts, s->live});
  }
  return out;
}

std::map<std::string, Live> WorkerPool::live() const {
  std::map<std::string, Live> out;
  for (const auto& s : slots_) {
    std::lock_guard<std::mutex> lock(s->mutex);
    if (s->busy) out[s->live.job] = s->live;
  }
  return out;
}

PoolCounters WorkerPool::counters() const {
  std::lock_guard<std::mutex> lock(counters_mutex_);
  return counters_;
}

std::set<std::string> WorkerPool::busy_samples(const Slot& except) const {
  std::set<std::string> out;
  for (const auto& s : slots_) {
    if (s.get() == &except) continue;
    std::lock_guard<std::mutex> lock(s->mutex);
    if (s->busy && !s->held_sample.empty()) out.insert(s->held_sample);
  }
  return out;
}

namespace {

enum class Read { line, timeout, eof, woken };

}  // namespace

void WorkerPool::supervise(Slot& slot) {
  auto count = [&](std::uint64_t PoolCounters::*field) {
    std::lock_guard<std::mutex> lock(counters_mutex_);
    ++(counters_.*field);
  };

  // One line from the worker, waiting at most `timeout` seconds; a poke of the wake pipe ends
  // the wait early.
  auto read_line = [&](double timeout, std::string& line) -> Read {
    const auto t0 = Clock::now();
    for (;;) {
      const std::size_t nl = slot.buffer.find('\n');
      if (nl != std::string::npos) {
        line = slot.buffer.substr(0, nl);
        slot.buffer.erase(0, nl + 1);
        return Read::line;
      }
      if (slot.buffer.size() > kMaxLine) return Read::eof;  // runaway output: treat as broken
      const double left = timeout - since(t0);
      if (left <= 0) return Read::timeout;
      pollfd fds[2] = {{slot.from, POLLIN, 0}, {slot.wake[0], POLLIN, 0}};
      const int n = ::poll(fds, 2, int(std::ceil(std::min(left, 1.0) * 1000)));
      if (n < 0 && errno != EINTR) return Read::eof;
      if (n <= 0) continue;
      if (fds[1].revents & POLLIN) {
        slot.drain();
        return Read::woken;
      }
      if (fds[0].revents & (POLLIN | POLLHUP | POLLERR)) {
        char chunk[1 << 16];
        const ssize_t got = ::read(slot.from, chunk, sizeof chunk);
        if (got > 0) slot.buffer.append(chunk, std::size_t(got));
        else if (got == 0 || (errno != EINTR && errno != EAGAIN)) return Read::eof;
      }
    }
  };

  auto close_pipes = [&] {
    if (slot.to >= 0) ::close(slot.to);
    if (slot.from >= 0) ::close(slot.from);
    slot.to = slot.from = -1;
    slot.buffer.clear();
  };

  // Reaps the worker (killing it first when `kill`); returns how it ended.
  auto reap = [&](bool kill, double grace) -> std::string {
    pid_t pid;
    {
      std::lock_guard<std::mutex> lock(slot.mutex);
      pid = slot.pid;
    }
    std::string how = "not running";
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
        ::usleep(10000);
      }
    }
    close_pipes();
    std::lock_guard<std::mutex> lock(slot.mutex);
    slot.pid = 0;
    slot.held_sample.clear();
    return how;
  };

  auto spawn = [&]() -> bool {
    int in[2], out[2];
    if (::pipe2(in, O_CLOEXEC) != 0) return false;
    if (::pipe2(out, O_CLOEXEC) != 0) {
      ::close(in[0]);
      ::close(in[1]);
      return false;
    }
    int err = -1;
    if (!options_.log_dir.empty())
      err = ::open((options_.log_dir + "/worker-" + std::to_string(slot.index) + ".log").c_str(),
                   O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    // Everything the child needs is prepared before fork (only async-signal-safe calls after).
    const std::string threads = std::to_string(std::max(1, options_.threads_per_worker));
    std::vector<std::string> args = {options_.engine, "worker", "--threads", threads};
    if (!options_.cache_dir.empty()) {
      args.push_back("--cache");
      args.push_back(options_.cache_dir);
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::dup2(in[0], STDIN_FILENO);
      ::dup2(out[1], STDOUT_FILENO);
      if (err >= 0) ::dup2(err, STDERR_FILENO);
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);  // the worker ends with the daemon
      if (::getppid() != parent) ::_exit(1);
      ::syscall(SYS_close_range, 3u, ~0u, 0u);
      sigset_t none;
      sigemptyset(&none);
      ::sigprocmask(SIG_SETMASK, &none, nullptr);
      ::signal(SIGPIPE, SIG_DFL);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(in[0]);
    ::close(out[1]);
    if (err >= 0) ::close(err);
    if (pid < 0) {
      ::close(in[1]);
      ::close(out[0]);
      return false;
    }
    slot.to = in[1];
    slot.from = out[0];
    {
      std::lock_guard<std::mutex> lock(slot.mutex);
      slot.pid = pid;
    }
    // The hello line.
    std::string line;
    const auto t0 = Clock::now();
    Read r;
    do {
      r = read_line(options_.hello_timeout - since(t0), line);
    } while (r == Read::woken && !stopping_ && since(t0) < options_.hello_timeout);
    std::string why;
    if (r == Read::line) {
      try {
        const json hello = json::parse(line);
        if (hello.value("type", "") != protocol::kHello) why = "first line is not a hello: " + line.substr(0, 200);
        else if (hello.value("protocol", 0) != protocol::kVersion)
          why = "protocol " + hello["protocol"].dump() + " (this talusd speaks " +
                std::to_string(protocol::kVersion) + ")";
        else {
          std::lock_guard<std::mutex> lock(slot.mutex);
          slot.engine = hello.value("engine", "");
        }
      } catch (const std::exception& e) {
        why = std::string("hello is not JSON: ") + e.what();
      }
    } else {
      why = r == Read::timeout ? "no hello within the timeout" : "no hello";
    }
    if (!why.empty()) {
      const std::string how = reap(true, 1.0);
      spdlog::error("worker {}: {} cannot start ({}; {}); see its log", slot.name, options_.engine, why, how);
      count(&PoolCounters::spawn_failures);
      return false;
    }
    count(&PoolCounters::spawned);
    {
      std::lock_guard<std::mutex> lock(slot.mutex);
      ++slot.restarts;
    }
    spdlog::info("worker {}: pid {} ready", slot.name, pid);
    return true;
  };

  auto set_idle = [&] {
    std::lock_guard<std::mutex> lock(slot.mutex);
    slot.busy = false;
    slot.live = {};
  };

  // Stores a failed attempt: retried after a backoff or failed for good.
  auto failure = [&](const Claim& c, protocol::ErrorCode error, const std::string& message) {
    const double now = now_seconds();
    const bool retryable = protocol::retryable(error);
    const std::string code = protocol::name(error);
    if (retryable && c.attempt < options_.max_attempts) {
      const double delay = std::min(options_.backoff_max, options_.backoff * std::pow(2.0, c.attempt - 1));
      spdlog::warn("job {} attempt {}: {}: {}; retry in {:.1f} s", c.job, c.attempt, code, message, delay);
      if (store_.fail(c.job, c.attempt, code, message, now + delay, now)) count(&PoolCounters::retried);
    } else {
      const std::string why =
          retryable ? message + " (gave up after " + std::to_string(c.attempt) + " attempts)" : message;
      spdlog::warn("job {} attempt {}: {}: {}; failed", c.job, c.attempt, code, why);
      if (store_.fail(c.job, c.attempt, code, why, std::nullopt, now)) count(&PoolCounters::failed);
    }
  };

  while (!stopping_) {
    slot.drain();
    pid_t pid;
    {
      std::lock_guard<std::mutex> lock(slot.mutex);
      pid = slot.pid;
    }
    if (pid == 0) {
      if (!spawn()) {
        ++slot.spawn_failures;
        wait_for_work(std::min(30.0, 0.5 * std::pow(2.0, std::min(slot.spawn_failures, 6))));
        continue;
      }
      slot.spawn_failures = 0;
    }
    std::string held;
    {
      std::lock_guard<std::mutex> lock(slot.mutex);
      held = slot.held_sample;
    }
    std::optional<Claim> claim;
    {
      std::lock_guard<std::mutex> serial(claim_mutex_);
      try {
        claim = store_.claim(slot.name, held, busy_samples(slot), now_seconds());
      } catch (const std::exception& e) {
        spdlog::error("worker {}: claiming a job: {}", slot.name, e.what());
      }
      if (claim) {
        std::lock_guard<std::mutex> lock(slot.mutex);
        slot.busy = true;
        slot.held_sample = claim->sample;  // the worker loads it for this job
        slot.live = {claim->job, claim->campaign, "starting", 0, 0, 0, 0, claim->attempt};
        slot.cancel_requests.clear();
      }
    }
    if (!claim) {
      double wait = options_.idle_poll;
      try {
        const double next = store_.next_ready();
        if (std::isfinite(next)) wait = std::clamp(next - now_seconds(), 0.01, options_.idle_poll);
      } catch (...) {
      }
      wait_for_work(wait);
      continue;
    }
    const Claim& c = *claim;
    const std::string wire_id = c.job + "#" + std::to_string(c.attempt);
    spdlog::debug("worker {}: job {} attempt {}", slot.name, c.job, c.attempt);
    const auto started = Clock::now();
    const json run = {{"type", protocol::kRun}, {"job", wire_id}, {"scene", c.scene}};
    bool finished = false;
    if (!write_all(slot.to, run.dump() + "\n")) {
      const std::string how = reap(true, 1.0);
      count(&PoolCounters::crashed);
      failure(c, protocol::ErrorCode::worker_crashed, "the worker was gone before the job started (" + how + ")");
      finished = true;
    }
    auto last_line = Clock::now();
    std::string last_mark;
    std::optional<Clock::time_point> cancel_sent;
    while (!finished) {
      if (stopping_) {
        write_all(slot.to, json({{"type", protocol::kShutdown}}).dump() + "\n");
        reap(false, 5.0);
        store_.requeue(c.job, c.attempt, "talusd shut down", now_seconds());
        finished = true;
        break;
      }
      bool cancel_wanted;
      {
        std::lock_guard<std::mutex> lock(slot.mutex);
        cancel_wanted = slot.cancel_requests.count(c.job) > 0;
      }
      if (cancel_wanted && !cancel_sent) {
        write_all(slot.to, json({{"type", protocol::kCancel}, {"job", wire_id}}).dump() + "\n");
        cancel_sent = Clock::now();
        spdlog::info("worker {}: cancel sent for job {}", slot.name, c.job);
      }
      if (cancel_sent && since(*cancel_sent) > options_.cancel_grace) {
        reap(true, 1.0);
        store_.fail(c.job, c.attempt, protocol::name(protocol::ErrorCode::cancelled), "killed: no answer to cancel within the grace period",
                    std::nullopt, now_seconds());
        count(&PoolCounters::cancelled);
        finished = true;
        break;
      }
      std::string line;
      const double left = options_.progress_timeout - since(last_line);
      const Read r = read_line(std::max(0.0, left), line);
      if (r == Read::woken) continue;
      if (r == Read::timeout) {
        const std::string how = reap(true, 1.0);
        count(&PoolCounters::hung);
        failure(c, protocol::ErrorCode::timeout,
                "no progress from the worker within " + std::to_string(int(options_.progress_timeout)) +
                    " s (killed, " + how + ")");
        finished = true;
        break;
      }
      if (r == Read::eof) {
        const std::string how = reap(false, 2.0);
        count(&PoolCounters::crashed);
        failure(c, protocol::ErrorCode::worker_crashed, "the worker " + how + " while running the job");
        finished = true;
        break;
      }
      json msg;
      try {
        msg = json::parse(line);
      } catch (const std::exception& e) {
        spdlog::warn("worker {}: not JSON: {}", slot.name, line.substr(0, 200));
        continue;
      }
      const std::string type = msg.value("type", "");
      const bool ours = msg.contains("job") && msg["job"].is_string() && msg["job"] == wire_id;
      // The hang clock restarts on any line about the job except a progress line that repeats
      // the last one (a worker whose heartbeat goes on while its run is stuck is hung too).
      if (ours) {
        const std::string mark = type == "progress" ? msg.value("phase", "") + "/" + msg["time"].dump() : type;
        if (type != "progress" || mark != last_mark) last_line = Clock::now();
        last_mark = mark;
      }
      if (type == "progress" && ours) {
        std::lock_guard<std::mutex> lock(slot.mutex);
        slot.live.phase = msg.value("phase", "");
        slot.live.fraction = msg.value("fraction", 0.0);
        slot.live.time = msg.value("time", 0.0);
        slot.live.rate = msg.value("particle_steps_per_s", 0.0);
        slot.live.wall = since(started);
        continue;
      }
      if (type == "result" && ours) {
        try {
          const bool stored = store_.complete(c.job, c.attempt, msg.value("metrics", json::object()),
                                              msg.value("run", json::object()),
                                              msg.value("series", json::object()), now_seconds());
          if (stored) count(&PoolCounters::done);
          else spdlog::warn("job {} attempt {}: result not stored (no longer the running attempt)", c.job, c.attempt);
        } catch (const std::exception& e) {
          spdlog::error("job {}: storing the result: {}", c.job, e.what());
          failure(c, protocol::ErrorCode::internal, std::string("storing the result: ") + e.what());
        }
        finished = true;
        break;
      }
      if (type == "error" && ours) {
        // A code this talusd does not know counts as internal (retried).
        const protocol::ErrorCode code =
            protocol::parse_error_code(msg.value("code", "")).value_or(protocol::ErrorCode::internal);
        const std::string message = msg.value("message", "");
        if (code == protocol::ErrorCode::cancelled && cancel_sent) {
          store_.fail(c.job, c.attempt, protocol::name(code), message, std::nullopt, now_seconds());
          count(&PoolCounters::cancelled);
        } else if (code == protocol::ErrorCode::cancelled) {
          failure(c, protocol::ErrorCode::internal, "cancelled without a request: " + message);
        } else {
          failure(c, code, message);
        }
        finished = true;
        break;
      }
      spdlog::debug("worker {}: ignored line: {}", slot.name, line.substr(0, 200));
    }
    set_idle();
    notify();  // a slot may now take the sample this one leaves
  }
  // Daemon shutdown: an idle worker is asked to exit.
  if (slot.to >= 0) write_all(slot.to, json({{"type", protocol::kShutdown}}).dump() + "\n");
  reap(false, 5.0);
}

}  // namespace talus::orch
