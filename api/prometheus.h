// GET /metrics: the Prometheus text exposition (format 0.0.4) of talusd. Jobs by state, queue
// depth, campaigns, results, simulated particle-steps, rebuilt samples and whether it can write
// from the store; worker slots by state,
// throughput and worker/job events from the backend (when there is one); HTTP requests by
// route, method and status and their latency histogram from the request log.
#pragma once
#include <string>

#include "backend.h"
#include "http_server.h"
#include "records.h"
#include "router.h"

namespace talus::api {

// backend and http may be null (no worker families, no connection families).
std::string prometheus_text(const orch::StoreStats& store, const orch::StoreHealth& health,
                            const orch::Backend* backend, const RequestLog::Table& requests,
                            const HttpCounters* http);

}  // namespace talus::api
