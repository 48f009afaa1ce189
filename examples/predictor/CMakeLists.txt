# A stand-alone consumer of an installed hrisk's predictor API (api/cell.hpp):
#   cmake -S examples/predictor -B build-predictor -DCMAKE_PREFIX_PATH=/path/to/prefix
#   cmake --build build-predictor && build-predictor/predict_person   # from the project root
cmake_minimum_required(VERSION 3.22)
project(hrisk_predictor_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(hrisk 0.1 REQUIRED)

add_executable(predict_person main.cpp)
target_link_libraries(predict_person PRIVATE hrisk::api)
