# The Python module's pytest suite as one ctest test (labels python, unit):
# the module from the build tree, the pinhole CLI beside it for the
# comparisons, Debian's interpreter (python/CMakeLists.txt).
add_test(NAME python.pytest
         COMMAND ${PINHOLE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(python.pytest PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PINHOLE_CLI=$<TARGET_FILE:pinhole>;OMP_NUM_THREADS=1"
  LABELS "python;unit"
  TIMEOUT 600)
