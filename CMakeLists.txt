cmake_minimum_required(VERSION 3.22)
project(hrisk VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BUILD_SHARED_LIBS "Build shared libraries instead of static ones" OFF)
option(HRISK_WERROR "Treat warnings as errors (on in CI)" OFF)
option(HRISK_BUILD_TESTS "Build the GoogleTest suites" ON)
option(HRISK_BUILD_BENCH "Build the Google Benchmark cases" ON)
# Sanitizers for every target, as -fsanitize takes them ("address,undefined", "thread"); empty:
# none. scripts/sanitize.sh builds build-san and build-tsan with them (docs/reliability.md).
set(HRISK_SANITIZE "" CACHE STRING "Sanitizers for every target (-fsanitize=...); empty: none")
# The libFuzzer harnesses in fuzz/ (clang only; scripts/fuzz.sh).
option(HRISK_FUZZ "Build the libFuzzer harnesses (fuzz/, clang only)" OFF)
if(HRISK_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "HRISK_FUZZ=ON needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                      "configure with CC=clang CXX=clang++")
endif()
if(HRISK_SANITIZE)
  add_compile_options(-fsanitize=${HRISK_SANITIZE} -fno-omit-frame-pointer)
  if(HRISK_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
  add_link_options(-fsanitize=${HRISK_SANITIZE})
endif()

# Installed shared libraries find each other (and the hrisk executable finds them) relative to
# where they are installed, wherever the prefix is.
include(GNUInstallDirs)
set(CMAKE_INSTALL_RPATH "$ORIGIN;$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_library(hrisk_warnings INTERFACE)
target_compile_options(hrisk_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports false -Wrestrict positives inside std::string concatenation (GCC PR 105329).
  target_compile_options(hrisk_warnings INTERFACE -Wno-restrict)
endif()
if(HRISK_WERROR)
  target_compile_options(hrisk_warnings INTERFACE -Werror)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
include(cmake/FindUmfpack.cmake)

# The Python module hrisk (python/, docs/python.md): AUTO builds it when pybind11 (Debian's
# pybind11-dev) and Python's headers are found, ON requires them, OFF skips it (the sanitizer
# builds). The interpreter is Debian's /usr/bin/python3 unless Python_EXECUTABLE says otherwise
# (a pyenv python3 on PATH has no NumPy or matplotlib). The module links the static libraries,
# which are then built position-independent (-fno-semantic-interposition keeps the inlining
# of -fPIE).
set(HRISK_PYTHON AUTO CACHE STRING "Build the Python module hrisk (pybind11): AUTO, ON or OFF")
set_property(CACHE HRISK_PYTHON PROPERTY STRINGS AUTO ON OFF)
set(HRISK_HAVE_PYTHON OFF)
if(NOT HRISK_PYTHON STREQUAL "OFF")
  if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python of the hrisk module")
  endif()
  find_package(Python 3.9 QUIET COMPONENTS Interpreter Development.Module)
  if(Python_FOUND)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    set(HRISK_HAVE_PYTHON ON)
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    if(NOT BUILD_SHARED_LIBS AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      add_compile_options(-fno-semantic-interposition)
    endif()
    message(STATUS "Python module hrisk: Python ${Python_VERSION} (${Python_EXECUTABLE}), "
                   "pybind11 ${pybind11_VERSION}")
  elseif(HRISK_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "HRISK_PYTHON=ON needs pybind11 and Python's headers: install "
                        "pybind11-dev and python3-dev, or -DHRISK_PYTHON=OFF")
  else()
    message(STATUS "Python module hrisk not built: pybind11 or Python's headers not found "
                   "(HRISK_PYTHON=AUTO; Debian: pybind11-dev)")
  endif()
endif()

add_subdirectory(diagnostics)
add_subdirectory(base)
add_subdirectory(properties)
add_subdirectory(lang)
add_subdirectory(models)
add_subdirectory(checker)
add_subdirectory(abstraction)
add_subdirectory(workcell)
add_subdirectory(api)
add_subdirectory(sim)
add_subdirectory(cli)
if(HRISK_HAVE_PYTHON)
  add_subdirectory(python)
endif()

# The distributed engine, hrisk-mpi (docs/distributed.md): a separate executable on PETSc over
# MPI, so that hrisk itself never loads libmpi. AUTO builds it when pkg-config finds PETSc and
# CMake finds MPI, ON requires them, OFF skips it.
set(HRISK_MPI AUTO CACHE STRING "Build hrisk-mpi, the distributed engine on PETSc/MPI: AUTO, ON or OFF")
set_property(CACHE HRISK_MPI PROPERTY STRINGS AUTO ON OFF)
set(HRISK_HAVE_MPI OFF)
if(NOT HRISK_MPI STREQUAL "OFF")
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(PETSC QUIET IMPORTED_TARGET PETSc)
  endif()
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI QUIET COMPONENTS CXX)
  if(PETSC_FOUND AND MPI_CXX_FOUND)
    set(HRISK_HAVE_MPI ON)
    message(STATUS "hrisk-mpi: PETSc ${PETSC_VERSION}, MPI ${MPI_CXX_VERSION} (${MPIEXEC_EXECUTABLE})")
  elseif(HRISK_MPI STREQUAL "ON")
    message(FATAL_ERROR "HRISK_MPI=ON needs PETSc (pkg-config PETSc) and MPI (find_package(MPI "
                        "COMPONENTS CXX)): install petsc-dev and libopenmpi-dev, or -DHRISK_MPI=OFF")
  else()
    message(STATUS "hrisk-mpi not built: PETSc (pkg-config) or MPI not found (HRISK_MPI=AUTO)")
  endif()
endif()
if(HRISK_HAVE_MPI)
  add_subdirectory(distributed)
endif()
if(HRISK_FUZZ)
  add_subdirectory(fuzz)
endif()

include(cmake/install.cmake)

if(HRISK_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
  if(HRISK_HAVE_MPI)
    add_subdirectory(tests/distributed)
  endif()
endif()
if(HRISK_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
