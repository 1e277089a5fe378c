// The store's file and its connections (the layer under the queue and the reads; over sqlite.h
// and schema.h). WAL mode with a busy timeout. Every write goes through the one write connection,
// serialized by a mutex: a Write lease holds that mutex, so the BEGIN IMMEDIATE transaction a
// caller runs on it is never interleaved with another writer of this process and never fails
// half way on a lock. Reads take one of a small pool of read-only (query_only) connections and
// never wait for writers (WAL snapshots). The schema is installed on the writer before any reader
// opens. Proved by tests/daemon/test_store.cpp (Store.ConcurrentReadersAndWritersNeverSeeBusy).
#pragma once
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "sqlite.h"

namespace talus::orch {

class Database {
 public:
  // Opens or creates the file (its directory must exist), installs or checks the schema;
  // max_bytes > 0 caps the file (PRAGMA max_page_count on the writer).
  Database(const std::string& path, int read_connections, std::uint64_t max_bytes = 0);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  const std::string& path() const { return path_; }

  // The write connection, exclusively, for as long as the lease lives. A lease that ends by
  // an SQLite error (disk full, read-only, I/O, busy past the timeout) marks the store
  // unwritable; one that ends normally marks it writable again (write_health).
  class Write {
   public:
    explicit Write(Database& d)
        : d_(d), lock_(d.write_mutex_), c_(*d.writer_), exceptions_(std::uncaught_exceptions()),
          errors_(sql::Error::raised_on_this_thread()) {
      sql::Error::capture_first(&first_error_);
    }
    ~Write();
    Write(const Write&) = delete;
    Write& operator=(const Write&) = delete;
    sql::Connection& operator*() { return c_; }
    sql::Connection* operator->() { return &c_; }

   private:
    Database& d_;
    std::lock_guard<std::mutex> lock_;
    sql::Connection& c_;
    int exceptions_;
    std::uint64_t errors_;
    std::string first_error_;  // the first SQLite error of this lease
  };

  // Whether writes succeed: false from a write lease that ended by an SQLite error until one
  // ends well after kWritableAfter seconds without a failure (on a full disk, small writes may
  // pass between large ones that fail: the state does not flap with them). Each change is
  // logged once, not each failed write.
  static constexpr double kWritableAfter = 10;
  struct WriteHealth {
    bool writable = true;
    std::string error;           // the last failure's SQLite message
    double since = 0;            // [s since the epoch] of the first failure of this spell
    double last_failure = 0;     // [s since the epoch]
    std::uint64_t failures = 0;  // failed write leases since the store opened
  };
  WriteHealth write_health() const;

  // A read-only connection of the pool (waits when all are leased), back to the pool on exit.
  class Read {
   public:
    explicit Read(Database& d) : d_(d), c_(d.acquire()) {}
    ~Read() { d_.release(c_); }
    Read(const Read&) = delete;
    Read& operator=(const Read&) = delete;
    sql::Connection& operator*() { return c_; }
    sql::Connection* operator->() { return &c_; }

   private:
    Database& d_;
    sql::Connection& c_;
  };

  Write write() { return Write(*this); }  // (guaranteed copy elision: the lease is built in place)
  Read read() { return Read(*this); }

 private:
  std::string path_;
  std::mutex write_mutex_;
  mutable std::mutex health_mutex_;
  WriteHealth health_;
  void note_write(bool ok, const std::string& error);
  std::unique_ptr<sql::Connection> writer_;
  std::mutex pool_mutex_;
  std::condition_variable pool_cv_;
  std::vector<std::unique_ptr<sql::Connection>> readers_;
  std::vector<sql::Connection*> idle_;

  sql::Connection& acquire();
  void release(sql::Connection&);
};

}  // namespace talus::orch
