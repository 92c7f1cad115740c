# Finds FFTW3 (double precision) via pkg-config; defines FFTW3::fftw3.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(PC_FFTW3 QUIET fftw3)
endif()
find_path(FFTW3_INCLUDE_DIR fftw3.h HINTS ${PC_FFTW3_INCLUDE_DIRS})
find_library(FFTW3_LIBRARY fftw3 HINTS ${PC_FFTW3_LIBRARY_DIRS})
find_library(FFTW3_OMP_LIBRARY fftw3_omp HINTS ${PC_FFTW3_LIBRARY_DIRS})
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(FFTW3 REQUIRED_VARS FFTW3_LIBRARY FFTW3_INCLUDE_DIR)
if(FFTW3_FOUND AND NOT TARGET FFTW3::fftw3)
  add_library(FFTW3::fftw3 UNKNOWN IMPORTED)
  set_target_properties(FFTW3::fftw3 PROPERTIES IMPORTED_LOCATION "${FFTW3_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${FFTW3_INCLUDE_DIR}")
  # Threaded transforms (spectrum.cpp's plans) when libfftw3_omp is there; code tests
  # GRANTRAJ_HAVE_FFTW3_OMP and runs single-threaded FFTs without it.
  if(FFTW3_OMP_LIBRARY)
    add_library(FFTW3::fftw3_omp UNKNOWN IMPORTED)
    set_target_properties(FFTW3::fftw3_omp PROPERTIES IMPORTED_LOCATION "${FFTW3_OMP_LIBRARY}"
      INTERFACE_COMPILE_DEFINITIONS GRANTRAJ_HAVE_FFTW3_OMP)
    set_property(TARGET FFTW3::fftw3 APPEND PROPERTY INTERFACE_LINK_LIBRARIES FFTW3::fftw3_omp)
  endif()
endif()
mark_as_advanced(FFTW3_INCLUDE_DIR FFTW3_LIBRARY FFTW3_OMP_LIBRARY)
