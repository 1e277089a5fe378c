# Fuzz targets of what Talus reads from outside (fuzz_<name>.cpp, each an LLVMFuzzerTestOneInput):
# campaign and study specs, scenes, the worker's input lines and Slurm task lines, raw HTTP against
# the API in process. A crash, an unexpected exception or a 5xx is a failure (target.h).
#   TALUS_FUZZ_ENGINE=driver     (the default, any compiler) driver.cpp runs the corpus, then seeded
#                                mutations of it (mutate.h); ctest's Fuzz.<name> runs a bounded number.
#   TALUS_FUZZ_ENGINE=libfuzzer  (clang) -fsanitize=fuzzer, the libraries instrumented for coverage;
#                                deploy/fuzz.sh NAME builds it in build-fuzz (with ASan + UBSan) and
#                                runs it as long as asked.
# The seeds of each target: corpus/<name>/ (checked in) and seeds/<name>/ in the build directory,
# made here from schemas/examples (the scenes, a run message and a task line of each, a POST of each
# campaign and study), so that the examples have one home. fuzz_<name>.args lists what a run takes
# after its run count (dictionary, corpus directories): ctest and deploy/fuzz.sh read the same list.
set(TALUS_FUZZ_ENGINE driver CACHE STRING "how the fuzz targets run: driver (seeded mutations, any compiler) or libfuzzer (clang)")
set_property(CACHE TALUS_FUZZ_ENGINE PROPERTY STRINGS driver libfuzzer)
if(TALUS_FUZZ_ENGINE STREQUAL "libfuzzer")
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TALUS_FUZZ_ENGINE=libfuzzer needs clang (e.g. CXX=clang++-14): deploy/fuzz.sh")
  endif()
  # Coverage of the code under test, not only of the targets: libFuzzer steers by it.
  add_compile_options(-fsanitize=fuzzer-no-link)
  foreach(lib talus_common talus_orchestrator talus_api talus_engine talus_engine_app)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
elseif(NOT TALUS_FUZZ_ENGINE STREQUAL "driver")
  message(FATAL_ERROR "TALUS_FUZZ_ENGINE must be driver or libfuzzer, not '${TALUS_FUZZ_ENGINE}'")
endif()

# What every target shares (target.h); a planned scene through the engine (runnable.h).
add_library(talus_fuzz_target STATIC target.cpp)
target_link_libraries(talus_fuzz_target PUBLIC talus_common)
add_library(talus_fuzz_runnable STATIC runnable.cpp)
target_link_libraries(talus_fuzz_runnable PUBLIC talus_fuzz_target talus_engine_app)
if(TALUS_FUZZ_ENGINE STREQUAL "driver")
  add_library(talus_fuzz_driver STATIC driver.cpp mutate.cpp)
  target_link_libraries(talus_fuzz_driver PUBLIC talus_fuzz_target)
endif()

