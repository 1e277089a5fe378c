// The store's file and its connections (the layer under the queue and the reads; over sqlite.h
// and schema.h). WAL mode with a busy timeout. Every write goes through the one write connection,
// serialized by a mutex: a Write lease holds that mutex, so the BEGIN IMMEDIATE transaction a
// caller runs on it is never interleaved with another writer of this process and never fails
// half way on a lock. Reads take one of a small pool of read-only (query_only) connections and
// never wait for writers (WAL snapshots). The schema is installed on the writer before any reader
// opens. Proved by tests/daemon/test_store.cpp (Store.ConcurrentReadersAndWritersNeverSeeBusy).
#pragma once
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "sqlite.h"

namespace talus::orch {

class Database {
 public:
  // Opens or creates the file (its directory must exist), installs or checks the schema.
  Database(const std::string& path, int read_connections);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  const std::string& path() const { return path_; }

  // The write connection, exclusively, for as long as the lease lives.
  class Write {
   public:
    explicit Write(Database& d) : lock_(d.write_mutex_), c_(*d.writer_) {}
    sql::Connection& operator*() { return c_; }
    sql::Connection* operator->() { return &c_; }

   private:
    std::lock_guard<std::mutex> lock_;
    sql::Connection& c_;
  };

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

  Write write() { return Write(*this); }
  Read read() { return Read(*this); }

 private:
  std::string path_;
  std::mutex write_mutex_;
  std::unique_ptr<sql::Connection> writer_;
  std::mutex pool_mutex_;
  std::condition_variable pool_cv_;
  std::vector<std::unique_ptr<sql::Connection>> readers_;
  std::vector<sql::Connection*> idle_;

  sql::Connection& acquire();
  void release(sql::Connection&);
};

}  // namespace talus::orch
