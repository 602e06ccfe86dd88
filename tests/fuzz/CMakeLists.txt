# Fuzz targets (docs/reliability.md). Each target's seed corpus is corpus/NAME/,
# the inputs that once broke it regressions/NAME/.
#  - PINHOLE_FUZZ=ON (clang): libFuzzer binaries NAME, run by `make fuzz`.
#  - otherwise: NAME_replay runs the corpus and regressions once as a ctest, so
#    they stay in the ordinary and sanitizer test runs.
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
  if(PINHOLE_FUZZ)
    add_executable(${name} ${name}.cpp)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  else()
    set(name_exe ${name}_replay)
    add_executable(${name_exe} ${name}.cpp replay_main.cpp)
    set(name ${name_exe})
  endif()
  target_link_libraries(${name} PRIVATE ${lib})
  target_compile_definitions(${name} PRIVATE PINHOLE_SOURCE_DIR="${PINHOLE_SOURCE_DIR}")
  list(APPEND all_fuzzers ${name})
  if(NOT PINHOLE_FUZZ)
    list(GET parts 0 base)
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${base})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${base})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${base})
    endif()
    add_test(NAME ${base}.replay COMMAND ${name} ${inputs})
    set_tests_properties(${base}.replay PROPERTIES LABELS "unit;fuzz")
  endif()
endforeach()
add_custom_target(fuzzers DEPENDS ${all_fuzzers})
