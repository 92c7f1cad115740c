# Unit tests of the library, in memory (label: unit; io/parser ones also run under ASan in CI).
function(grantraj_unit_test name)
  cmake_parse_arguments(T "" "" "LABELS" ${ARGN})
  add_executable(${name} unit/${name}.cpp)
  target_link_libraries(${name} PRIVATE grantraj::grantraj GTest::gtest_main grantraj_warnings)
  target_compile_definitions(${name} PRIVATE
    GRANTRAJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GRANTRAJ_LMP="${GRANTRAJ_LMP}")
  # One CTest test per executable: labels stay simple and gtest prints each failure.
  add_test(NAME ${name} COMMAND ${name} --gtest_brief=1)
  set_tests_properties(${name} PROPERTIES LABELS "unit;${T_LABELS}")
endfunction()

find_program(GRANTRAJ_LMP lmp)
if(NOT GRANTRAJ_LMP)
  set(GRANTRAJ_LMP "")
endif()

grantraj_unit_test(test_box LABELS io)
grantraj_unit_test(test_h5md LABELS io)
grantraj_unit_test(test_analysis_input LABELS io)
grantraj_unit_test(test_decimal LABELS "io;parser")
grantraj_unit_test(test_lammps_dump LABELS "io;parser")
grantraj_unit_test(test_import LABELS "io;parser")
grantraj_unit_test(test_fuzz_regressions LABELS "io;parser")
grantraj_unit_test(test_lammps_crosscheck LABELS lammps)
grantraj_unit_test(test_msd LABELS diffusion)
grantraj_unit_test(test_run_length LABELS diffusion)
grantraj_unit_test(test_convergence LABELS diffusion)
grantraj_unit_test(test_kinetic_theory)
grantraj_unit_test(test_regime LABELS physics)
grantraj_unit_test(test_velocity_stats)
grantraj_unit_test(test_spectrum LABELS structure)
grantraj_unit_test(test_q6 LABELS structure)
grantraj_unit_test(test_pair_correlation LABELS analysis)
grantraj_unit_test(test_equilibration LABELS analysis)
grantraj_unit_test(test_scene LABELS generator)
target_link_libraries(test_scene PRIVATE grantraj::generator)

# Process-level tests of the built command (exit codes, messages, pipes).
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.sh $<TARGET_FILE:grantraj_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli PROPERTIES LABELS "cli;io")
add_test(NAME cli_ktcompare COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_ktcompare.sh $<TARGET_FILE:grantraj_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_ktcompare PROPERTIES LABELS cli)
add_test(NAME cli_vpdf COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_vpdf.sh $<TARGET_FILE:grantraj_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_vpdf PROPERTIES LABELS cli)
add_test(NAME cli_generate COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_generate.sh $<TARGET_FILE:grantraj_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_generate PROPERTIES LABELS "cli;generator")
# generate/lammps-deck --initial: a document frame, a dump and a data file start one run.
add_test(NAME cli_initial COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_initial.sh $<TARGET_FILE:grantraj_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_initial PROPERTIES LABELS "cli;generator")
add_test(NAME cli_spectrum COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_spectrum.sh $<TARGET_FILE:grantraj_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_spectrum PROPERTIES LABELS "cli;structure")
add_test(NAME cli_q6 COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_q6.sh $<TARGET_FILE:grantraj_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_q6 PROPERTIES LABELS "cli;structure")
# The analyses under mpirun -np 2: one process's bits, shared work, refusals (skipped, 77, without MPI).
foreach(part msd-tensor vpdf spectrum integral-length q6 refusals)
  add_test(NAME cli_mpi_${part} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_mpi.sh $<TARGET_FILE:grantraj_cli>
           ${PROJECT_SOURCE_DIR} ${GRANTRAJ_MPI} ${part})
  set_tests_properties(cli_mpi_${part} PROPERTIES LABELS "cli;mpi" SKIP_RETURN_CODE 77)
endforeach()

