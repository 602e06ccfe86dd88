# Tests mirror the code folders. ctest labels: unit, integration, drivers, slow, accuracy.
# Each folder below owns its CMakeLists.txt.

# pinhole_add_test(NAME SOURCES... LIBS... LABELS... [SERIAL] [ONCE_PER_SUITE SUITE...])
# SERIAL: ctest runs these tests alone (a latency bound must not share the cores with another test).
# ONCE_PER_SUITE: these suites set up once (a scan, a reproduction) in SetUpTestSuite and their
# tests only read what it made; ctest runs each as one test, in one process, so the set-up runs
# once rather than once per test. A test that skips there fails the check for skips all the same.
function(pinhole_add_test name)
  cmake_parse_arguments(T "SERIAL" "" "SOURCES;LIBS;LABELS;ONCE_PER_SUITE" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE PINHOLE_SOURCE_DIR="${PINHOLE_SOURCE_DIR}")
  set(whole_suites "")
  foreach(suite ${T_ONCE_PER_SUITE})
    add_test(NAME ${suite} COMMAND ${name} --gtest_filter=${suite}.*)
    # A suite renamed away from its filter would run nothing and pass: that fails too.
    set_tests_properties(${suite} PROPERTIES LABELS "${T_LABELS}" SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]"
                         FAIL_REGULAR_EXPRESSION "\\] 0 tests from 0 test suites ran")
    if(T_SERIAL)
      set_tests_properties(${suite} PROPERTIES RUN_SERIAL TRUE)
    endif()
    string(APPEND whole_suites ":${suite}.*")
  endforeach()
  set(filter "")
  if(whole_suites)
    string(SUBSTRING "${whole_suites}" 1 -1 whole_suites)
    set(filter TEST_FILTER "-${whole_suites}")
  endif()
  # gtest_discover_tests (CMake 3.25) flattens a list given in PROPERTIES, so only the
  # first label stuck (ctest -L acquisition|daemon selected nothing): the labels are set
  # on the discovered tests by an include file that ctest reads after the discovery's.
  gtest_discover_tests(${name} TEST_LIST ${name}_TESTS DISCOVERY_TIMEOUT 60 ${filter})
  set(serial "")
  if(T_SERIAL)
    set(serial " RUN_SERIAL TRUE")
  endif()
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake
       "if(${name}_TESTS)\n  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${T_LABELS}\"${serial})\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
endfunction()

foreach(dir unit/processing unit/drivers unit/sim unit/acquisition integration fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# The hand-run diagnosis programs, on the processing tests' phantoms (the plain
# build keeps them compiling; the sanitizer builds run no program of theirs).
if(NOT PINHOLE_SANITIZE AND NOT PINHOLE_TSAN)
  add_subdirectory(${PINHOLE_SOURCE_DIR}/tools/diagnosis ${CMAKE_BINARY_DIR}/tools/diagnosis)
endif()

if(PINHOLE_PYTHON)
  add_subdirectory(python)
  add_subdirectory(install)  # installs the module too
endif()

# Benchmarks are built on request (make bench), never run by make test.
option(PINHOLE_BENCHMARKS "Build the Google Benchmarks in tests/bench" OFF)
if(PINHOLE_BENCHMARKS)
  add_subdirectory(bench)
endif()
