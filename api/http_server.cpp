// talusd's HTTP server: admission, deadlines and keep-alive around cpp-httplib's request
// handling (http_server.h).
#include "http_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>

#include "connection_threads.h"
#include "router.h"

namespace talus::api {

namespace {

using Clock = std::chrono::steady_clock;

// Threads beyond `connections` for the connections being refused (each ends at once).
constexpr std::size_t kRefusingThreads = 32;
// How often a connection waiting for a request looks whether the server is stopping.
constexpr double kStopCheckSeconds = 0.25;
// How long a closing connection waits for its client to close after the last answer, so that
// unread bytes do not reset the connection before the client read the answer.
constexpr double kLingerSeconds = 0.5;
// How long a connection over a cap waits for one to end before it is refused.
constexpr double kAdmitGraceSeconds = 0.25;
// Refusals and timeouts are logged at most this often (/metrics counts every one).
constexpr double kLogEverySeconds = 10;

double seconds_until(Clock::time_point t) { return std::chrono::duration<double>(t - Clock::now()).count(); }

Clock::time_point after(double seconds) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

// Waits up to `seconds` for `events` on fd; true when they came (or the peer hung up).
bool wait_for(int fd, short events, double seconds) {
  const Clock::time_point until = after(std::max(0.0, seconds));
  for (;;) {
    pollfd p{fd, events, 0};
    const int ms = int(std::ceil(std::max(0.0, seconds_until(until)) * 1000));
    const int r = ::poll(&p, 1, ms);
    if (r > 0) return true;
    if (r == 0 || errno != EINTR) return false;
  }
}

std::string address_text(const sockaddr_storage& a, int* port) {
  char text[INET6_ADDRSTRLEN] = "";
  if (a.ss_family == AF_INET) {
    const auto& v4 = reinterpret_cast<const sockaddr_in&>(a);
    ::inet_ntop(AF_INET, &v4.sin_addr, text, sizeof text);
    if (port) *port = ntohs(v4.sin_port);
  } else if (a.ss_family == AF_INET6) {
    const auto& v6 = reinterpret_cast<const sockaddr_in6&>(a);
    ::inet_ntop(AF_INET6, &v6.sin6_addr, text, sizeof text);
    if (port) *port = ntohs(v6.sin6_port);
  }
  return text;
}

std::string peer_address(int fd, int* port = nullptr) {
  sockaddr_storage a{};
  socklen_t n = sizeof a;
  if (::getpeername(fd, reinterpret_cast<sockaddr*>(&a), &n) != 0) return "";
  return address_text(a, port);
}

std::string local_address(int fd, int* port) {
  sockaddr_storage a{};
  socklen_t n = sizeof a;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n) != 0) return "";
  return address_text(a, port);
}

std::string seconds_text(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%g s", s);
  return text;
}

// Writes all of `text`, each write waiting at most `seconds` for the peer; false if it could not.
bool send_all(int fd, const std::string& text, double seconds) {
  std::size_t sent = 0;
  while (sent < text.size()) {
    if (!wait_for(fd, POLLOUT, seconds)) return false;
    const ssize_t n = ::send(fd, text.data() + sent, text.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    sent += std::size_t(n);
  }
  return true;
}

// An answer written by the server itself (a refusal, a timeout), closing the connection.
std::string raw_answer(const ApiError& e, bool retry_after) {
  const std::string body = error_body(e);
  return "HTTP/1.1 " + std::to_string(e.status) + " " + reason_phrase(e.status) +
         "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
         (retry_after ? "\r\nRetry-After: 1" : "") + "\r\nConnection: close\r\n\r\n" + body;
}

// Ends the connection: our side first, then what the client still sends is read and dropped
// until it closes (at most kLingerSeconds), then the socket.
void close_gently(int fd) {
  ::shutdown(fd, SHUT_WR);
  const Clock::time_point until = after(kLingerSeconds);
  std::array<char, 4096> sink{};
  while (wait_for(fd, POLLIN, seconds_until(until))) {
    const ssize_t n = ::recv(fd, sink.data(), sink.size(), MSG_DONTWAIT);
    if (n == 0 || (n < 0 && errno != EINTR && errno != EAGAIN)) break;
  }
  ::close(fd);
}

// Logs `what` unless it was logged less than kLogEverySeconds ago.
void log_now_and_then(std::atomic<std::int64_t>& last_ns, const std::string& what) {
  const std::int64_t now = Clock::now().time_since_epoch().count();
  std::int64_t last = last_ns.load();
  const auto every = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kLogEverySeconds)).count();
  if (last != 0 && now - last < every) return;
  if (last_ns.compare_exchange_strong(last, now)) spdlog::warn("http: {}", what);
}

