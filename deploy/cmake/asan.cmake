# The AddressSanitizer + UndefinedBehaviorSanitizer build, as a CMake initial cache (a preset:
# `cmake -C deploy/cmake/asan.cmake -S . -B build-asan`; deploy/sanitize.sh asan uses it, and the
# README test command (deploy/test.sh) runs every test in that tree).
# LeakSanitizer comes with ASan; every report is fatal (CMakeLists.txt: TALUS_SANITIZE).
# clang 14: GCC 12's UBSan doubles a TU's compile time, clang's adds about half of it.
# -O1 with line tables only (-g1: file and line in the reports): a third of RelWithDebInfo's
# compile time (-O2 -g).
set(CMAKE_CXX_COMPILER clang++-14 CACHE STRING "")
set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "")
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -g1" CACHE STRING "")
set(TALUS_SANITIZE "address,undefined" CACHE STRING "")
