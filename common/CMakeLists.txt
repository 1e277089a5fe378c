# talus_common: what both sides of the worker protocol share, and nothing of the engine (no Eigen,
# no OpenMP): JSON Schema validation and the compiled-in schemas, the protocol (version, message
# types, error codes), the result vocabulary (series row, metric names, undefined values, the
# local bouncing rule, how sure a case's verdict is), the scene checks on plain JSON, hashing and
# number formatting.
# talus-engine and talusd both link it; talusd links nothing else of the engine.

set(_schemas ${PROJECT_SOURCE_DIR}/schemas)
talus_embed_texts(talus_schemas.h talus::common::schemas
  "kScene=${_schemas}/scene.schema.json"
  "kCampaign=${_schemas}/campaign.schema.json"
  "kStudy=${_schemas}/study.schema.json"
  "kCalibration=${_schemas}/calibration.schema.json")
# One schema per message type: schemas/messages/TYPE.schema.json, embedded under its type.
file(GLOB _message_files CONFIGURE_DEPENDS ${_schemas}/messages/*.schema.json)
set(_messages "")
foreach(file IN LISTS _message_files)
  get_filename_component(name ${file} NAME)
  string(REPLACE ".schema.json" "" type ${name})
  list(APPEND _messages "${type}=${file}")
endforeach()
talus_embed_texts(message_schemas.h talus::common::schemas::messages ${_messages})

# Boost.Math (header-only) for the verdict's binomial intervals. GLOBAL: the top-level
# find_package(Boost) comes after this directory, and the engine, which links talus_common,
# must see the same target.
find_package(Boost 1.74 REQUIRED GLOBAL)

add_library(talus_common STATIC
  bouncing.cpp
  domain_guess.cpp
  file_replace.cpp
  grain_count.cpp
  hash.cpp
  json_pointer.cpp
  json_text.cpp
  json_schema.cpp
  metrics.cpp
  mohr_coulomb.cpp
  triaxial.cpp
  numbers.cpp
  protocol.cpp
  scene_hash.cpp
  scene_rules.cpp
  schemas.cpp
  series.cpp
  task_files.cpp
  validity.cpp
  verdict_confidence.cpp
  adaptive_walk.cpp
  bounce_prior.cpp
  study.cpp study_errors.cpp study_knobs.cpp study_report.cpp study_scene.cpp pareto.cpp axis_boundary.cpp
)
talus_precompile(talus_common <nlohmann/json.hpp>)
target_include_directories(talus_common PUBLIC ${PROJECT_SOURCE_DIR}
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(talus_common PUBLIC nlohmann_json::nlohmann_json PRIVATE valijson Boost::headers)
