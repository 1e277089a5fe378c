# The orchestrator: campaign specs (validation, expansion), the SQLite store and job queue, the
# supervised pool of talus-engine workers, aggregation (diagrams) and statistics.

add_library(talus_orchestrator STATIC
  aggregate.cpp
  campaign.cpp
  job_state.cpp
  scheduler.cpp
  sqlite.cpp
  stats.cpp
  store.cpp
)
target_include_directories(talus_orchestrator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(talus_orchestrator
  PUBLIC talus_common nlohmann_json::nlohmann_json SQLite::SQLite3 spdlog::spdlog Boost::headers
  PRIVATE ZLIB::ZLIB Threads::Threads)
