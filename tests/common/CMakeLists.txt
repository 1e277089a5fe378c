# talus_common alone (no engine, no daemon): the vocabulary both sides of the protocol share.
add_executable(common_tests
  test_bouncing.cpp
  test_hash.cpp
  test_json_pointer.cpp
  test_json_text.cpp
  test_mohr_coulomb.cpp
  test_numbers.cpp
  test_protocol_codes.cpp
  test_study.cpp
  test_verdict_confidence.cpp
  test_adaptive_walk.cpp
  test_bounce_prior.cpp
)
target_link_libraries(common_tests PRIVATE talus_common GTest::gtest_main)
talus_precompile(common_tests <gtest/gtest.h> <nlohmann/json.hpp>)
target_compile_definitions(common_tests PRIVATE TALUS_SCHEMA_DIR="${PROJECT_SOURCE_DIR}/schemas")
gtest_discover_tests(common_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS common)
