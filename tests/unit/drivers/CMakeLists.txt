# The driver layer's own pieces (config nodes, dye library, registry, frames).
# The directory label reaches the gtest-discovered tests (a list through
# gtest_discover_tests' PROPERTIES keeps only its first element).
set_property(DIRECTORY PROPERTY LABELS drivers)
pinhole_add_test(drivers_unit_tests
  SOURCES config_node_test.cpp dye_library_test.cpp registry_test.cpp frame_test.cpp
  LIBS pinhole_drivers
  LABELS unit drivers)
target_include_directories(drivers_unit_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)

foreach(dir usb aravis v4l2)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
