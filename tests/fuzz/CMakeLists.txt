# Fuzz targets (docs/reliability.md). Each target's seed corpus is corpus/NAME/,
# the inputs that once broke it regressions/NAME/.
#  - NAME_replay runs the corpus and regressions once as a ctest, so they stay
#    in the ordinary and sanitizer test runs;
#  - with PINHOLE_FUZZ (the clang sanitizer build of make test-asan) also the
#    libFuzzer binary NAME, which make fuzz runs.
set(PINHOLE_FUZZ_TARGETS
  fuzz_plan_yaml:pinhole_acquisition
  fuzz_hardware_yaml:pinhole_acquisition
  fuzz_stack_reader:pinhole_storage
  fuzz_api_request:pinhole_daemon
  fuzz_apt_reply:pinhole_drivers
  fuzz_measurer:pinhole_processing)

set(all_fuzzers)
foreach(entry ${PINHOLE_FUZZ_TARGETS})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 lib)
  add_executable(${name}_replay ${name}.cpp replay_main.cpp)
  set(exes ${name}_replay)
  if(PINHOLE_FUZZ)
    add_executable(${name} ${name}.cpp)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    list(APPEND exes ${name})
    list(APPEND all_fuzzers ${name})
  endif()
  foreach(exe ${exes})
    target_link_libraries(${exe} PRIVATE ${lib})
    target_compile_definitions(${exe} PRIVATE PINHOLE_SOURCE_DIR="${PINHOLE_SOURCE_DIR}")
  endforeach()
  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endif()
  add_test(NAME ${name}.replay COMMAND ${name}_replay ${inputs})
  set_tests_properties(${name}.replay PROPERTIES LABELS "unit;fuzz")
endforeach()
add_custom_target(fuzzers DEPENDS ${all_fuzzers})
