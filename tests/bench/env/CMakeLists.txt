add_executable(bench_env bench_env.cc)
target_link_libraries(bench_env PRIVATE ssc::env ssc::base ssc_warnings ssc_arch)
