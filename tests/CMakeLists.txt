add_executable(engine_tests
  engine/test_collision.cpp
  engine/test_impact.cpp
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

# The worker protocol, the scene schema and its examples, and `talus-engine run`: drives the
# built talus-engine through pipes.
add_executable(protocol_tests
  engine/test_protocol.cpp
  engine/test_examples.cpp
)
target_link_libraries(protocol_tests PRIVATE talus_scene_json GTest::gtest_main)
target_compile_definitions(protocol_tests PRIVATE
  TALUS_ENGINE="$<TARGET_FILE:talus-engine>"
  TALUS_SCHEMA_DIR="${PROJECT_SOURCE_DIR}/schemas")
add_dependencies(protocol_tests talus-engine)
gtest_discover_tests(protocol_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
