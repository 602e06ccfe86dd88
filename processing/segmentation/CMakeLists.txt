# pinhole_segmentation: the 1998 report's segmentation methods on OpenCV (the
# local operators, the ellipse-fit cumulative space). A library of its own, so
# that the measurer's library links no OpenCV. Only core and imgproc.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)

add_library(pinhole_segmentation
  local_operator.cpp
  local_operator_names.cpp
  wide_median.cpp
  thresholded_objects.cpp
  ellipse_fit_sections.cpp
  ellipse_fit_spline.cpp
  ellipse_fit_cumulative_space.cpp
  ellipse_fit_measurement.cpp
  ellipse_fit_measurer.cpp
)
target_include_directories(pinhole_segmentation
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../include
  # Internal headers (segmentation/...), for the unit tests of the steps.
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(pinhole_segmentation PUBLIC pinhole_processing PRIVATE opencv_core opencv_imgproc)
target_compile_options(pinhole_segmentation PRIVATE -ffp-contract=off)  # as pinhole_processing's