# --- seeds made from schemas/examples ---
set(_examples ${PROJECT_SOURCE_DIR}/schemas/examples)
set(_seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds)
file(REMOVE_RECURSE ${_seeds})
file(GLOB _scenes CONFIGURE_DEPENDS ${_examples}/*.json)
file(GLOB _campaigns CONFIGURE_DEPENDS ${_examples}/campaigns/*.json)
file(GLOB _studies CONFIGURE_DEPENDS ${_examples}/studies/*.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_scenes} ${_campaigns} ${_studies})
file(COPY ${_scenes} DESTINATION ${_seeds}/scene)
# A JSON document on one line (JSON strings hold no raw newline).
function(_one_line file out)
  file(READ ${file} text)
  string(REPLACE "\n" " " text "${text}")
  string(STRIP "${text}" text)
  set(${out} "${text}" PARENT_SCOPE)
endfunction()
foreach(scene IN LISTS _scenes)
  get_filename_component(stem ${scene} NAME_WE)
  _one_line(${scene} text)
  file(WRITE ${_seeds}/worker_message/run-${stem}.jsonl "{\"type\": \"run\", \"job\": \"c1-0-0\", \"scene\": ${text}}\n")
  file(WRITE ${_seeds}/worker_message/task-${stem}.jsonl "{\"job\": \"c1-0-0\", \"attempt\": 1, \"scene\": ${text}}\n")
endforeach()
# A POST of the body to the path, framed by its Content-Length.
function(_post name path body)
  string(LENGTH "${body}" length)
  file(WRITE ${_seeds}/http/${name}.http
       "POST ${path} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nContent-Length: ${length}\r\n\r\n${body}")
endfunction()
foreach(campaign IN LISTS _campaigns)
  get_filename_component(stem ${campaign} NAME_WE)
  file(READ ${campaign} body)
  _post(post-${stem} /v1/campaigns "${body}")
  _post(post-${stem}-dry-run "/v1/campaigns?dry_run=true" "${body}")
endforeach()
foreach(study IN LISTS _studies)
  get_filename_component(stem ${study} NAME_WE)
  file(READ ${study} body)
  _post(post-${stem} /v1/studies "${body}")
endforeach()

# talus_fuzz(NAME RUNS N SEEDS dir... LIBS lib...): fuzz_NAME from fuzz_NAME.cpp, and Fuzz.NAME running
# N inputs on corpus/NAME and the SEEDS directories, with NAME.dict when there is one.
function(talus_fuzz name)
  cmake_parse_arguments(F "" "RUNS" "SEEDS;LIBS" ${ARGN})
  set(exe fuzz_${name})
  add_executable(${exe} fuzz_${name}.cpp)
  target_link_libraries(${exe} PRIVATE talus_fuzz_target ${F_LIBS})
  set(dict ${CMAKE_CURRENT_SOURCE_DIR}/${name}.dict)
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${F_SEEDS})
  if(TALUS_FUZZ_ENGINE STREQUAL "driver")
    target_link_libraries(${exe} PRIVATE talus_fuzz_driver)
    set(runs --runs ${F_RUNS})
    set(args ${corpus})
    if(EXISTS ${dict})
      list(PREPEND args --dict ${dict})
    endif()
  else()
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    set(runs -runs=${F_RUNS} -seed=20261217)
    # libFuzzer adds the inputs it finds to its first directory: a work directory, not corpus/.
    set(work ${CMAKE_CURRENT_BINARY_DIR}/work/${name})
    file(MAKE_DIRECTORY ${work})
    set(args ${work} ${corpus})
    if(EXISTS ${dict})
      list(PREPEND args -dict=${dict})
    endif()
  endif()
  list(JOIN args "\n" lines)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${exe}.args "${lines}\n")
  add_test(NAME Fuzz.${name} COMMAND ${exe} ${runs} ${args})
  set_tests_properties(Fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT ${t300})  # t300: tests/CMakeLists.txt
endfunction()

# Inputs per run: some 7 s each with the driver in a Release build, about 10 times that sanitized
# (half the counts that took campaign 14.5 s, study 14.9 s, scene 8.7 s, worker_message 12.1 s,
# http 15 s on 2 cores at a load of 3; an input that gets past the JSON reader costs the most).
# These are the suite's bounded regression runs; deploy/fuzz.sh runs libFuzzer for as long as asked.
talus_fuzz(campaign RUNS 3000 SEEDS ${_examples}/campaigns LIBS talus_orchestrator talus_fuzz_runnable)
talus_fuzz(study RUNS 3500 SEEDS ${_examples}/studies LIBS talus_fuzz_runnable)
talus_fuzz(scene RUNS 30000 SEEDS ${_seeds}/scene LIBS talus_engine_app)
talus_fuzz(worker_message RUNS 20000 SEEDS ${_seeds}/worker_message LIBS talus_engine_app)
talus_fuzz(http RUNS 2500 SEEDS ${_seeds}/http LIBS talus_api GTest::gtest)
target_include_directories(fuzz_http PRIVATE ${PROJECT_SOURCE_DIR}/tests/daemon)
target_compile_definitions(fuzz_http PRIVATE TALUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
