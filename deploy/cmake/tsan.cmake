# The ThreadSanitizer build, as a CMake initial cache (a preset:
# `cmake -C deploy/cmake/tsan.cmake -S . -B build-tsan`; deploy/sanitize.sh tsan uses it, and the
# README test command runs it over the daemon's unit tests). The system compiler; -O1 with line
# tables only, as asan.cmake.
set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "")
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -g1" CACHE STRING "")
set(TALUS_SANITIZE "thread" CACHE STRING "")
