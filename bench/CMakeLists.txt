# Benchmarks, run by hand (never by ctest): see bench/README.md.
#   bench_h5md_layout           chunk shapes of the H5MD [T][N][3] datasets
#   bench_read_positions        reading a [T][N][3] element in particle blocks, as msd-tensor does; its phases
#   bench_msd_fft               msd-tensor's FFT work alone, through msd::compute and msd::TensorFFT
#   bench_fft_sizes             one FFTW r2c per size msd-tensor may pad to (FFTW_ESTIMATE)
#   bench_spectrum_cost         spectrum per frame (deposition + FFT + shells) against a bare FFTW r2c of the grid
#   bench_q6_scaling            q6 (12 nearest neighbours, cell list) time against N: linear
#   bench_cpu_stream            a load/store stream and a multiply chain, to compare CPUs (taskset)
#   bench_sync_cost             a futex wake, OpenMP fork+join and barrier, the generator's SpinBarrier
#   bench_shared_lines          what a line the other core has read costs the core that writes it
#   bench/import_throughput.sh  import-lammps vs cat, zcat and MDAnalysis (a script)
#   bench/msd_throughput.sh     msd-tensor (FFT, --direct) vs MDAnalysis EinsteinMSD and plain reads (a script)
add_executable(bench_h5md_layout h5md_layout.cpp)
target_link_libraries(bench_h5md_layout PRIVATE grantraj::grantraj CLI11::CLI11 grantraj_warnings)
add_executable(bench_read_positions read_positions.cpp)
target_link_libraries(bench_read_positions PRIVATE grantraj::grantraj CLI11::CLI11 grantraj_warnings)
add_executable(bench_msd_fft msd_fft.cpp)
target_link_libraries(bench_msd_fft PRIVATE grantraj::grantraj CLI11::CLI11 grantraj_warnings)
add_executable(bench_q6_scaling q6_scaling.cpp)
target_link_libraries(bench_q6_scaling PRIVATE grantraj::grantraj CLI11::CLI11 OpenMP::OpenMP_CXX grantraj_warnings)
add_executable(bench_generator_speed generator_speed.cpp)
target_link_libraries(bench_generator_speed PRIVATE grantraj::generator CLI11::CLI11 OpenMP::OpenMP_CXX grantraj_warnings)
add_executable(bench_sync_cost sync_cost.cpp)
target_link_libraries(bench_sync_cost PRIVATE grantraj::generator CLI11::CLI11 OpenMP::OpenMP_CXX grantraj_warnings)
add_executable(bench_shared_lines shared_lines.cpp)
target_link_libraries(bench_shared_lines PRIVATE grantraj::generator CLI11::CLI11 OpenMP::OpenMP_CXX grantraj_warnings)
add_executable(bench_cpu_stream cpu_stream.cpp)
target_link_libraries(bench_cpu_stream PRIVATE grantraj_warnings)
add_executable(bench_fft_sizes fft_sizes.cpp)
target_link_libraries(bench_fft_sizes PRIVATE grantraj::grantraj CLI11::CLI11 grantraj_warnings)
add_executable(bench_spectrum_cost spectrum_cost.cpp)
target_link_libraries(bench_spectrum_cost PRIVATE grantraj::grantraj CLI11::CLI11 grantraj_warnings)
