# libFuzzer targets (GRANTRAJ_FUZZ=ON, clang only). See README.md.
#
# The fuzz executables link the libFuzzer runtime (-fsanitize=fuzzer); everything else
# that they use, the grantraj library in particular, only gets the coverage
# instrumentation (-fsanitize=fuzzer-no-link), so the tools and other executables of the
# same build still link and run normally. ASan/UBSan come from GRANTRAJ_SANITIZE=ON
# (every target) or, failing that, are added here to the fuzz targets and the library.

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GRANTRAJ_FUZZ=ON needs clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()

set(GRANTRAJ_FUZZ_SAN address,undefined)
if(NOT GRANTRAJ_SANITIZE)
  message(WARNING "GRANTRAJ_FUZZ=ON without GRANTRAJ_SANITIZE=ON: adding ASan/UBSan to grantraj "
                  "and the fuzz targets only; the rest of the build stays unsanitized")
  target_compile_options(grantraj PRIVATE -fsanitize=${GRANTRAJ_FUZZ_SAN}
                                          -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  target_link_options(grantraj INTERFACE -fsanitize=${GRANTRAJ_FUZZ_SAN})
endif()

# Coverage feedback from the library code, not just the harness.
target_compile_options(grantraj PRIVATE -fsanitize=fuzzer-no-link)

function(grantraj_add_fuzzer name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE grantraj::grantraj)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,${GRANTRAJ_FUZZ_SAN}
                                         -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,${GRANTRAJ_FUZZ_SAN})
endfunction()

grantraj_add_fuzzer(fuzz_lammps_dump fuzz_lammps_dump.cpp)
