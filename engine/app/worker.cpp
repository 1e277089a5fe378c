#include "worker.h"

#include <fcntl.h>
#include <omp.h>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdarg>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "common/protocol.h"
#include "common/schemas.h"
#include "common/series.h"
#include "failure.h"
#include "result_json.h"
#include "scene.h"
#include "scenes/impact.h"
#include "scenes/sample_io.h"
#include "stability.h"

#ifndef TALUS_VERSION
#define TALUS_VERSION "unknown"
#endif
#ifndef TALUS_BUILD_TYPE
#define TALUS_BUILD_TYPE "unknown"
#endif

namespace talus::app {

std::string engine_build() {
  std::string compiler =
#if defined(__clang__)
      "clang " __clang_version__;
#elif defined(__GNUC__)
      "gcc " __VERSION__;
#else
      "unknown compiler";
#endif
  return std::string("talus-engine ") + TALUS_VERSION + " (" + compiler + ", " + TALUS_BUILD_TYPE +
         ")";
}

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kMaxLine = 16u << 20;      // a longer line is refused
constexpr double kProgressEvery = 1.0;           // [s] of wall time (the protocol promises 2)

// Self-pipe: the signal handler and the job thread wake the main loop through it.
int g_wake[2] = {-1, -1};
std::atomic<bool> g_terminate{false};

void wake() {
  const char c = 'w';
  if (g_wake[1] >= 0) {
    [[maybe_unused]] const ssize_t n = ::write(g_wake[1], &c, 1);
  }
}

extern "C" void on_terminate(int) {
  g_terminate = true;
  wake();
}

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

__attribute__((format(printf, 1, 2))) void note(const char* fmt, ...) {
  char line[1024];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(line, sizeof line, fmt, args);
  va_end(args);
  std::fprintf(stderr, "talus-engine worker[%d]: %s\n", int(::getpid()), line);
}

// Protocol lines on stdout, whole lines only, from any thread.
class Output {
 public:
  void send(const json& message) {
    std::string line = message.dump(-1, ' ', false, json::error_handler_t::replace);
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
  bool broken() const { return broken_; }

 private:
  std::mutex mutex_;
  std::atomic<bool> broken_{false};
};

json error_message(const json& job, protocol::ErrorCode code, const std::string& message,
                   const std::vector<Violation>& violations = {}) {
  json e = {{"type", protocol::kError}, {"job", job}, {"code", protocol::name(code)}, {"message", message}};
  if (!violations.empty())
    e["details"] = {{"pointer", violations.front().pointer}, {"violations", common::violations_json(violations)}};
  return e;
}

struct Job {
  std::string id;
  Scene scene;
};

class Worker {
 public:
  explicit Worker(const WorkerOptions& o) : options_(o), samples_(o.cache) {}

  int serve() {
    const int threads = options_.threads > 0 ? options_.threads : omp_get_max_threads();
    out_.send({{"type", protocol::kHello},
               {"protocol", protocol::kVersion},
               {"engine", engine_build()},
               {"threads", threads},
               {"pid", int(::getpid())}});
    thread_ = std::thread([this] { job_loop(); });

    std::string buffer;
    bool eof = false, discarding = false;
    char chunk[1 << 16];
    for (;;) {
      if (g_terminate) {
        note("SIGTERM: cancelling and exiting");
        abort_all("terminated by SIGTERM");
        break;
      }
      if (shutdown_) {
        note("shutdown: cancelling and exiting");
        abort_all("worker shut down");
        break;
      }
      if (out_.broken()) {
        note("stdout closed: cancelling and exiting");
        abort_all("stdout closed");
        break;
      }
      if (finished_) break;  // end of input, every queued job served

      pollfd fds[2] = {{g_wake[0], POLLIN, 0}, {STDIN_FILENO, POLLIN, 0}};
      const int n = ::poll(fds, eof ? 1 : 2, 200);
      if (n < 0 && errno != EINTR) {
        note("poll failed: %s", std::strerror(errno));
        abort_all("internal error");
        break;
      }
      if (n > 0 && (fds[0].revents & POLLIN)) {
        char drain[64];
        while (::read(g_wake[0], drain, sizeof drain) > 0) {
        }
      }
      if (n > 0 && !eof && (fds[1].revents & (POLLIN | POLLHUP | POLLERR))) {
        const ssize_t got = ::read(STDIN_FILENO, chunk, sizeof chunk);
        if (got > 0) {
          buffer.append(chunk, std::size_t(got));
          std::size_t start = 0;
          for (;;) {
            const std::size_t nl = buffer.find('\n', start);
            if (nl == std::string::npos) break;
            if (discarding) discarding = false;
            else handle_line(buffer.substr(start, nl - start));
            start = nl + 1;
            if (shutdown_) break;  // nothing after a shutdown is served
          }
          buffer.erase(0, start);
          if (buffer.size() > kMaxLine) {
            if (!discarding)
              out_.send(error_message(nullptr, protocol::ErrorCode::invalid_message,
                                      "line longer than " + std::to_string(kMaxLine >> 20) + " MiB"));
            discarding = true;
            buffer.clear();
          }
        } else if (got == 0 || (errno != EINTR && errno != EAGAIN)) {
          if (!buffer.empty() && !discarding) handle_line(buffer);
          buffer.clear();
          eof = true;
          note("end of input: finishing the queued jobs");
          std::lock_guard<std::mutex> lock(mutex_);
          draining_ = true;
          cv_.notify_all();
        }
      }
      heartbeat();
    }
    thread_.join();
    return out_.broken() ? 1 : 0;
  }

