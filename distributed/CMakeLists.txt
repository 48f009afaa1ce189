# The distributed engine (docs/distributed.md): a library on PETSc over MPI and the hrisk-mpi
# executable. Only configured when the top level found PETSc and MPI (option HRISK_MPI).
add_library(hrisk_distributed
  petsc.cpp
  blocks.cpp
  import.cpp
  check.cpp
)
target_include_directories(hrisk_distributed PUBLIC ${PROJECT_SOURCE_DIR})
# Open MPI's C++ bindings are deprecated and unused: the C API only.
target_compile_definitions(hrisk_distributed PUBLIC OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
target_link_libraries(hrisk_distributed
  PUBLIC PkgConfig::PETSC MPI::MPI_CXX hrisk_checker hrisk_properties hrisk_diagnostics
  # models/detail/: the serial reader's parsers and messages, shared by import.cpp.
  PRIVATE hrisk_models hrisk_warnings)

add_executable(hrisk-mpi main.cpp)
target_link_libraries(hrisk-mpi PRIVATE hrisk_distributed hrisk_cli_common hrisk_lang hrisk_models
                      CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt hrisk_warnings)
install(TARGETS hrisk-mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
