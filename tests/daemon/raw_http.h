// Raw HTTP on the loopback, for the tests that need what a client library hides: partial and
// trickled requests, idle sockets, the source address of a connection.
#pragma once
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <string>

namespace talus::test {

// A socket connected to 127.0.0.1:port, from `from` (another loopback address such as
// "127.0.0.2", for a second client) when given; -1 when it cannot connect.
inline int connect_loopback(int port, const char* from = nullptr) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (from) {
    sockaddr_in src{};
    src.sin_family = AF_INET;
    ::inet_pton(AF_INET, from, &src.sin_addr);
    if (::bind(fd, reinterpret_cast<sockaddr*>(&src), sizeof src) != 0) {
      ::close(fd);
      return -1;
    }
  }
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(std::uint16_t(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) return fd;
  ::close(fd);
  return -1;
}

inline bool send_text(int fd, const std::string& text) {
  return ::send(fd, text.data(), text.size(), MSG_NOSIGNAL) == ssize_t(text.size());
}

// What the server sent until it closed the connection, or one whole answer came (by its
// Content-Length), or `wait` seconds passed. `closed` says whether it closed.
inline std::string read_answer(int fd, double wait, bool* closed = nullptr) {
  std::string text;
  if (closed) *closed = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait);
  char buf[4096];
  while (std::chrono::steady_clock::now() < deadline) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) {
      if (closed) *closed = true;
      break;
    }
    text.append(buf, std::size_t(n));
    const std::size_t end = text.find("\r\n\r\n");
    const std::size_t at = text.find("Content-Length: ");
    if (end != std::string::npos && at != std::string::npos && at < end &&
        text.size() >= end + 4 + std::stoul(text.substr(at + 16)))
      break;
  }
  return text;
}

// The status line of an answer ("HTTP/1.1 408 Request Timeout"), or "".
inline std::string status_line(const std::string& answer) { return answer.substr(0, answer.find("\r\n")); }

// The server closed the connection within `wait` seconds (what it sent before is dropped).
inline bool closed_within(int fd, double wait) {
  bool closed = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait);
  while (!closed && std::chrono::steady_clock::now() < deadline) read_answer(fd, 0.2, &closed);
  return closed;
}

}  // namespace talus::test
