configure_file(include/grantraj/version.hpp.in "${CMAKE_CURRENT_BINARY_DIR}/include/grantraj/version.hpp" @ONLY)
grantraj_revision_target("${CMAKE_CURRENT_BINARY_DIR}/include/grantraj/revision.hpp")

add_library(grantraj
  src/error.cpp
  src/byte_size.cpp
  src/box.cpp
  src/provenance.cpp
  src/progress.cpp
  src/lammps_import.cpp
  src/lammps_frames.cpp
  src/hdf5/h5.cpp
  src/io/document.cpp
  src/io/h5md.cpp
  src/io/byte_source.cpp
  src/io/lammps_dump.cpp
  src/io/lammps_dump_writer.cpp
  src/io/table.cpp
  src/io/carry.cpp
  src/io/analysis_input.cpp
  src/io/links.cpp
  src/io/layout.cpp
  src/io/handoff.cpp
  src/io/posix.cpp
  src/io/temp_names.cpp
  src/shear_flow.cpp
  src/mean_profile.cpp
  src/region.cpp
  src/regime.cpp src/io/regime.cpp
  src/units.cpp
  src/velocity_stats.cpp
  src/kinetic_theory.cpp
  src/unshear.cpp src/strain_history.cpp src/input_checks.cpp src/image_flags.cpp
  src/msd.cpp
  src/diffusion.cpp
  src/run_length.cpp src/io/run_length.cpp src/convergence.cpp
  src/spectrum.cpp src/integral_length.cpp src/pair_correlation.cpp
  src/cell_list.cpp src/steinhardt.cpp
  src/equilibration.cpp src/io/steady_state.cpp
  src/parallel/comm.cpp src/parallel/velocity_stats.cpp src/parallel/field_estimators.cpp
)
add_library(grantraj::grantraj ALIAS grantraj)
target_include_directories(grantraj PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(grantraj SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(grantraj
  PUBLIC Eigen3::Eigen FFTW3::fftw3 OpenMP::OpenMP_CXX ${HDF5_C_LIBRARIES} ${HDF5_HL_LIBRARIES}
  PRIVATE grantraj_warnings ZLIB::ZLIB Threads::Threads)
target_compile_definitions(grantraj PUBLIC ${HDF5_DEFINITIONS})
target_compile_features(grantraj PUBLIC cxx_std_20)
# Lets gcc vectorise sqrt and friends in hot loops (without it sqrt must set errno, which keeps it scalar).
target_compile_options(grantraj PRIVATE -fno-math-errno)
add_dependencies(grantraj grantraj_revision)
if(GRANTRAJ_MPI)
  target_link_libraries(grantraj PRIVATE MPI::MPI_C)
  set_property(SOURCE src/parallel/comm.cpp APPEND PROPERTY COMPILE_DEFINITIONS GRANTRAJ_HAVE_MPI)
endif()
set_target_properties(grantraj PROPERTIES EXPORT_NAME grantraj POSITION_INDEPENDENT_CODE ON)

install(TARGETS grantraj grantraj_warnings EXPORT grantrajTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/include/grantraj/version.hpp"
  "${CMAKE_CURRENT_BINARY_DIR}/include/grantraj/revision.hpp" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/grantraj)
install(EXPORT grantrajTargets NAMESPACE grantraj:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/grantraj)
