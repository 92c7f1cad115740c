# Benchmarks, run by hand (never by ctest): see bench/README.md.
#   bench_h5md_layout           chunk shapes of the H5MD [T][N][3] datasets
#   bench/import_throughput.sh  import-lammps vs cat, zcat and MDAnalysis (a script)
add_executable(bench_h5md_layout h5md_layout.cpp)
target_link_libraries(bench_h5md_layout PRIVATE grantraj::grantraj CLI11::CLI11 grantraj_warnings)
