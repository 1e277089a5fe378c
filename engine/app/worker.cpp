// `talus-engine worker` (worker.h): the main loop (stdin lines, signals, heartbeats), the job
// queue and its thread. The channel (lines in and out, errors, wake-up) is worker_channel.h,
// what a line asks for is request.h, running one job is job_runner.h.
#include "worker.h"

#include <omp.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string_view>
#include <thread>

#include "common/json_pointer.h"
#include "common/protocol.h"
#include "job_runner.h"
#include "request.h"
#include "scene.h"
#include "scenes/sample_io.h"
#include "worker_channel.h"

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

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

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
    LineReader reader(kMaxLine);
    bool eof = false;
    while (!should_stop()) {
      pollfd fds[2] = {{wake_fd(), POLLIN, 0}, {STDIN_FILENO, POLLIN, 0}};
      const int n = ::poll(fds, eof ? 1 : 2, 200);
      if (n < 0 && errno != EINTR) {
        note("poll failed: %s", std::strerror(errno));
        abort_all("internal error");
        break;
      }
      if (n > 0 && (fds[0].revents & POLLIN)) drain_wake();
      if (n > 0 && !eof && (fds[1].revents & (POLLIN | POLLHUP | POLLERR))) eof = read_input(reader);
      heartbeat();
    }
    thread_.join();
    return out_.broken() ? 1 : 0;
  }

 private:
  // --- main thread ---

  // SIGTERM, shutdown or a closed stdout: cancel everything and stop; end of input: stop once
  // the job thread has served the queue.
  bool should_stop() {
    const char *what, *why;  // for the log, for the cancelled jobs
    if (terminate_requested()) {
      what = "SIGTERM", why = "terminated by SIGTERM";
    } else if (shutdown_) {
      what = "shutdown", why = "worker shut down";
    } else if (out_.broken()) {
      what = why = "stdout closed";
    } else {
      return finished_;  // end of input, every queued job served
    }
    note("%s: cancelling and exiting", what);
    abort_all(why);
    return true;
  }

  // Reads what stdin has and serves its complete lines; true at end of input.
  bool read_input(LineReader& reader) {
    char chunk[1 << 16];
    const ssize_t got = ::read(STDIN_FILENO, chunk, sizeof chunk);
    if (got > 0) {
      reader.feed(
          std::string_view(chunk, std::size_t(got)),
          [this](std::string line) {
            handle_line(line);
            return !shutdown_;  // nothing after a shutdown is served
          },
          [this] {
            out_.send(error_message(nullptr, protocol::ErrorCode::invalid_message,
                                    "line longer than " + std::to_string(kMaxLine >> 20) + " MiB"));
          });
      return false;
    }
    if (got < 0 && (errno == EINTR || errno == EAGAIN)) return false;
    if (auto last = reader.finish()) handle_line(*last);
    note("end of input: finishing the queued jobs");
    std::lock_guard<std::mutex> lock(mutex_);
    draining_ = true;
    cv_.notify_all();
    return true;
  }

  // A line from talusd: nothing, an error sent back, or a request served (request.h).
  void handle_line(const std::string& line) {
    Request r = read_request(line);
    const bool reached = r.kind == Request::Kind::run || (r.kind == Request::Kind::error && !r.job.empty());
    if (reached) out_.send(progress_message(r.job, protocol::kPhaseReceived, 0, 0, 0, 0));  // the run reached this worker
    switch (r.kind) {
      case Request::Kind::blank: break;
      case Request::Kind::error: out_.send(r.error); break;
      case Request::Kind::shutdown: shutdown_ = true; break;
      case Request::Kind::cancel: cancel_job(r.job); break;
      case Request::Kind::run: {
        std::lock_guard<std::mutex> lock(mutex_);
        queue_.push_back(Job{std::move(r.job), std::move(r.scene)});
        cv_.notify_all();
        break;
      }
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
    out_.send(progress_message(current_, snapshot_.phase, snapshot_.time, snapshot_.fraction, snapshot_.rate,
                               seconds(now - started_)));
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
        // An impact prepares its sample first (deposited, or loaded from the cache): talusd holds
        // other workers off a sample until its first job says `impact`.
        snapshot_ = {job.scene.kind == SceneKind::impact ? protocol::kPhaseDeposition : kind_name(job.scene.kind), 0, 0, 0};
      }
      note("job %s: %s", job.id.c_str(), kind_name(job.scene.kind));
      const json reply = execute(job);
      if (const json* why = common::lookup(reply, std::string("/run/sample/") + protocol::kRejectedCacheFile); why && why->is_string())
        note("job %s: the sample's cache file was refused (%s): deposited again", job.id.c_str(),
             why->get<std::string>().c_str());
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
    return run_job(
        job.id, job.scene, options_.threads, job_output_dir(options_.outputs, job.id), samples_,
        [this](const char* phase, double time, double fraction, double rate) {
          progress(phase, time, fraction, rate);
        },
        cancel_);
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
  if (!install_wake_pipe()) return 1;
  Worker worker(options);
  return worker.serve();
}

}  // namespace talus::app
