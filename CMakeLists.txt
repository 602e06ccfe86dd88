cmake_minimum_required(VERSION 3.25)
project(pinhole VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()
# RelWithDebInfo with line tables only: backtraces, perf and the sanitizers'
# reports keep their file:line, and a build takes three quarters of the time
# (a Debug build has the full debug information).
add_compile_options($<$<CONFIG:RelWithDebInfo>:-g1>)

# ccache, when installed (tools/install-deps.sh does): a rebuild of a checkout,
# and its worktrees, reuse the objects that did not change.
find_program(PINHOLE_CCACHE ccache)
if(PINHOLE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${PINHOLE_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${PINHOLE_CCACHE})
endif()

option(PINHOLE_WERROR "Treat warnings as errors (on in CI)" ON)
option(PINHOLE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PINHOLE_TSAN "Build with ThreadSanitizer (make test-tsan)" OFF)
option(PINHOLE_FUZZ "clang, with PINHOLE_SANITIZE: the libFuzzer targets in tests/fuzz beside the tests, everything instrumented for them (make fuzz)" OFF)
if(PINHOLE_FUZZ AND NOT (PINHOLE_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang"))
  message(FATAL_ERROR "PINHOLE_FUZZ needs clang and PINHOLE_SANITIZE=ON (make test-asan configures both)")
endif()
# The Python module (python/): off in the sanitizer builds, whose runtime a
# plain interpreter cannot load.
set(pinhole_python_default ON)
if(PINHOLE_SANITIZE OR PINHOLE_TSAN)
  set(pinhole_python_default OFF)
endif()
option(PINHOLE_PYTHON "Build the Python module pinhole (pybind11)" ${pinhole_python_default})

add_compile_options(-Wall -Wextra)
if(PINHOLE_WERROR)
  add_compile_options(-Werror)
endif()
# The sanitizer builds at -O1, the level the sanitizers recommend: it compiles
# in a third of the time of -O2 with full debug information.
if(PINHOLE_SANITIZE OR PINHOLE_TSAN)
  add_compile_options(-O1)
endif()
# With the sanitizers' instrumentation g++ 12 reports false -Wmaybe-uninitialized
# inside libstdc++ (std::regex in drivers/usb); the plain build keeps the warning.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND (PINHOLE_SANITIZE OR PINHOLE_TSAN))
  add_compile_options(-Wno-maybe-uninitialized)
endif()
# g++'s note that TSan does not instrument std::atomic_thread_fence.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND PINHOLE_TSAN)
  add_compile_options(-Wno-tsan)
endif()
if(PINHOLE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
# The fuzzers' coverage instrumentation on every object, so that one build
# serves the sanitizer suite and the fuzzers.
if(PINHOLE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(PINHOLE_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_package(PkgConfig REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(TIFF REQUIRED)
find_package(Threads REQUIRED)

# Where the example configs live, so tests and the demo find them from any build dir.
set(PINHOLE_SOURCE_DIR ${CMAKE_SOURCE_DIR})

add_subdirectory(processing)
add_subdirectory(drivers)
add_subdirectory(sim)
add_subdirectory(acquisition)
add_subdirectory(web)
if(PINHOLE_PYTHON)
  add_subdirectory(python)
endif()

# cmake --install and the .deb (cmake/).
include(cmake/PinholeInstall.cmake)
include(cmake/PinholePackage.cmake)

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
