# The orchestrator: campaign and calibration specs (validation, expansion), the SQLite store in layers (sqlite,
# schema, database, queue, reads; store.h is the facade), the backend interface and its local
# implementation (worker_pool, worker_process, retry_policy), aggregation (diagrams),
# statistics and the cost model (what a campaign will cost, its ETA).

add_library(talus_orchestrator STATIC
  aggregate.cpp
  calibration.cpp
  calibration_report.cpp
  campaign.cpp
  compression.cpp
  answer.cpp
  batch_tasks.cpp
  command.cpp
  cost_model.cpp
  database.cpp
  job_state.cpp
  location_order.cpp
  mean_stop.cpp
  pilot.cpp
  pilot_store.cpp
  queue.cpp
  reads.cpp
  records.cpp
  retry_policy.cpp
  schema.cpp
  slurm.cpp
  slurm_backend.cpp
  sqlite.cpp
  stats.cpp
  store.cpp
  study_outcomes.cpp
  worker_pool.cpp
  worker_pool_run.cpp
  worker_process.cpp
)
target_include_directories(talus_orchestrator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
talus_precompile(talus_orchestrator <nlohmann/json.hpp>)
target_link_libraries(talus_orchestrator
  PUBLIC talus_common nlohmann_json::nlohmann_json SQLite::SQLite3 spdlog::spdlog Boost::headers
  PRIVATE ZLIB::ZLIB Threads::Threads)
