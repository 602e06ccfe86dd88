# Unit tests of acquisition/storage: writer -> reader round trips, bad frames, bad files.
find_package(pugixml REQUIRED)  # time_series_stack_test reads the joined OME-XML
pinhole_add_test(storage_unit_tests
  SOURCES
    channel_metadata_round_trip_test.cpp
    ifd_chain_test.cpp
    imagej_description_test.cpp
    length_units_test.cpp
    ome_channel_metadata_test.cpp
    ome_instrument_test.cpp
    ome_tiff_round_trip_test.cpp
    ome_tiff_writer_test.cpp
    ome_xml_test.cpp
    stack_partition_test.cpp
    stack_reader_bad_files_test.cpp
    stack_reader_formats_test.cpp
    stack_recovery_test.cpp
    tifffile_shaped_test.cpp
    time_series_stack_test.cpp
  LIBS pinhole_storage pugixml::pugixml
  LABELS unit acquisition storage)
target_include_directories(storage_unit_tests PRIVATE
  ${PINHOLE_STORAGE_INTERNAL_DIR} ${PINHOLE_SOURCE_DIR}/tests/support ${CMAKE_CURRENT_SOURCE_DIR})

# gtest_discover_tests (CMake 3.25) keeps only the first of several LABELS;
# set the whole list once the discovered tests exist.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/storage_labels.cmake
  "if(storage_unit_tests_TESTS)\n"
  "  set_tests_properties(\${storage_unit_tests_TESTS} PROPERTIES LABELS \"unit;acquisition;storage\")\n"
  "endif()\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/storage_labels.cmake)
