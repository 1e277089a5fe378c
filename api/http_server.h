// talusd's HTTP server: cpp-httplib's request handling with the limits a service open to many
// clients needs, on each connection (cpp-httplib 0.11 has none of them but a timeout per read):
//   - admission: at most `connections` open at once, `per_client` from one address; one beyond
//     (after a 0.25 s grace for one to end: a client reconnecting at its cap) is answered 503
//     `too_many_connections` (Retry-After: 1) and closed, never queued;
//   - deadlines: a request's line and headers must arrive within `header_seconds` of its first
//     byte, its body within `body_seconds` of its headers; past one, 408 `request_timeout` and
//     the connection is closed (a client trickling a byte a second holds a thread that long, not
//     for ever);
//   - keep-alive: a connection idle `idle_seconds` between requests is closed, and after
//     `keep_alive_requests` requests;
//   - each read and write waits at most `io_seconds` for the peer.
// Connections run on threads of their own (connection_threads.h). Counts for /metrics.
#pragma once
#include <httplib.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>

namespace talus::api {

struct HttpLimits {
  int connections = 256;           // open at once, in all (--http-connections)
  int per_client = 64;             // open at once from one client address (--http-per-client)
  double header_seconds = 10;      // from a request's first byte to the end of its headers
  double body_seconds = 60;        // from the end of its headers to the end of its body
  double idle_seconds = 5;         // a kept-alive connection waiting for its next request
  int keep_alive_requests = 100;   // requests on one connection
  double io_seconds = 10;          // one read or write waiting for the peer
};

// Since the server started.
struct HttpCounters {
  std::atomic<std::int64_t> open{0};               // connections now admitted
  std::atomic<std::int64_t> refused_total{0};      // beyond `connections`
  std::atomic<std::int64_t> refused_client{0};     // beyond `per_client`
  std::atomic<std::int64_t> timed_out{0};          // past a header or body deadline (408)
};

class HttpServer final : public httplib::Server {
 public:
  explicit HttpServer(HttpLimits limits = {});
  const HttpLimits& limits() const { return limits_; }
  const HttpCounters& counters() const { return counters_; }

 private:
  bool process_and_close_socket(socket_t sock) override;
  // The cap a connection would exceed.
  enum class Over { nothing, total, client };
  // Admits a connection from `client` (Over::nothing), or says which cap it is over.
  Over admit(const std::string& client);
  void leave(const std::string& client);

  const HttpLimits limits_;
  HttpCounters counters_;
  std::mutex mutex_;
  std::condition_variable left_;  // a connection left: one waiting to be admitted may fit
  std::map<std::string, int> by_client_;
  std::atomic<std::int64_t> refusal_logged_{0}, timeout_logged_{0};  // when last logged (steady clock)
};

}  // namespace talus::api
