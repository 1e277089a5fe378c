// The store facade (store.h): the file opened once, the queue and the reads over it.
#include "store.h"

namespace talus::orch {

Store::Store(const std::string& path, int read_connections)
    : db_(path, read_connections), queue_(db_), reads_(db_) {}

}  // namespace talus::orch
