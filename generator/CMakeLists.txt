# The reference DEM generator (docs/scenes.md): a static library the `generate` and
# `lammps-deck` tools link; it uses libgrantraj for errors, geometry and H5MD output.
add_library(grantraj_generator STATIC
  src/scene.cpp
  src/contacts.cpp
  src/forces.cpp
  src/forces_avx2.cpp
  src/forces_avx512.cpp
  src/engine.cpp
  src/initial_state.cpp
  src/overlap_relax.cpp
  src/initial_file.cpp
  src/plan.cpp
  src/lammps_deck.cpp
  src/engine_state.cpp
  src/energy_balance.cpp
  src/run/observables.cpp
  src/run/parameters.cpp
  src/run/part_file.cpp
  src/run/checkpoint.cpp
  src/run/health.cpp
  src/run/extend.cpp
  src/run/finished.cpp
  src/run/output_lock.cpp
  src/run/run.cpp
)
add_library(grantraj::generator ALIAS grantraj_generator)
target_include_directories(grantraj_generator PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(grantraj_generator
  PUBLIC grantraj::grantraj
  PRIVATE grantraj_warnings tomlplusplus::tomlplusplus)
target_compile_features(grantraj_generator PUBLIC cxx_std_20)
# Lets gcc vectorise sqrt and friends in hot loops (without it sqrt must set errno and stays scalar), and if-convert the
# Coulomb cap's division (else it is "possibly trapping" and the contact law stays
# scalar). Neither changes a result: IEEE operations round the same either way.
# -ffp-contract=off: no fused multiply-adds, which the AVX-512 contact law would otherwise
# use (avx512f implies FMA in gcc) and which round differently from LAMMPS and from the
# SSE2 path (test_contact_law checks every lane).
target_compile_options(grantraj_generator PRIVATE -fno-math-errno -fno-trapping-math -ffp-contract=off)
set_target_properties(grantraj_generator PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The AVX2 and AVX-512 distance passes, called only on CPUs that have them
# (contact_columns.hpp). AVX2 without -mfma: nothing there could fuse.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(src/forces_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
  set_source_files_properties(src/forces_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512vl;-mavx512bw;-mavx512dq")
endif()

# -march=native for the whole generator; the AVX2/AVX-512 paths already run without it (bench/README.md 6); off by
# default so that binaries run on any x86-64.
option(GRANTRAJ_NATIVE "Compile the generator for this CPU (-march=native)" OFF)
if(GRANTRAJ_NATIVE)
  target_compile_options(grantraj_generator PRIVATE -march=native)
endif()
