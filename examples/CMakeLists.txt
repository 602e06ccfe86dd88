# A program outside pinhole's tree that embeds its measurer, built against the
# installed package:
#   cmake -S examples -B build-example -DCMAKE_PREFIX_PATH=/usr/local
#   cmake --build build-example && build-example/measure_stack
cmake_minimum_required(VERSION 3.25)
project(pinhole_measure_stack_example LANGUAGES CXX)

find_package(pinhole 0.1 REQUIRED COMPONENTS processing)
add_executable(measure_stack measure_stack.cpp)
target_link_libraries(measure_stack PRIVATE pinhole::processing)
