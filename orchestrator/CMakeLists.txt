# The orchestrator: campaign specs (validation, expansion), the SQLite store and job queue, the
# supervised pool of talus-engine workers, aggregation (diagrams) and statistics.

# The campaign schema and the OpenAPI document compiled into talusd (no dependence on the
# working directory): talusd_assets.h, regenerated whenever one of them changes.
talus_embed_texts(talusd_assets.h talus::assets
  "kCampaignSchema=${PROJECT_SOURCE_DIR}/schemas/campaign.schema.json"
  "kOpenApi=${PROJECT_SOURCE_DIR}/schemas/openapi.yaml")

add_library(talus_orchestrator STATIC
  aggregate.cpp
  campaign.cpp
  scheduler.cpp
  sqlite.cpp
  stats.cpp
  store.cpp
)
target_include_directories(talus_orchestrator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(talus_orchestrator
  PUBLIC talus_scene_json nlohmann_json::nlohmann_json SQLite::SQLite3 spdlog::spdlog Boost::headers
  PRIVATE ZLIB::ZLIB Threads::Threads)
