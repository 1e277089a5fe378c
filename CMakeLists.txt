cmake_minimum_required(VERSION 3.25)
project(talus VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)
# Bit-identical results across thread counts and runs need no value-changing optimisations:
# no -ffast-math, and no contraction of a*b+c into FMA that could differ between code paths.
add_compile_options(-ffp-contract=off)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(valijson REQUIRED)  # header-only; libvalijson-dev ships valijsonConfig.cmake
find_package(GTest REQUIRED)

enable_testing()

add_subdirectory(engine)
add_subdirectory(tests)

# --- talusd (orchestrator/, api/): the daemon of SERVICE.md ---
find_package(SQLite3 REQUIRED)                 # libsqlite3-dev (CMake's FindSQLite3)
find_package(ZLIB REQUIRED)                    # zlib1g-dev: compressed series in the store
find_package(spdlog REQUIRED)                  # libspdlog-dev
find_package(Boost 1.74 REQUIRED)              # libboost-math-dev: header-only Boost.Math
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)  # libcpp-httplib-dev ships only a .pc
add_subdirectory(orchestrator)
add_subdirectory(api)