# LAMMPS's own granular example decks (lammps-examples): refused with advice, then imported by selection.
add_test(NAME lammps_example_decks COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lammps/test_example_decks.sh $<TARGET_FILE:grantraj_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(lammps_example_decks PROPERTIES LABELS "lammps;io")
# The whole diffusion chain on a LAMMPS run, through pipes.
add_test(NAME pipeline_lammps COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_pipeline.sh $<TARGET_FILE:grantraj_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(pipeline_lammps PROPERTIES LABELS "lammps;diffusion")

# The Python tests run on Debian's python3 (python3-h5py and friends), each as
# `python3 SCRIPT GRANTRAJ SOURCE_DIR`.
find_program(GRANTRAJ_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
function(grantraj_python_test name script labels)
  add_test(NAME ${name} COMMAND ${GRANTRAJ_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/${script}
    $<TARGET_FILE:grantraj_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(${name} PROPERTIES LABELS "${labels}")
endfunction()
# A pytest file of the Python module, with the module, the CLI and the sources in its environment.
function(grantraj_pytest name script labels)
  add_test(NAME ${name} COMMAND ${GRANTRAJ_SYSTEM_PYTHON} -m pytest -q -p no:cacheprovider
    ${CMAKE_CURRENT_SOURCE_DIR}/python/${script})
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" ENVIRONMENT
    "PYTHONPATH=$<TARGET_FILE_DIR:grantraj_python>;GRANTRAJ=$<TARGET_FILE:grantraj_cli>;GRANTRAJ_SOURCE=${PROJECT_SOURCE_DIR}")
endfunction()
# h5py reads what we write.
grantraj_python_test(python_h5py test_h5py_read.py "python;io")
# Documents carried by reference: every tool, h5py, moved and deleted sources, pack.
grantraj_python_test(python_carry test_carry.py "python;carry")
# MDAnalysis's H5MD reader opens what generate, import-lammps and unshear write; the earlier layout still reads.
grantraj_python_test(python_h5md_readers test_h5md_readers.py "python;io")
# msd-tensor --frames/--every against a direct numpy MSD of the same frames.
grantraj_python_test(python_msd_selection test_msd_selection.py "python;analysis")
# A LIGGGHTS 3.8 rough-wall Couette run (tests/liggghts/couette.in) against a numpy analysis; the wall guards.
grantraj_python_test(python_wall_couette test_wall_couette.py "python;liggghts;diffusion")
# The same flow from LAMMPS (tests/lammps/couette.in: frozen rough walls, gran/hooke/history, ITEM: UNITS si).
add_test(NAME python_wall_couette_lammps COMMAND ${GRANTRAJ_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_wall_couette.py
  $<TARGET_FILE:grantraj_cli> ${PROJECT_SOURCE_DIR} lammps)
set_tests_properties(python_wall_couette_lammps PROPERTIES LABELS "python;lammps;diffusion")
# GSD export (tools/export_gsd.py) read back with Debian's gsd module.
grantraj_python_test(python_export_gsd test_export_gsd.py "python;io")
# No function over 150 lines outside the list in ARCHITECTURE.md.
add_test(NAME function_length COMMAND ${GRANTRAJ_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/function_length.py
  ${PROJECT_SOURCE_DIR})
set_tests_properties(function_length PROPERTIES LABELS "structure")
# The Python module against the CLI on the same input (pytest; Debian's python3).
if(TARGET grantraj_python)
  grantraj_pytest(python_module test_module.py "python;analysis")
  # The guard rails as grantraj.GrantrajWarning through Python's warnings (Unshear, MSD, KineticTheory).
  grantraj_pytest(python_guards test_guards.py "python;analysis")
  # Wrong inputs that gave wrong numbers silently now raise or warn (issue 30).
  grantraj_pytest(python_input_checks test_input_checks.py "python;analysis")
  # Trajectory.from_mdanalysis against import-lammps on the shipped dump (python3-mdanalysis).
  grantraj_pytest(python_mdanalysis test_mdanalysis.py "python;lammps;analysis")
  # Equilibration detection against pymbar 3.1 (python3-pymbar; skipped without it), and show,
  # --skip-strain auto and generate's warning on a generated run.
  grantraj_python_test(python_equilibration test_equilibration.py "python;analysis")
  set_tests_properties(python_equilibration PROPERTIES SKIP_RETURN_CODE 77
    ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:grantraj_python>")
endif()
# Piped documents through a spool: each stage's memory stays far below the document's size.
add_test(NAME cli_pipe_memory COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_pipe_memory.sh $<TARGET_FILE:grantraj_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_pipe_memory PROPERTIES LABELS "cli;carry")
add_test(NAME cli_export_lammps COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_export_lammps.sh $<TARGET_FILE:grantraj_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_export_lammps PROPERTIES LABELS "cli;lammps")
add_test(NAME cli_handoff COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_handoff.sh $<TARGET_FILE:grantraj_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_handoff PROPERTIES LABELS "cli;carry")

# The generator against LAMMPS from one sheared state at rate 1e-6, grain by grain, and
# against itself moved by a box length (datasets/validation/lammps_slow_rate.py).
if(GRANTRAJ_LMP)
  add_test(NAME lammps_slow_rate COMMAND ${GRANTRAJ_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/datasets/validation/lammps_slow_rate.py
    $<TARGET_FILE:grantraj_cli> --lmp ${GRANTRAJ_LMP} --steps 1000 --every 250 --prep-strain 0.05 --check 1e-9)
  set_tests_properties(lammps_slow_rate PROPERTIES LABELS "lammps;generator")
endif()

# `cmake --install` + find_package(grantraj) in a separate project.
add_test(NAME install_consumer COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install_consumer PROPERTIES LABELS install)
grantraj_unit_test(test_contact_law LABELS generator)
target_link_libraries(test_contact_law PRIVATE grantraj::generator)
grantraj_unit_test(test_lees_edwards LABELS generator)
target_link_libraries(test_lees_edwards PRIVATE grantraj::generator)
grantraj_unit_test(test_pair_lists LABELS generator)
target_link_libraries(test_pair_lists PRIVATE grantraj::generator OpenMP::OpenMP_CXX)
grantraj_unit_test(test_force_split LABELS generator)
target_link_libraries(test_force_split PRIVATE grantraj::generator OpenMP::OpenMP_CXX)
# The force tests once per path (GRANTRAJ_ISA, generator/include/grantraj/generator/forces.hpp):
# every evaluation in them then runs that path; a path this CPU lacks is skipped.
foreach(isa default avx2 avx512)
  foreach(t test_force_split test_contact_law)
    add_test(NAME ${t}_isa_${isa} COMMAND ${t} --gtest_brief=1)
    set_tests_properties(${t}_isa_${isa} PROPERTIES LABELS "unit;generator" ENVIRONMENT GRANTRAJ_ISA=${isa}
      SKIP_REGULAR_EXPRESSION "GRANTRAJ_ISA=${isa}: this CPU has no")
  endforeach()
endforeach()
add_test(NAME generate_isa_refused COMMAND grantraj_cli generate ${PROJECT_SOURCE_DIR}/datasets/scenes/demo.toml
  --set box.L=6 -o ${CMAKE_CURRENT_BINARY_DIR}/isa_refused.h5)
set_tests_properties(generate_isa_refused PROPERTIES LABELS "cli;generator" ENVIRONMENT GRANTRAJ_ISA=avx9
  PASS_REGULAR_EXPRESSION "generate: GRANTRAJ_ISA=avx9: not an instruction set")
grantraj_unit_test(test_generator_lammps LABELS "generator;lammps")
target_link_libraries(test_generator_lammps PRIVATE grantraj::generator)
grantraj_unit_test(test_generator_run LABELS generator)
target_link_libraries(test_generator_run PRIVATE grantraj::generator OpenMP::OpenMP_CXX)
add_test(NAME cli_disk_full COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_disk_full.sh $<TARGET_FILE:grantraj_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_disk_full PROPERTIES LABELS "cli;io")
grantraj_unit_test(test_energy_balance LABELS generator)
target_link_libraries(test_energy_balance PRIVATE grantraj::generator)
# `grantraj plot` and `grantraj report` on small chains; the page in headless Chromium.
add_test(NAME cli_report COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/test_report.sh $<TARGET_FILE:grantraj_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_report PROPERTIES LABELS "cli;browser" SKIP_RETURN_CODE 77)
