// talusd: the Talus daemon (SERVICE.md). Holds the HTTP API and the orchestrator: campaigns in
// SQLite under the data directory, a supervised pool of `talus-engine worker` processes.
//
//   talusd [--listen 127.0.0.1:8080] [--data-dir ./var] [--workers N] [--engine PATH]
//          [--token T | --token-file F] [--log-level info] [--config talusd.toml] ...
//
// SIGTERM / SIGINT: stop accepting requests, shut the workers down (their jobs go back to the
// queue), exit 0. SIGKILL at any moment loses nothing: the next start requeues what was running.
#include <fcntl.h>
#include <httplib.h>
#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <netinet/in.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include "scheduler.h"
#include "server.h"
#include "store.h"

#ifndef TALUS_VERSION
#define TALUS_VERSION "unknown"
#endif

namespace fs = std::filesystem;

namespace {

// The engine next to this executable (build tree: build/api/talusd and build/engine/talus-engine;
// installed: both in one bin directory), else talus-engine on PATH.
std::string default_engine() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (const fs::path& p : {self.parent_path() / "talus-engine", self.parent_path().parent_path() / "engine" / "talus-engine"})
      if (::access(p.c_str(), X_OK) == 0) return p.string();
  }
  return "talus-engine";
}

// cpp-httplib (Debian's 0.11 build) listens with a backlog of 5, compiled into the library: a
// burst of connections overflows the accept queue and some clients then wait out SYN-ACK
// retries (a minute). Linux lets listen() on a listening socket change its backlog; find ours.
void widen_backlog(int port, int backlog) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc/self/fd", ec)) {
    int fd = -1;
    try {
      fd = std::stoi(e.path().filename().string());
    } catch (...) {
      continue;
    }
    int listening = 0;
    socklen_t len = sizeof listening;
    if (::getsockopt(fd, SOL_SOCKET, SO_ACCEPTCONN, &listening, &len) != 0 || !listening) continue;
    sockaddr_storage addr{};
    socklen_t alen = sizeof addr;
    if (::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &alen) != 0) continue;
    int p = -1;
    if (addr.ss_family == AF_INET) p = ntohs(reinterpret_cast<sockaddr_in*>(&addr)->sin_port);
    else if (addr.ss_family == AF_INET6) p = ntohs(reinterpret_cast<sockaddr_in6*>(&addr)->sin6_port);
    if (p == port && ::listen(fd, backlog) == 0) spdlog::debug("listen backlog of fd {} set to {}", fd, backlog);
  }
}

