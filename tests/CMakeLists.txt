add_executable(engine_tests
  engine/test_collision.cpp
)
target_link_libraries(engine_tests PRIVATE talus_engine GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(engine_tests DISCOVERY_TIMEOUT 60)