 private:
  // --- main thread ---

  void handle_line(std::string line) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) return;  // blank lines are no messages
    json msg;
    try {
      msg = json::parse(line);
    } catch (const json::exception& e) {
      out_.send(error_message(nullptr, protocol::ErrorCode::invalid_message, std::string("not JSON: ") + e.what()));
      return;
    }
    const json job = msg.is_object() && msg.contains("job") && msg["job"].is_string() ? msg["job"]
                                                                                     : json(nullptr);
    if (!msg.is_object()) {
      out_.send(error_message(nullptr, protocol::ErrorCode::invalid_message, "a message must be a JSON object",
                              {{"", "must be an object"}}));
      return;
    }
    if (!msg.contains("type") || !msg["type"].is_string()) {
      const Violation v{"/type", msg.contains("type") ? "must be a string" : "is required"};
      out_.send(error_message(job, protocol::ErrorCode::invalid_message, common::violations_text({v}), {v}));
      return;
    }
    const std::string type = msg["type"].get<std::string>();
    if (type != protocol::kRun && type != protocol::kCancel && type != protocol::kShutdown) {
      const Violation v{"/type", "unknown message type '" + type +
                                     "' (a worker accepts run, cancel and shutdown)"};
      out_.send(error_message(job, protocol::ErrorCode::invalid_message, common::violations_text({v}), {v}));
      return;
    }
    if (const std::vector<Violation> v = common::message_schema(type)->validate(msg); !v.empty()) {
      out_.send(error_message(job, protocol::ErrorCode::invalid_message, type + " message: " + common::violations_text(v), v));
      return;
    }
    if (type == protocol::kShutdown) {
      shutdown_ = true;
    } else if (type == protocol::kCancel) {
      cancel_job(msg["job"].get<std::string>());
    } else {
      const std::string id = msg["job"].get<std::string>();
      Job j{id, {}};
      try {
        j.scene = parse_scene(msg["scene"]);
      } catch (const InvalidScene& e) {
        out_.send(error_message(job, protocol::ErrorCode::invalid_scene, common::violations_text(e.violations()), e.violations()));
        return;
      } catch (const std::exception& e) {
        out_.send(error_message(job, protocol::ErrorCode::internal, std::string("reading the scene: ") + e.what()));
        return;
      }
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.push_back(std::move(j));
      cv_.notify_all();
    }
  }

