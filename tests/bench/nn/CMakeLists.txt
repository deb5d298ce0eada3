# Benchmarks of ssc::nn and the models built on it; each prints one JSON line.
add_executable(bench_nn_conv conv_bench.cc)
target_link_libraries(bench_nn_conv PRIVATE ssc::nn ssc_warnings ssc_arch)
