# pinhole_processing: slices in, measurements out. Depends on nothing of ours.
add_library(pinhole_processing
  measure/placeholder.cpp
)
target_include_directories(pinhole_processing PUBLIC include)