  void cancel_job(const std::string& id) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!current_.empty() && current_ == id) {
      note("cancelling job %s", id.c_str());
      cancel_ = true;
      return;
    }
    for (auto it = queue_.begin(); it != queue_.end(); ++it)
      if (it->id == id) {
        queue_.erase(it);
        out_.send(error_message(id, protocol::ErrorCode::cancelled, "cancelled before it started"));
        return;
      }
    note("cancel for job %s ignored: not running nor queued", id.c_str());
  }

  // Cancels the running job and every queued one; the job thread then ends.
  void abort_all(const std::string& why) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Job& j : queue_) out_.send(error_message(j.id, protocol::ErrorCode::cancelled, why + " before it started"));
    queue_.clear();
    aborting_ = true;
    cancel_ = true;
    cv_.notify_all();
  }

  void heartbeat() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (current_.empty()) return;
    const auto now = Clock::now();
    if (seconds(now - last_progress_) < kProgressEvery) return;
    last_progress_ = now;
    out_.send({{"type", protocol::kProgress},
               {"job", current_},
               {"phase", snapshot_.phase},
               {"time", std::max(0.0, snapshot_.time)},
               {"fraction", std::clamp(snapshot_.fraction, 0.0, 1.0)},
               {"particle_steps_per_s", std::max(0.0, snapshot_.rate)},
               {"wall", seconds(now - started_)}});
  }

  // --- job thread ---

  void job_loop() {
    for (;;) {
      Job job;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [&] { return aborting_ || draining_ || !queue_.empty(); });
        if (aborting_ || queue_.empty()) break;
        job = std::move(queue_.front());
        queue_.pop_front();
        current_ = job.id;
        cancel_ = false;
        started_ = last_progress_ = Clock::now();
        snapshot_ = {job.scene.kind == SceneKind::impact ? "impact" : kind_name(job.scene.kind), 0, 0, 0};
      }
      note("job %s: %s", job.id.c_str(), kind_name(job.scene.kind));
      const json reply = execute(job);
      std::lock_guard<std::mutex> lock(mutex_);
      out_.send(reply);
      current_.clear();
      note("job %s: %s", job.id.c_str(),
          reply["type"] == "result" ? "done" : reply["code"].get<std::string>().c_str());
    }
    finished_ = true;
    wake();
  }

  void progress(const char* phase, double time, double fraction, double rate) {
    std::lock_guard<std::mutex> lock(mutex_);
    snapshot_ = {phase, time, fraction, rate};
  }

  json execute(const Job& job) {
    const auto t0 = Clock::now();
    try {
      ImpactSpec spec = job.scene.spec;
      if (options_.threads > 0) spec.threads = spec.deposition.threads = options_.threads;
      spec.deposition.progress = [this](const std::string&, double t) {
        if (cancel_) throw Cancelled("cancelled while preparing the sample");
        progress("deposition", t, 0, 0);
      };
      json reply = {{"type", protocol::kResult}, {"job", job.id}, {"kind", kind_name(job.scene.kind)}};
      const json no_series = {{"columns", json::array()}, {"rows", json::array()}};
      switch (job.scene.kind) {
        case SceneKind::impact: {
          const ImpactResult r = run_impact(
              spec, samples_,
              [this](const Progress& p) {
                progress("impact", p.time, p.fraction, p.particle_steps_per_s);
              },
              &cancel_);
          reply["metrics"] = metrics_json(r.metrics);
          reply["series"] = common::series_json(r.series.rows);
          reply["run"] = run_info_json(r);
          break;
        }
        case SceneKind::deposition: {
          bool reused = false;
          const Sample& s = samples_.get(spec.medium, spec.deposition, &reused);
          reply["metrics"] = sample_json(s, reused);
          reply["series"] = no_series;
          reply["run"] = {{"wall", seconds(Clock::now() - t0)}};
          break;
        }
        case SceneKind::collision: {
          const CollisionResult c = grain_on_boulder(spec.medium, spec.contact, spec.boulder.radius);
          reply["metrics"] = collision_json(c);
          reply["series"] = no_series;
          reply["run"] = {{"wall", seconds(Clock::now() - t0)}};
          break;
        }
      }
      return reply;
    } catch (...) {
      const Failure f = current_failure();
      return error_message(job.id, f.code, f.message);
    }
  }

  struct Snapshot {
    std::string phase;
    double time = 0, fraction = 0, rate = 0;
  };

  WorkerOptions options_;
  Output out_;
  SampleStore samples_;  // used by the job thread only
  std::thread thread_;

  std::mutex mutex_;  // guards everything below but the atomics
  std::condition_variable cv_;
  std::deque<Job> queue_;
  bool draining_ = false, aborting_ = false;
  std::string current_;
  Clock::time_point started_, last_progress_;
  Snapshot snapshot_;
  std::atomic<bool> cancel_{false};
  std::atomic<bool> finished_{false};
  std::atomic<bool> shutdown_{false};
};

}  // namespace

int run_worker(const WorkerOptions& options) {
  if (::pipe(g_wake) != 0) {
    std::perror("talus-engine worker: pipe");
    return 1;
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
  Worker worker(options);
  return worker.serve();
}

}  // namespace talus::app
