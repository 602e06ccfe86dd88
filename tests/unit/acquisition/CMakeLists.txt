pinhole_add_test(acquisition_unit_tests
  SOURCES scan_plan_test.cpp frame_bus_test.cpp engine_test.cpp config_kind_test.cpp
          scan_runner_test.cpp fault_matrix_test.cpp
  LIBS pinhole_acquisition
  LABELS unit acquisition)
target_include_directories(acquisition_unit_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/storage/CMakeLists.txt)
  add_subdirectory(storage)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/daemon/CMakeLists.txt)
  add_subdirectory(daemon)
endif()
