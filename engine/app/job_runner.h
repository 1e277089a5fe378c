// One job of the worker (worker.h): a parsed scene run to its `result` message (metrics, series,
// run info), or to the `error` message its failure maps to (failure.h). Runs on the worker's job
// thread, with the worker's SampleStore; stops at its next check once `cancel` is set.
#pragma once
#include <atomic>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "scene.h"

namespace talus {
class SampleStore;
}

namespace talus::app {

// Where a job stands: phase ("deposition", "impact"), simulated time, fraction of the run,
// particle-steps/s (0 when unknown).
using JobProgress = std::function<void(const char* phase, double time, double fraction, double rate)>;

// threads > 0 overrides the scene's run.threads.
nlohmann::json run_job(const std::string& id, const Scene& scene, int threads, SampleStore& samples,
                       const JobProgress& progress, const std::atomic<bool>& cancel);

}  // namespace talus::app
