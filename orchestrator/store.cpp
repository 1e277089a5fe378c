// The store facade (store.h): the file opened once, the queue and the reads over it.
#include "store.h"

#include "database.h"

namespace talus::orch {

Store::Store(const std::string& path, int read_connections, std::uint64_t max_bytes)
    : db_(std::make_unique<Database>(path, read_connections, max_bytes)), queue_(*db_), reads_(*db_), batch_(*db_) {}

StoreHealth Store::health() const {
  const Database::WriteHealth h = db_->write_health();
  return {h.writable, h.error, h.since, h.failures};
}

Store::~Store() = default;

const std::string& Store::path() const { return db_->path(); }

}  // namespace talus::orch
