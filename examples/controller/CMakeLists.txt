# A controller-style consumer of an installed hrisk (api/work_cell.hpp, api/monitor.hpp):
#   cmake -S examples/controller -B build-controller -DCMAKE_PREFIX_PATH=/path/to/prefix
#   cmake --build build-controller && build-controller/controller   # from the project root
cmake_minimum_required(VERSION 3.22)
project(hrisk_controller_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(hrisk 0.1 REQUIRED)

add_executable(controller main.cpp)
target_link_libraries(controller PRIVATE hrisk::api)