// An executable's absolute path (searching PATH for a bare name); "" when not found.
std::string resolve_executable(const std::string& name) {
  if (name.find('/') != std::string::npos) return ::access(name.c_str(), X_OK) == 0 ? fs::absolute(name).string() : "";
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const fs::path p = fs::path(dirs.substr(start, end - start)) / name;
    if (::access(p.c_str(), X_OK) == 0) return fs::absolute(p).string();
    start = end + 1;
  }
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"talusd: campaigns of DEM boulder-impact simulations over HTTP (SERVICE.md)"};
  app.set_config("--config", "", "config file (TOML: key = value with the long option names)");
  std::string listen = "127.0.0.1:8080";
  std::string data_dir = "./var";
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  int workers = int(cores);
  int worker_threads = 0;
  std::string engine = default_engine();
  std::string token, token_file;
  std::string log_level = "info";
  std::string port_file;
  std::string cache_dir;
  std::size_t max_jobs = 20000;
  std::size_t max_body = 1u << 20;
  int max_attempts = 3;
  double progress_timeout = 60, backoff = 1, cancel_grace = 10;
  int http_threads = 16;
  double confidence = 0.95;
  app.add_option("--listen", listen, "address:port to listen on (port 0: any free port)")->capture_default_str();
  app.add_option("--data-dir", data_dir, "data directory: talus.db (SQLite), cache/ (samples), logs/")->capture_default_str();
  app.add_option("--cache-dir", cache_dir, "sample cache passed to the workers (default: <data-dir>/cache)");
  app.add_option("--workers", workers, "engine worker processes")->capture_default_str()->check(CLI::Range(1, 1024));
  app.add_option("--worker-threads", worker_threads, "threads per worker (0: cores / workers, at least 1)")
      ->capture_default_str()->check(CLI::Range(0, 1024));
  app.add_option("--engine", engine, "talus-engine executable")->capture_default_str();
  app.add_option("--token", token, "bearer token required for mutating requests (POST)")->envname("TALUS_TOKEN");
  app.add_option("--token-file", token_file, "file holding the bearer token (first line)");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, critical, off")
      ->capture_default_str()->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  app.add_option("--port-file", port_file, "write the bound port to this file once listening");
  app.add_option("--max-jobs", max_jobs, "most jobs one campaign may expand to")->capture_default_str();
  app.add_option("--max-body", max_body, "largest request body [bytes]")->capture_default_str();
  app.add_option("--max-attempts", max_attempts, "attempts of a job (crash, hang, internal error) before it fails")
      ->capture_default_str()->check(CLI::Range(1, 100));
  app.add_option("--progress-timeout", progress_timeout, "seconds without a line from a busy worker before it is killed")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--retry-backoff", backoff, "seconds before a retry (doubles each attempt)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--cancel-grace", cancel_grace, "seconds a worker has to answer a cancel before it is killed")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--http-threads", http_threads, "HTTP worker threads")->capture_default_str()->check(CLI::Range(1, 1024));
  app.add_option("--confidence", confidence, "default confidence C of the stats CI")
      ->capture_default_str()->check(CLI::Range(0.5, 0.9999));
  CLI11_PARSE(app, argc, argv);

  auto logger = spdlog::stderr_color_mt("talusd");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");

  if (!token_file.empty()) {
    std::ifstream f(token_file);
    if (!f || !std::getline(f, token) || token.empty()) {
      spdlog::critical("--token-file {}: cannot read a token", token_file);
      return 2;
    }
  }
  const auto colon = listen.rfind(':');
  if (colon == std::string::npos) {
    spdlog::critical("--listen {}: expected address:port", listen);
    return 2;
  }
  const std::string host = listen.substr(0, colon);
  int port = 0;
  try {
    port = std::stoi(listen.substr(colon + 1));
  } catch (...) {
    port = -1;
  }
  if (port < 0 || port > 65535) {
    spdlog::critical("--listen {}: bad port", listen);
    return 2;
  }
  const std::string engine_path = resolve_executable(engine);
  if (engine_path.empty()) {
    spdlog::critical("--engine {}: no such executable", engine);
    return 2;
  }

  std::error_code ec;
  const fs::path data = fs::absolute(data_dir);
  const fs::path cache = cache_dir.empty() ? data / "cache" : fs::absolute(cache_dir);
  for (const fs::path& dir : {data, cache, data / "logs"}) {
    fs::create_directories(dir, ec);
    if (ec) {
      spdlog::critical("{}: {}", dir.string(), ec.message());
      return 2;
    }
  }
  // One daemon per data directory.
  const int lock_fd = ::open((data / "talusd.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd < 0 || ::flock(lock_fd, LOCK_EX | LOCK_NB) != 0) {
    spdlog::critical("data directory {} is in use by another talusd", data.string());
    return 2;
  }

  // Signals: blocked in every thread, taken by one waiting thread.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  ::signal(SIGPIPE, SIG_IGN);

  try {
    talus::orch::Store store((data / "talus.db").string(), 8);
    const int requeued = store.recover();
    if (requeued > 0) spdlog::warn("recovery: {} jobs left running by the previous daemon requeued", requeued);

    talus::orch::PoolOptions po;
    po.engine = engine_path;
    po.cache_dir = cache.string();
    po.log_dir = (data / "logs").string();
    po.workers = workers;
    po.threads_per_worker = worker_threads > 0 ? worker_threads : std::max(1, int(cores) / workers);
    po.progress_timeout = progress_timeout;
    po.max_attempts = max_attempts;
    po.backoff = backoff;
    po.cancel_grace = cancel_grace;
    talus::orch::WorkerPool pool(store, po);

    talus::api::ApiOptions ao;
    ao.token = token;
    ao.max_body = max_body;
    ao.limits.max_jobs = max_jobs;
    ao.confidence = confidence;
    ao.version = TALUS_VERSION;
    talus::api::Api api(store, &pool, ao);

    httplib::Server server;
    server.new_task_queue = [http_threads] { return new httplib::ThreadPool(std::size_t(http_threads)); };
    server.set_keep_alive_max_count(100);
    server.set_keep_alive_timeout(5);
    server.set_read_timeout(30, 0);
    server.set_write_timeout(30, 0);
    api.install(server);

    int bound = port;
    if (port == 0) bound = server.bind_to_any_port(host);
    else if (!server.bind_to_port(host, port)) bound = -1;
    if (bound <= 0) {
      spdlog::critical("cannot listen on {}:{}", host, port);
      return 2;
    }
    widen_backlog(bound, 1024);
    if (!port_file.empty()) {
      const std::string tmp = port_file + ".tmp";
      std::ofstream(tmp) << bound << "\n";
      fs::rename(tmp, port_file, ec);
    }
    pool.start();
    spdlog::info("talusd {} listening on http://{}:{} (data {}, {} workers x {} threads, engine {}{})", TALUS_VERSION,
                 host, bound, data.string(), po.workers, po.threads_per_worker, engine_path,
                 token.empty() ? "" : ", token required for POST");

    std::thread signals([&] {
      int sig = 0;
      sigwait(&stop_signals, &sig);
      spdlog::info("signal {}: shutting down", sig);
      server.stop();
    });
    server.listen_after_bind();
    if (server.is_running()) server.stop();
    // listen_after_bind returns on stop (from the signal thread) or on failure; make sure the
    // signal thread ends either way.
    ::kill(::getpid(), SIGTERM);
    signals.join();
    pool.stop();
    spdlog::info("stopped");
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
  return 0;
}
