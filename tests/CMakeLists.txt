add_executable(engine_tests
  engine/test_collision.cpp
  engine/test_sample.cpp
  engine/test_contact_law.cpp
  engine/test_energy.cpp
  engine/test_neighbours.cpp
  engine/test_parallel.cpp
  engine/test_stability.cpp
)
target_link_libraries(engine_tests PRIVATE talus_engine GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(engine_tests DISCOVERY_TIMEOUT 60)
