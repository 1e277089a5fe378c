# talus_common alone (no engine, no daemon): the vocabulary both sides of the protocol share.
add_executable(common_tests
  test_bouncing.cpp
  test_hash.cpp
  test_json_pointer.cpp
  test_numbers.cpp
  test_protocol_codes.cpp
)
target_link_libraries(common_tests PRIVATE talus_common GTest::gtest_main)
gtest_discover_tests(common_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS common)
