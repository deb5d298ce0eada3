# Benchmarks of ssc::nn and the models built on it; each prints one JSON line.
add_executable(bench_nn_conv conv_bench.cc)
target_link_libraries(bench_nn_conv PRIVATE ssc::nn ssc_warnings ssc_arch)
# The solver net against PyTorch (run.sh runs both and prints the comparison).
add_executable(bench_nn bench_nn.cc)
target_link_libraries(bench_nn PRIVATE ssc::models ssc::nn ssc::base ssc_warnings ssc_arch)
# Eigen's GEMM (the peak reference) is header code: optimise it like nn's kernels.
set_source_files_properties(bench_nn.cc PROPERTIES COMPILE_OPTIONS "-O3")
