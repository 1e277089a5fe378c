// The store facade (store.h): the file opened once, the queue and the reads over it.
#include "store.h"

#include "database.h"

namespace talus::orch {

Store::Store(const std::string& path, int read_connections)
    : db_(std::make_unique<Database>(path, read_connections)), queue_(*db_), reads_(*db_), batch_(*db_) {}

Store::~Store() = default;

const std::string& Store::path() const { return db_->path(); }

}  // namespace talus::orch
