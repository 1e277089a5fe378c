add_executable(engine_tests
  engine/test_collision.cpp
  engine/test_impact.cpp
  engine/test_impact_metrics.cpp
  engine/test_sample.cpp
  engine/test_bed_quality.cpp
  engine/test_contact_law.cpp
  engine/test_energy.cpp
  engine/test_neighbours.cpp
  engine/test_parallel.cpp
  engine/test_stability.cpp
  engine/test_stability_boundary.cpp
)
target_link_libraries(engine_tests PRIVATE talus_engine GTest::gtest_main)
talus_precompile(engine_tests <gtest/gtest.h> <nlohmann/json.hpp> <Eigen/Core>)
include(GoogleTest)
talus_timeout(t1500 1500)
talus_timeout(t300 300)
talus_timeout(t600 600)
gtest_discover_tests(engine_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${t1500})

# The worker protocol, the scene schema and its examples, and `talus-engine run`: drives the
# built talus-engine through pipes.
add_executable(protocol_tests
  engine/test_protocol.cpp
  engine/test_examples.cpp
  engine/test_run_validity.cpp
  engine/test_study_cli.cpp
  engine/test_energy_propagation.cpp
  engine/test_force_chains.cpp
  engine/test_frames.cpp
  engine/test_triaxial.cpp
)
target_link_libraries(protocol_tests PRIVATE talus_engine_app GTest::gtest_main)
talus_precompile(protocol_tests <gtest/gtest.h> <nlohmann/json.hpp> <Eigen/Core>)
target_compile_definitions(protocol_tests PRIVATE
  TALUS_ENGINE="$<TARGET_FILE:talus-engine>"
  TALUS_SCHEMA_DIR="${PROJECT_SOURCE_DIR}/schemas")
add_dependencies(protocol_tests talus-engine)
gtest_discover_tests(protocol_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${t300})

# Frames for ParaView read by VTK's own XML reader (python3-vtk9 installs into Debian's
# /usr/bin/python3, whatever python3 comes first on the PATH).
add_test(NAME Frames.VtkReadsEveryFrame
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/engine/read_frames.py --engine $<TARGET_FILE:talus-engine>
                 --scene ${PROJECT_SOURCE_DIR}/schemas/examples/impact.json --out ${CMAKE_BINARY_DIR}/frames-vtk)
set_tests_properties(Frames.VtkReadsEveryFrame PROPERTIES TIMEOUT ${t300} PASS_REGULAR_EXPRESSION "^ok: ")

# The shared vocabulary (tests/common/CMakeLists.txt).
add_subdirectory(common)

# talusd: orchestrator, API and daemon tests (tests/daemon/CMakeLists.txt).
add_subdirectory(daemon)

# Fuzz targets of the inputs from outside: specs, scenes, worker lines, HTTP (tests/fuzz/CMakeLists.txt).
add_subdirectory(fuzz)

# End to end, as a user would: the README's run command on a reduced campaign (talusd on a
# spare port, stopped at the end), and the dashboard in headless Chromium.
add_test(NAME MainJob.RunCommandOnReducedCampaign
         COMMAND ${CMAKE_COMMAND} -E env BUILD_DIR=${CMAKE_BINARY_DIR} TALUS_STOP=1 TALUS_PORT=18563
                 TALUS_DATA=${CMAKE_BINARY_DIR}/e2e-run
                 TALUS_CAMPAIGN=${PROJECT_SOURCE_DIR}/schemas/examples/campaigns/campaign-2d-tiny.json
                 bash ${PROJECT_SOURCE_DIR}/deploy/run.sh)
set_tests_properties(MainJob.RunCommandOnReducedCampaign PROPERTIES TIMEOUT ${t600} RUN_SERIAL TRUE
                     PASS_REGULAR_EXPRESSION "bouncing occurrence diagram")
add_test(NAME Dashboard.EndToEndInChromium
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/e2e/dashboard.sh $<TARGET_FILE:talusd>
                 $<TARGET_FILE:talus-engine>
                 ${PROJECT_SOURCE_DIR}/schemas/examples/campaigns/campaign-2d-tiny.json
                 ${PROJECT_SOURCE_DIR}/schemas/examples/studies/study-2d-small.json
                 ${CMAKE_BINARY_DIR}/artifacts)
set_tests_properties(Dashboard.EndToEndInChromium PROPERTIES TIMEOUT ${t300} RUN_SERIAL TRUE)

# Crash trials, short (deploy/bench/crash_trials.py: 100 of each measured in the README): talusd
# SIGKILLed, a busy worker SIGKILLed, the store filled as a full disk, each at an instant drawn
# uniformly over the campaign; every job one result, none stuck, counts adding up, the file's
# integrity_check ok.
foreach(what talusd worker disk)
  add_test(NAME CrashTrials.${what}
           COMMAND python3 ${PROJECT_SOURCE_DIR}/deploy/bench/crash_trials.py --trials 4 --what ${what}
                   --duration 1 --seed 7 --build ${CMAKE_BINARY_DIR})
  set_tests_properties(CrashTrials.${what} PROPERTIES TIMEOUT ${t300} RUN_SERIAL TRUE
                       PASS_REGULAR_EXPRESSION "4 trials of ${what}: 4 passed, 0 failed")
endforeach()
