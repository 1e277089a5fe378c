// Temporary: WorkerPool moved to worker_pool.h (the backend interface is backend.h). Kept only
// until api/ and the tests include worker_pool.h; then deleted.
#pragma once
#include "worker_pool.h"
