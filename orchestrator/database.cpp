// The store's connections: one writer behind a mutex, a pool of readers (database.h).
#include "database.h"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "records.h"
#include "schema.h"

namespace talus::orch {

namespace {

// How long a statement waits for a lock held by another process (e.g. the sqlite3 shell)
// before it fails with SQLITE_BUSY (a StoreError, 503 at the API).
constexpr int kBusyTimeoutMs = 10000;

}  // namespace

Database::Database(const std::string& path, int read_connections, std::uint64_t max_bytes) : path_(path) {
  writer_ = std::make_unique<sql::Connection>(path, true, kBusyTimeoutMs);
  schema::install(*writer_, path);
  if (max_bytes > 0) {
    auto q = writer_->prepare("PRAGMA page_size");
    q.step();
    const std::uint64_t pages = std::max<std::uint64_t>(1, max_bytes / std::uint64_t(q.integer(0)));
    writer_->exec("PRAGMA max_page_count = " + std::to_string(pages));
  }
  for (int i = 0; i < std::max(1, read_connections); ++i) {
    readers_.push_back(std::make_unique<sql::Connection>(path, false, kBusyTimeoutMs));
    readers_.back()->exec("PRAGMA query_only=ON");
    idle_.push_back(readers_.back().get());
  }
}

Database::~Database() = default;

Database::Write::~Write() {
  sql::Error::capture_first(nullptr);
  if (std::uncaught_exceptions() == exceptions_) {
    d_.note_write(true, "");
  } else if (sql::Error::raised_on_this_thread() != errors_) {
    d_.note_write(false, first_error_);
  }
  // (another exception through a write lease says nothing of the store)
}

void Database::note_write(bool ok, const std::string& error) {
  std::lock_guard<std::mutex> lock(health_mutex_);
  const double now = now_seconds();
  if (ok) {
    if (!health_.writable && now - health_.last_failure >= kWritableAfter) {
      health_.writable = true;
      spdlog::info("store {}: writes succeed again ({} failed over {:.0f} s)", path_, health_.failures,
                   health_.last_failure - health_.since);
    }
    return;
  }
  ++health_.failures;
  health_.error = error;
  health_.last_failure = now;
  if (health_.writable) {
    health_.writable = false;
    health_.since = now;
    spdlog::error("store {}: a write failed: {} (logged once; /healthz answers 503 until writes succeed for {:.0f} s)",
                  path_, error, kWritableAfter);
  }
}

Database::WriteHealth Database::write_health() const {
  std::lock_guard<std::mutex> lock(health_mutex_);
  return health_;
}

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
