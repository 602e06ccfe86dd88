# pinhole_storage: OME-TIFF writing and TIFF stack reading (libtiff, pugixml).
find_package(pugixml REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

find_package(ZLIB REQUIRED)

add_library(pinhole_storage STATIC
  crash_point.cpp
  durable_file.cpp
  free_space.cpp
  ifd_chain.cpp
  imagej_description.cpp
  imagej_hyperstack.cpp
  length_units.cpp
  ome_channel_metadata.cpp
  ome_instrument.cpp
  ome_tiff_writer.cpp
  ome_xml_parse.cpp
  ome_xml_write.cpp
  partial_journal.cpp
  stack_layout.cpp
  stack_partition.cpp
  stack_reader.cpp
  stack_recovery.cpp
  time_series_stack.cpp
  tiff_error.cpp
  tiff_handle.cpp
  tifffile_shaped.cpp
)
target_include_directories(pinhole_storage
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pinhole_storage PUBLIC pinhole_drivers TIFF::TIFF fmt::fmt PRIVATE pugixml::pugixml nlohmann_json::nlohmann_json ZLIB::ZLIB)
# Position-independent for the Python module's stack reader (python/).
set_target_properties(pinhole_storage PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The unit tests reach the internal headers (ome_xml, stack_partition ...) through this.
set(PINHOLE_STORAGE_INTERNAL_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "")