// One connection's stream: cpp-httplib reads its requests and writes its answers through it.
// Reads are buffered; each waits for the client at most io_seconds and never past the request's
// deadline (its headers', then its body's): then the stream answers 408 itself and ends.
class ConnectionStream final : public httplib::Stream {
 public:
  ConnectionStream(int fd, const HttpLimits& limits, HttpCounters& counters, std::atomic<std::int64_t>& logged)
      : fd_(fd), limits_(limits), counters_(counters), logged_(logged) {}

  // A request starts (its first byte is here or buffered): its headers are due.
  void begin_request() {
    deadline_ = after(limits_.header_seconds);
    in_body_ = false;
    tail_ = 0;
  }
  bool buffered() const { return at_ < end_; }
  bool expired() const { return expired_; }

  bool is_readable() const override { return buffered() || wait_for(fd_, POLLIN, wait_limit()); }
  bool is_writable() const override { return !expired_ && wait_for(fd_, POLLOUT, limits_.io_seconds); }

  ssize_t read(char* ptr, size_t size) override {
    if (expired_) return -1;
    if (!buffered()) {
      if (!wait_for(fd_, POLLIN, wait_limit())) {
        expire();
        return -1;
      }
      ssize_t n;
      do n = ::recv(fd_, buf_.data(), buf_.size(), 0);
      while (n < 0 && errno == EINTR);
      if (n <= 0) return n;  // 0: the client closed
      at_ = 0;
      end_ = std::size_t(n);
    }
    const std::size_t n = std::min(size, end_ - at_);
    std::memcpy(ptr, buf_.data() + at_, n);
    at_ += n;
    if (!in_body_) find_headers_end(ptr, n);
    return ssize_t(n);
  }

  ssize_t write(const char* ptr, size_t size) override {
    if (expired_ || !wait_for(fd_, POLLOUT, limits_.io_seconds)) return -1;
    ssize_t n;
    do n = ::send(fd_, ptr, size, MSG_NOSIGNAL);
    while (n < 0 && errno == EINTR);
    return n;
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override { ip = peer_address(fd_, &port); }
  void get_local_ip_and_port(std::string& ip, int& port) const override { ip = local_address(fd_, &port); }
  socket_t socket() const override { return fd_; }

 private:
  // The longest a read may wait now: io_seconds, and not past the deadline.
  double wait_limit() const { return std::min(limits_.io_seconds, seconds_until(deadline_)); }

  // The bytes just handed out: at an empty line the headers end and the body's deadline starts.
  void find_headers_end(const char* p, std::size_t n) {
    for (std::size_t i = 0; i < n && !in_body_; ++i) {
      tail_ = (tail_ << 8) | static_cast<unsigned char>(p[i]);
      if (tail_ == 0x0d0a0d0a || (tail_ & 0xffff) == 0x0a0a) {
        in_body_ = true;
        deadline_ = after(limits_.body_seconds);
      }
    }
  }

  // The request did not arrive in time: 408, and nothing more on this connection.
  void expire() {
    const bool late = seconds_until(deadline_) <= 0;
    const std::string what =
        late ? (in_body_ ? "the body did not arrive within " + seconds_text(limits_.body_seconds) + " of the headers"
                         : "the request line and headers did not arrive within " + seconds_text(limits_.header_seconds))
             : "no byte of the request for " + seconds_text(limits_.io_seconds);
    ++counters_.timed_out;
    log_now_and_then(logged_, "request from " + peer_address(fd_) + " timed out: " + what + " (" +
                                           std::to_string(counters_.timed_out.load()) + " so far)");
    send_all(fd_, raw_answer({408, "request_timeout", what}, false), limits_.io_seconds);
    expired_ = true;
  }

  const int fd_;
  const HttpLimits& limits_;
  HttpCounters& counters_;
  std::atomic<std::int64_t>& logged_;  // when a timeout was last logged
  std::array<char, 4096> buf_{};
  std::size_t at_ = 0, end_ = 0;
  Clock::time_point deadline_ = Clock::now();
  bool in_body_ = false, expired_ = false;
  std::uint32_t tail_ = 0;  // the last four bytes handed out
};

}  // namespace

