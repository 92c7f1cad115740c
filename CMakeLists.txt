cmake_minimum_required(VERSION 3.20)
project(grantraj VERSION 0.1.0 DESCRIPTION "Self-diffusion and velocity statistics in sheared granular flows" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(GRANTRAJ_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(GRANTRAJ_BUILD_BENCH "Build the benchmarks in bench/" ${PROJECT_IS_TOP_LEVEL})
option(GRANTRAJ_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GRANTRAJ_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(GRANTRAJ_BUILD_PYTHON "Build the Python module (pybind11, Debian's python3)" ON)

include(GNUInstallDirs)
include(Warnings)
include(Sanitizers)
include(GitRevision)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(FFTW3 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C HL)
find_package(Boost 1.70 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# The analyses under mpirun (docs/scaling.md): on by default where OpenMPI's C library is
# found (libopenmpi-dev). HDF5 stays Debian's serial library: each rank reads its share.
find_package(MPI COMPONENTS C QUIET)
set(grantraj_openmpi OFF)
if(MPI_C_FOUND)
  find_file(GRANTRAJ_MPI_H mpi.h PATHS ${MPI_C_INCLUDE_DIRS} ${MPI_C_HEADER_DIR} NO_DEFAULT_PATH)
  if(GRANTRAJ_MPI_H)
    file(STRINGS "${GRANTRAJ_MPI_H}" grantraj_ompi REGEX "define OMPI_MAJOR_VERSION")
    if(grantraj_ompi)
      set(grantraj_openmpi ON)
    endif()
  endif()
endif()
option(GRANTRAJ_MPI "Share msd-tensor, vpdf, spectrum, integral-length and q6 over MPI ranks" ${grantraj_openmpi})
if(GRANTRAJ_MPI AND NOT MPI_C_FOUND)
  message(FATAL_ERROR "GRANTRAJ_MPI=ON but no MPI found: install libopenmpi-dev (cmake/install-deps.sh)")
endif()
message(STATUS "grantraj: MPI ${GRANTRAJ_MPI}")

add_subdirectory(libgrantraj)
add_subdirectory(tools)
add_subdirectory(generator)

# Debian's interpreter, not whichever python3 is first on PATH: the module is built for
# the Python that has numpy and h5py (python3-numpy, python3-h5py).
if(GRANTRAJ_BUILD_PYTHON AND NOT GRANTRAJ_SANITIZE)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG)
  if(Python3_FOUND AND pybind11_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "grantraj: no pybind11 or Python headers; the Python module is not built")
    set(GRANTRAJ_BUILD_PYTHON OFF)
  endif()
endif()

if(GRANTRAJ_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(GRANTRAJ_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(GRANTRAJ_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/grantrajConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/grantrajConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/grantraj)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/grantrajConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/grantrajConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/grantrajConfigVersion.cmake"
              cmake/FindFFTW3.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/grantraj)
