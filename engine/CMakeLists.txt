# The DEM library: bodies, contact law, neighbour search, step loop, energies, scenes. It uses
# talus_common for the result vocabulary (series row, bouncing rule, grain count, hashing).
add_library(talus_engine STATIC
  src/body.cpp
  src/broad_phase.cpp
  src/contact/contact.cpp
  src/contact/stiffness.cpp
  src/energy.cpp
  src/scenes/auto_domain.cpp
  src/scenes/bed_quality.cpp
  src/scenes/chain_history.cpp
  src/scenes/deposition.cpp
  src/scenes/early_stop.cpp
  src/scenes/energy_propagation.cpp
  src/scenes/force_chain_recorder.cpp
  src/scenes/force_chains.cpp
  src/scenes/frame_files.cpp
  src/scenes/frame_recorder.cpp
  src/scenes/impact.cpp
  src/scenes/impact_metrics.cpp
  src/scenes/medium.cpp
  src/scenes/particle_stress.cpp
  src/scenes/sample_io.cpp
  src/scenes/series_recorder.cpp
  src/scenes/triaxial.cpp
  src/scenes/vtk_xml.cpp
  src/stability.cpp
  src/synced_state.cpp
  src/time_step.cpp
  src/world.cpp
)
target_include_directories(talus_engine PUBLIC src)
talus_precompile(talus_engine <nlohmann/json.hpp> <Eigen/Core>)
target_link_libraries(talus_engine PUBLIC talus_common Eigen3::Eigen OpenMP::OpenMP_CXX)

# Scenes and results as JSON (scene -> ImpactSpec through the shared checks, results -> JSON),
# the mapping of the engine's failures to protocol codes, and the worker's channel and reading of
# its input lines: talus-engine and the tests (the worker's fuzz target).
add_library(talus_engine_app STATIC app/scene.cpp app/result_json.cpp app/failure.cpp app/request.cpp
            app/worker_channel.cpp)
target_include_directories(talus_engine_app PUBLIC app)
talus_precompile(talus_engine_app <nlohmann/json.hpp> <Eigen/Core>)
target_link_libraries(talus_engine_app PUBLIC talus_engine talus_common nlohmann_json::nlohmann_json)

add_executable(talus-engine app/main.cpp app/bench.cpp app/worker.cpp
               app/job_runner.cpp app/run.cpp app/study.cpp app/task.cpp)
target_compile_definitions(talus-engine PRIVATE TALUS_VERSION="${PROJECT_VERSION}"
                           TALUS_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
target_link_libraries(talus-engine PRIVATE talus_engine_app CLI11::CLI11)
talus_precompile(talus-engine <nlohmann/json.hpp> <Eigen/Core>)
install(TARGETS talus-engine RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
