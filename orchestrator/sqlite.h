// A thin RAII layer over the SQLite C API: connections, prepared statements with typed binds and
// columns, and errors as exceptions carrying the SQLite result code.
#pragma once
#include "store_error.h"
#include <sqlite3.h>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace talus::orch::sql {

class Error : public StoreError {
 public:
  Error(int code, const std::string& what);
  int code() const { return code_; }  // primary SQLite result code (SQLITE_BUSY, ...)

  // The errors raised on this thread so far: a write lease tells from them whether the exception
  // that ends it is the store's (database.h). While `first` is set (a lease's), the first error
  // raised on this thread is also written there (later ones, e.g. a failed ROLLBACK, are not).
  static std::uint64_t raised_on_this_thread();
  static void capture_first(std::string* first);

 private:
  int code_;
};

struct Blob {
  std::string bytes;
};

class Statement;

class Connection {
 public:
  // Opens (creating when asked) a database file; sets WAL mode, the busy timeout and foreign keys.
  Connection(const std::string& path, bool create, int busy_timeout_ms);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  void exec(const std::string& sql);  // one or more statements, no results
  Statement prepare(std::string_view sql);
  std::int64_t changes() const;
  sqlite3* handle() const { return db_; }

 private:
  sqlite3* db_ = nullptr;
};

class Statement {
 public:
  Statement(sqlite3* db, std::string_view sql);
  ~Statement();
  Statement(Statement&& o) noexcept : db_(o.db_), st_(o.st_) { o.st_ = nullptr; }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, std::nullptr_t);
  Statement& bind(int i, std::int64_t v);
  Statement& bind(int i, int v) { return bind(i, std::int64_t(v)); }
  Statement& bind(int i, std::size_t v) { return bind(i, std::int64_t(v)); }
  Statement& bind(int i, double v);
  Statement& bind(int i, std::string_view v);
  Statement& bind(int i, const std::string& v) { return bind(i, std::string_view(v)); }
  Statement& bind(int i, const char* v) { return bind(i, std::string_view(v)); }
  Statement& bind(int i, const Blob& v);
  template <class T>
  Statement& bind(int i, const std::optional<T>& v) {
    return v ? bind(i, *v) : bind(i, nullptr);
  }
  template <class... A>
  Statement& bind_all(const A&... a) {
    int i = 0;
    (bind(++i, a), ...);
    return *this;
  }

  bool step();  // true: a row is ready; false: done
  void run() {
    while (step()) {
    }
  }
  void reset();

  bool is_null(int c) const;
  std::int64_t integer(int c) const;
  double real(int c) const;  // NaN for NULL
  std::string text(int c) const;
  std::string blob(int c) const;
  std::optional<std::string> optional_text(int c) const;

 private:
  sqlite3* db_;
  sqlite3_stmt* st_ = nullptr;
};

// BEGIN IMMEDIATE (takes the write lock at once, so a transaction never fails half way on a
// lock), COMMIT on commit(), ROLLBACK when destroyed uncommitted.
class Transaction {
 public:
  explicit Transaction(Connection& c, bool immediate = true);
  ~Transaction();
  void commit();

 private:
  Connection& c_;
  bool done_ = false;
};

}  // namespace talus::orch::sql
