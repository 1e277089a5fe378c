// The unit tests' talusd API in process (test_api.cpp, test_samples.cpp): a fresh Store in a
// temporary directory, the Api over it without a worker pool, served by talusd's HttpServer on an
// ephemeral port.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include <httplib.h>

#include "server.h"
#include "temp_store.h"
#include "store.h"

namespace talus::test {

using nlohmann::json;

// An empty directory of its own for each name (and process).
inline std::string fresh_dir(const std::string& name) { return scratch_dir("talus-api-" + name).string(); }

// A directory removed with its contents when the test is done with it.
struct RemovedAtEnd {
  std::string path;
  ~RemovedAtEnd() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

// The Api over a fresh Store, served on 127.0.0.1 until destroyed, its directory with it.
class InProcess {
 public:
  explicit InProcess(const std::string& name, api::ApiOptions o = {}, api::HttpLimits http = {})
      : dir_{fresh_dir(name)}, store_(dir_.path + "/talus.db"), api_(store_, nullptr, o), server_(http) {
    api_.install(server_);
    port_ = server_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    while (!server_.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ~InProcess() {
    server_.stop();
    thread_.join();
  }
  httplib::Client client() const { return httplib::Client("127.0.0.1", port_); }
  int port() const { return port_; }
  const api::HttpCounters& counters() const { return server_.counters(); }
  orch::Store& store() { return store_; }
  api::Api& api() { return api_; }

 private:
  RemovedAtEnd dir_;  // first made, last removed: after the store has closed its database
  orch::Store store_;
  api::Api api_;
  api::HttpServer server_;
  int port_ = 0;
  std::thread thread_;
};

inline json body(const httplib::Result& r) { return json::parse(r->body); }

}  // namespace talus::test
