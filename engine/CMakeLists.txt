# The DEM library: bodies, contact law, neighbour search, step loop, energies, scenes.
add_library(talus_engine STATIC
  src/body.cpp
  src/broad_phase.cpp
  src/contact/contact.cpp
  src/contact/stiffness.cpp
  src/energy.cpp
  src/scenes/deposition.cpp
  src/scenes/impact.cpp
  src/scenes/medium.cpp
  src/scenes/sample_io.cpp
  src/stability.cpp
  src/time_step.cpp
  src/world.cpp
)
target_include_directories(talus_engine PUBLIC src)
target_link_libraries(talus_engine PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
target_compile_options(talus_engine PRIVATE -O3)

add_executable(talus-engine app/main.cpp app/bench.cpp)
target_link_libraries(talus-engine PRIVATE talus_engine nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_options(talus-engine PRIVATE -O3)
