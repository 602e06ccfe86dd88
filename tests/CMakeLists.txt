# Tests mirror the code folders. ctest labels: unit, integration, drivers, slow, accuracy.
# Each folder below owns its CMakeLists.txt.

# pinhole_add_test(NAME SOURCES... LIBS... LABELS...)
function(pinhole_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE PINHOLE_SOURCE_DIR="${PINHOLE_SOURCE_DIR}")
  # Escaped so gtest_discover_tests keeps the whole list rather than its first label.
  string(REPLACE ";" "\\;" labels "${T_LABELS}")
  gtest_discover_tests(${name} PROPERTIES LABELS "${labels}" DISCOVERY_TIMEOUT 60)
endfunction()

foreach(dir unit/processing unit/drivers unit/sim unit/acquisition integration fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# Benchmarks are built on request (make bench), never run by make test.
option(PINHOLE_BENCHMARKS "Build the Google Benchmarks in tests/bench" OFF)
if(PINHOLE_BENCHMARKS)
  add_subdirectory(bench)
endif()
