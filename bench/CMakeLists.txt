add_executable(hrisk_bench_checker checker_bench.cpp generate_random_dtmc.cpp)
target_link_libraries(hrisk_bench_checker PRIVATE hrisk_checker hrisk_models benchmark::benchmark hrisk_warnings)
target_include_directories(hrisk_bench_checker PRIVATE ${PROJECT_SOURCE_DIR})

add_executable(hrisk_bench_predictor predictor_bench.cpp)
target_link_libraries(hrisk_bench_predictor PRIVATE hrisk_workcell hrisk_checker hrisk_abstraction hrisk_models benchmark::benchmark hrisk_warnings)
target_include_directories(hrisk_bench_predictor PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(hrisk_bench_predictor PRIVATE
  HRISK_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared" HRISK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(hrisk_bench_abstraction abstraction_bench.cpp)
target_link_libraries(hrisk_bench_abstraction PRIVATE hrisk_abstraction hrisk_models benchmark::benchmark hrisk_warnings)
target_include_directories(hrisk_bench_abstraction PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(hrisk_bench_abstraction PRIVATE HRISK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(hrisk_generate_dtmc generate_main.cpp generate_random_dtmc.cpp)
target_include_directories(hrisk_generate_dtmc PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(hrisk_generate_dtmc PRIVATE hrisk_warnings)

add_executable(hrisk_bench_import import_bench.cpp generate_random_dtmc.cpp)
target_link_libraries(hrisk_bench_import PRIVATE hrisk_models benchmark::benchmark hrisk_warnings)
target_include_directories(hrisk_bench_import PRIVATE ${PROJECT_SOURCE_DIR})

add_executable(hrisk_bench_triad triad.cpp)
target_link_libraries(hrisk_bench_triad PRIVATE OpenMP::OpenMP_CXX hrisk_warnings)

add_executable(hrisk_bench_gather gather.cpp)
target_link_libraries(hrisk_bench_gather PRIVATE hrisk_warnings)

# The decision latency after a tick's last sample: the monitor over the shoe cell, 1 and 20 people.
add_executable(hrisk_bench_decision decision_bench.cpp)
target_link_libraries(hrisk_bench_decision PRIVATE hrisk_api hrisk_workcell benchmark::benchmark hrisk_warnings)
target_include_directories(hrisk_bench_decision PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(hrisk_bench_decision PRIVATE HRISK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
