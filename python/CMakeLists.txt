# The Python module `pinhole` (pybind11, Debian's python3 and NumPy): the
# processing library's measurer on NumPy arrays, and the product's stack reader.
# The package is laid out in the build tree as it is installed, so
# PYTHONPATH=build/python imports the same files.

# Debian's interpreter, not whichever python3 is first on PATH (a pyenv shim
# has neither NumPy nor the headers the module is built against).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG REQUIRED)

set(PINHOLE_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/pinhole)
pybind11_add_module(pinhole_python_module
  bindings/module.cpp
  bindings/array_planes.cpp
  bindings/measure_arguments.cpp
  bindings/measure_binding.cpp
  bindings/psf_choice.cpp
  bindings/result_binding.cpp
  bindings/stack_binding.cpp
  bindings/streaming_binding.cpp
)
set_target_properties(pinhole_python_module PROPERTIES
  OUTPUT_NAME _pinhole
  LIBRARY_OUTPUT_DIRECTORY ${PINHOLE_PYTHON_PACKAGE_DIR})
target_link_libraries(pinhole_python_module PRIVATE pinhole_processing pinhole_storage)
target_compile_definitions(pinhole_python_module PRIVATE
  PINHOLE_VERSION="${PROJECT_VERSION}")

# The pure-Python part of the package beside the extension.
set(PINHOLE_PYTHON_FILES __init__.py __init__.pyi py.typed)
foreach(file ${PINHOLE_PYTHON_FILES})
  configure_file(pinhole/${file} ${PINHOLE_PYTHON_PACKAGE_DIR}/${file} COPYONLY)
endforeach()

# Where `cmake --install` puts the package, relative to the prefix: where
# Debian's interpreter looks, lib/python3/dist-packages under /usr (the .deb),
# lib/python3.X/dist-packages under any other prefix (/usr/local is on its path;
# elsewhere PYTHONPATH names it).
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(pinhole_python_dir lib/python3/dist-packages)
else()
  set(pinhole_python_dir lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages)
endif()
set(PINHOLE_PYTHON_INSTALL_DIR ${pinhole_python_dir} CACHE STRING
    "Install directory of the Python package, relative to the prefix")
install(TARGETS pinhole_python_module LIBRARY DESTINATION ${PINHOLE_PYTHON_INSTALL_DIR}/pinhole
        COMPONENT python)
foreach(file ${PINHOLE_PYTHON_FILES})
  install(FILES pinhole/${file} DESTINATION ${PINHOLE_PYTHON_INSTALL_DIR}/pinhole COMPONENT python)
endforeach()

set(PINHOLE_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "")
