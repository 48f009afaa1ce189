# hrisk-mpi under mpirun (tests/distributed/distributed_test.cpp), every test at 1 and at 2
# ranks (suffixes .np1 and .np2; HRISK_MPI_RANKS tells the test). Configured by the top level
# only when hrisk-mpi is built.
set(HRISK_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "The read-only shared material")
add_executable(distributed_test distributed_test.cpp)
target_link_libraries(distributed_test PRIVATE hrisk_models nlohmann_json::nlohmann_json
                      GTest::gtest GTest::gtest_main hrisk_warnings)
target_include_directories(distributed_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(distributed_test PRIVATE
  HRISK_SHARED_DIR="${HRISK_SHARED_DIR}"
  HRISK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HRISK_BINARY="$<TARGET_FILE:hrisk>"
  HRISK_MPI_BINARY="$<TARGET_FILE:hrisk-mpi>"
  HRISK_MPIEXEC="${MPIEXEC_EXECUTABLE}"
  HRISK_MPIEXEC_NUMPROC_FLAG="${MPIEXEC_NUMPROC_FLAG}")
add_dependencies(distributed_test hrisk hrisk-mpi)
foreach(np 1 2)
  gtest_discover_tests(distributed_test TEST_SUFFIX .np${np} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "HRISK_MPI_RANKS=${np}" TIMEOUT 600)
endforeach()
