// The store's connections: one writer behind a mutex, a pool of readers (database.h).
#include "database.h"

#include <algorithm>

#include "schema.h"

namespace talus::orch {

namespace {

// How long a statement waits for a lock held by another process (e.g. the sqlite3 shell)
// before it fails with SQLITE_BUSY (a StoreError, 503 at the API).
constexpr int kBusyTimeoutMs = 10000;

}  // namespace

Database::Database(const std::string& path, int read_connections) : path_(path) {
  writer_ = std::make_unique<sql::Connection>(path, true, kBusyTimeoutMs);
  schema::install(*writer_, path);
  for (int i = 0; i < std::max(1, read_connections); ++i) {
    readers_.push_back(std::make_unique<sql::Connection>(path, false, kBusyTimeoutMs));
    readers_.back()->exec("PRAGMA query_only=ON");
    idle_.push_back(readers_.back().get());
  }
}

Database::~Database() = default;

sql::Connection& Database::acquire() {
  std::unique_lock<std::mutex> lock(pool_mutex_);
  pool_cv_.wait(lock, [&] { return !idle_.empty(); });
  sql::Connection* c = idle_.back();
  idle_.pop_back();
  return *c;
}

void Database::release(sql::Connection& c) {
  {
    std::lock_guard<std::mutex> lock(pool_mutex_);
    idle_.push_back(&c);
  }
  pool_cv_.notify_one();
}

}  // namespace talus::orch
