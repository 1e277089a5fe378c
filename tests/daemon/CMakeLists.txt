# talusd tests: unit tests of the orchestrator and API pieces (fast), and integration tests that
# start the built talusd (with the built talus-engine) on an ephemeral port.
include(GoogleTest)

add_executable(daemon_unit_tests
  test_stats.cpp
  test_campaign.cpp
  test_calibration.cpp
  test_store.cpp
  test_store_study.cpp
  test_adaptive_mean.cpp
  test_pilot.cpp
  test_cost_fraction.cpp
  test_cost_slot.cpp
  test_retry_policy.cpp
  test_worker_process.cpp
  test_worker_pool.cpp
  test_aggregate.cpp
  test_restitution.cpp
  test_api.cpp
  test_http_server.cpp
  test_samples.cpp
  test_study_chart.cpp
  test_study_chart_svg.cpp
  test_slurm_output.cpp
)
# libzip: test_api reads the frames' zip back.
target_link_libraries(daemon_unit_tests PRIVATE talus_api talus_orchestrator PkgConfig::LIBZIP GTest::gtest_main)
talus_precompile(daemon_unit_tests <gtest/gtest.h> <nlohmann/json.hpp> <httplib.h>)
target_compile_definitions(daemon_unit_tests PRIVATE
  TALUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TALUS_STATS_VECTORS="${CMAKE_CURRENT_SOURCE_DIR}/stats_vectors.json")
talus_timeout(t120 120)
talus_timeout(t900 900)
gtest_discover_tests(daemon_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${t120} LABELS daemon)

add_executable(daemon_integration_tests
  test_cost_model.cpp
  test_daemon_calibration.cpp
  test_daemon_campaign.cpp
  test_daemon_recovery.cpp
  test_daemon_requests.cpp
  test_daemon_study.cpp
  test_daemon_pilot.cpp
  test_daemon_slurm.cpp
)
target_link_libraries(daemon_integration_tests PRIVATE talus_common PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
                      GTest::gtest_main Threads::Threads)
talus_precompile(daemon_integration_tests <gtest/gtest.h> <nlohmann/json.hpp> <httplib.h>)
target_compile_definitions(daemon_integration_tests PRIVATE
  TALUSD="$<TARGET_FILE:talusd>"
  TALUS_ENGINE="$<TARGET_FILE:talus-engine>"
  TALUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(daemon_integration_tests talusd talus-engine)
# Each test runs its own daemon with two workers: run them one at a time (2-core machines).
gtest_discover_tests(daemon_integration_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT ${t900} RUN_SERIAL TRUE LABELS daemon)
