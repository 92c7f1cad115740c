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
  generate.cpp converge.cpp lammps_deck.cpp
  script_tool.cpp
)
set_target_properties(grantraj_cli PROPERTIES OUTPUT_NAME grantraj)
target_link_libraries(grantraj_cli PRIVATE grantraj::grantraj grantraj::generator CLI11::CLI11 OpenMP::OpenMP_CXX grantraj_warnings)
install(TARGETS grantraj_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# GSD has no C library in Debian (python3-gsd only): the GSD export is Python.
install(PROGRAMS export_gsd.py DESTINATION ${CMAKE_INSTALL_BINDIR} RENAME grantraj-export-gsd)
# `grantraj plot` and `grantraj report` are Python (Debian's matplotlib): their scripts are
# copied beside the binary (plot-tools/) and installed where the binary finds them.
set(GRANTRAJ_PLOT_TOOLS plot.py report.py cli.py document.py style.py figures.py series.py compare.py html_page.py)
foreach(f ${GRANTRAJ_PLOT_TOOLS})
  configure_file(plot/${f} ${CMAKE_CURRENT_BINARY_DIR}/plot-tools/${f} COPYONLY)
  list(APPEND plot_tool_sources plot/${f})
endforeach()
set(GRANTRAJ_PLOT_TOOLS_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/grantraj/plot-tools)
file(RELATIVE_PATH plot_tools_from_bin ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
  ${CMAKE_INSTALL_PREFIX}/${GRANTRAJ_PLOT_TOOLS_INSTALL_DIR})
set_property(SOURCE script_tool.cpp APPEND PROPERTY COMPILE_DEFINITIONS GRANTRAJ_PLOT_TOOLS_DIR="${plot_tools_from_bin}")
install(FILES ${plot_tool_sources} DESTINATION ${GRANTRAJ_PLOT_TOOLS_INSTALL_DIR})
