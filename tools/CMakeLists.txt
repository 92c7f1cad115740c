add_executable(grantraj_cli
  main.cpp
  tool.cpp
  registry.cpp
  import_lammps.cpp
  unshear.cpp
  msd_tensor.cpp
  show.cpp
  export.cpp
  export_lammps.cpp
  text_output.cpp
  pack.cpp
  vpdf.cpp
  ktcompare.cpp
  spectrum.cpp integral_length.cpp
  q6.cpp
  generate.cpp lammps_deck.cpp
)
set_target_properties(grantraj_cli PROPERTIES OUTPUT_NAME grantraj)
target_link_libraries(grantraj_cli PRIVATE grantraj::grantraj grantraj::generator CLI11::CLI11 OpenMP::OpenMP_CXX grantraj_warnings)
install(TARGETS grantraj_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# GSD has no C library in Debian (python3-gsd only): the GSD export is Python.
install(PROGRAMS export_gsd.py DESTINATION ${CMAKE_INSTALL_BINDIR} RENAME grantraj-export-gsd)