HttpServer::HttpServer(HttpLimits limits) : limits_(limits) {
  const std::size_t threads = std::size_t(std::max(1, limits_.connections)) + kRefusingThreads;
  new_task_queue = [threads] { return new ConnectionThreads(threads); };
  // An answer's header and body go out in two writes: without TCP_NODELAY the second waits for
  // the client's delayed ACK (40 ms: every kept-alive request took 44 ms under wrk).
  set_tcp_nodelay(true);
}

HttpServer::Over HttpServer::admit(const std::string& client) {
  std::unique_lock<std::mutex> lock(mutex_);
  auto mine = [&] {
    const auto it = by_client_.find(client);
    return it == by_client_.end() ? 0 : it->second;
  };
  auto fits = [&] { return counters_.open.load() < limits_.connections && mine() < limits_.per_client; };
  // A client at its cap that closes a connection and opens the next (a kept-alive connection at
  // its last request) may be here before the old one's thread has left: a short grace, not a 503.
  if (!fits() && !left_.wait_for(lock, std::chrono::duration<double>(kAdmitGraceSeconds), fits)) {
    const bool total = counters_.open.load() >= limits_.connections;
    ++(total ? counters_.refused_total : counters_.refused_client);
    return total ? Over::total : Over::client;
  }
  ++by_client_[client];
  ++counters_.open;
  return Over::nothing;
}

void HttpServer::leave(const std::string& client) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = by_client_.find(client);
    if (it != by_client_.end() && --it->second <= 0) by_client_.erase(it);
    --counters_.open;
  }
  left_.notify_all();
}

bool HttpServer::process_and_close_socket(socket_t sock) {
  const std::string client = peer_address(sock);
  if (const Over over = admit(client); over != Over::nothing) {
    const bool total = over == Over::total;
    const std::string why =
        total ? std::to_string(limits_.connections) + " connections are open, the most talusd serves at once"
              : std::to_string(limits_.per_client) + " connections are open from " + client +
                    ", the most one client may have";
    log_now_and_then(refusal_logged_, "refused a connection from " + client + ": " + why);
    send_all(sock, raw_answer({503, "too_many_connections", why + "; retry when one ends"}, true), limits_.io_seconds);
    close_gently(sock);
    return true;
  }
  bool ok = true;
  {
    ConnectionStream stream(sock, limits_, counters_, timeout_logged_);
    // Waits for the next request's first byte, looking now and then whether the server stops.
    auto next_request = [&] {
      if (stream.buffered()) return true;
      const Clock::time_point until = after(limits_.idle_seconds);
      while (svr_sock_ != INVALID_SOCKET) {
        const double left = seconds_until(until);
        if (left <= 0) return false;
        if (wait_for(sock, POLLIN, std::min(left, kStopCheckSeconds))) return true;
      }
      return false;
    };
    for (int n = limits_.keep_alive_requests; n > 0 && next_request(); --n) {
      stream.begin_request();
      bool closed = false;
      ok = process_request(stream, n == 1, closed, nullptr);
      if (!ok || closed || stream.expired()) break;
    }
  }
  leave(client);
  close_gently(sock);
  return ok;
}

}  // namespace talus::api
